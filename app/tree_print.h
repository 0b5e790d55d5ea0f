// Printing a tree's figures (shared by generate and info).
#pragma once

#include <cstdio>
#include <string>

#include "treesway/tree/stats.h"

namespace treesway::app {

inline void print_tree_stats(std::FILE* out, const std::string& label, uint64_t seed, const TreeStats& s) {
  std::fprintf(out, "tree:            %s, seed %llu\n", label.c_str(), static_cast<unsigned long long>(seed));
  std::fprintf(out, "segments:        %zu in %zu branches (%zu terminal)\n", s.segments, s.branches, s.terminal_branches);
  std::fprintf(out, "leaves:          %zu\n", s.leaves);
  std::fprintf(out, "vertices:        %zu (bark %zu, leaves %zu)\n", s.bark_vertices + s.leaf_vertices, s.bark_vertices,
               s.leaf_vertices);
  std::fprintf(out, "triangles:       %zu (bark %zu, leaves %zu)\n", s.bark_triangles + s.leaf_triangles,
               s.bark_triangles, s.leaf_triangles);
  std::fprintf(out, "height:          %.2f m\n", double(s.height_m));
  std::fprintf(out, "crown width:     %.2f m\n", double(s.crown_width_m));
  if (s.dbh_m > 0.0f)
    std::fprintf(out, "trunk diameter:  %.3f m at breast height (%.1f m)\n", double(s.dbh_m), double(kBreastHeight));
  else
    std::fprintf(out, "trunk diameter:  none at breast height: the trunk is shorter than %.1f m (a sapling, %.2f m tall)\n",
                 double(kBreastHeight), double(s.height_m));
  std::fprintf(out, "branch length:   %.1f m in total\n", double(s.total_branch_length_m));
  std::fprintf(out, "memory:          %.2f MiB (skeleton, leaves, meshes)\n", double(s.memory_bytes) / (1024.0 * 1024.0));
}

}  // namespace treesway::app
