// treesway presets: the built-in species, one per line.
#include <cstdio>

#include "command.h"
#include "treesway/tree/tree_params.h"

namespace treesway::app {
namespace {

RegisterCommand reg(11, [](CLI::App& root) {
  auto paths = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  auto* c = root.add_subcommand("presets", "List the built-in tree species (name and description)");
  c->footer("Each preset is a tree file you can copy and edit (--paths shows where it is), then use\n"
            "with --tree FILE. Example:\n  treesway presets --paths");
  c->add_flag("--paths", *paths, "Also print the preset file each one comes from");
  c->add_flag("-q,--quiet", *quiet, "Names only, one per line (for scripts)");
  c->callback([paths, quiet] {
    for (const PresetInfo& p : list_presets()) {
      if (*quiet) {
        std::printf("%s\n", p.name.c_str());
        continue;
      }
      if (*paths) std::printf("%-8s %s\n         %s\n", p.name.c_str(), p.description.c_str(), p.path.c_str());
      else std::printf("%-8s %s\n", p.name.c_str(), p.description.c_str());
    }
  });
});

}  // namespace
}  // namespace treesway::app
