// Explicit, adjustable limits on the size of work, so a typo in a file cannot ask for a
// billion segments or a 100k x 100k image. Every limit has a CLI flag of the same name.
#pragma once

#include <cstddef>
#include <cstdint>

namespace treesway {

struct Limits {
  size_t max_segments = 2'000'000;        ///< per tree (--max-segments)
  size_t max_leaves = 4'000'000;          ///< per tree (--max-leaves)
  size_t max_trees = 10'000;              ///< per scene (--max-trees)
  size_t max_frames = 100'000;            ///< per render/export/simulate run (--max-frames)
  uint32_t max_image_side = 8192;         ///< pixels, width or height (--max-image-side)
  size_t max_points = 100'000'000;        ///< chaos-game points (--max-points)
  double max_duration_s = 24.0 * 3600.0;  ///< simulated seconds (--max-duration)
  /// Largest input file read (tree, scene and wind TOML files), bytes (--max-file-size).
  /// Only regular files are read at all: a device such as /dev/zero or a pipe is refused.
  size_t max_file_bytes = 16u << 20;
};

}  // namespace treesway
