// treesway info: a tree's figures without writing anything.
#include <algorithm>
#include <cstdio>

#include "command.h"
#include "common.h"
#include "tree_print.h"
#include "treesway/tree/stats.h"

namespace treesway::app {
namespace {

struct InfoArgs {
  TreeSource src;
  Limits limits;
  bool quiet = false;
};

RegisterCommand reg(12, [](CLI::App& root) {
  auto args = std::make_shared<InfoArgs>();
  auto* c = root.add_subcommand("info", "Print a tree's segments, leaves, vertices, triangles, height, crown width, "
                                        "trunk diameter and memory");
  c->footer("Examples:\n  treesway info\n  treesway info --preset willow --seed 3\n  treesway info --tree my_tree.toml");
  add_tree_options(c, args->src);
  add_limit_options(c, args->limits);
  c->add_flag("-q,--quiet", args->quiet, "Print nothing: only check that the tree loads and grows within the limits (exit code 0 or 2)");
  c->callback([args] {
    const TreeParams params = args->src.load(args->limits);
    const Tree tree = generate_tree(params, args->src.seed, args->limits);
    if (args->quiet) return;
    print_tree_stats(stdout, args->src.label(&params), args->src.seed, tree_stats(tree, params.leaves.crossed));
    int maps = 0;
    for (int k = 0; k < params.ifs.depth; ++k) maps = std::max(maps, ifs::maps_at_level(params.ifs, k));
    const FoliageStats fs = foliage_stats(tree, params);
    std::printf("leaf area:       %.1f m^2 (one-sided, the blades' outlines)\n", fs.leaf_area_m2);
    std::printf("crown projected: %.1f m^2 (convex hull of the leaves seen from above)\n", fs.crown_projected_area_m2);
    std::printf("crown LAI:       %.2f (leaf area / crown projected area)\n", fs.crown_lai);
    std::printf("IFS:             %s, depth %d, up to %d maps per branch, factor c = %.3f\n",
                ifs::pattern_name(params.ifs.pattern), params.ifs.depth, maps, ifs::ifs_factor(params.ifs));
  });
});

}  // namespace
}  // namespace treesway::app
