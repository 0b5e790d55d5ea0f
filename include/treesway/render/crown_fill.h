// Crown fill: how solid a tree's silhouette reads from the side (issue 11; docs/rendering.md
// "Crown fill"). Computed on an RGBA image of the tree alone on a transparent background
// (treesway render --background transparent).
#pragma once

#include "treesway/core/image.h"

namespace treesway::render {

struct CrownFill {
  double fill = 0.0;       ///< span-weighted mean of covered / span over the rows measured; 0 if empty
  int top = -1, bottom = -1;  ///< first and last covered rows of the silhouette (-1: nothing covered)
  int rows = 0;            ///< rows measured (the upper `upper_fraction` of the silhouette's height)
  long long covered = 0;   ///< covered pixels in those rows
  long long span = 0;      ///< sum over those rows of (rightmost - leftmost covered + 1)
};

/// A pixel is covered when its alpha > `alpha_threshold` (127: more than half). The
/// silhouette's height runs from its top covered row to its bottom covered row; in each row
/// of its upper `upper_fraction` (0.65), fill = covered / (rightmost - leftmost covered + 1),
/// and the result is the mean over those rows weighted by their span: sum covered / sum span.
/// `image` must be RGBA (InputError otherwise).
CrownFill crown_fill(const Image& image, int alpha_threshold = 127, double upper_fraction = 0.65);

}  // namespace treesway::render
