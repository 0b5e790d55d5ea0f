// What users measure on a swaying tree: where its top is and how far it moved, how much each
// segment bends (and whether the solver's bend limit holds it), world positions. The CLI's
// `treesway simulate` and the viewer's plots use these, so a library user gets the same
// numbers as the command line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "treesway/core/math.h"
#include "treesway/sim/pose.h"
#include "treesway/tree/skeleton.h"

namespace treesway {

class Scene;

/// The tree's top: the highest point of the main axis through the crown, as a segment whose
/// tip it is. Among the segment tips within 5 % of the tree's height from its highest tip, the
/// one nearest the trunk's vertical axis (ties: the lower index). For a spruce this is the
/// leader's tip; for an oak or a maple, whose trunk ends in a fork below the crown, the top
/// of the crown above the trunk, not the tip of the trunk's first shoot.
size_t top_segment(const Skeleton& rest);

/// Tip of segment i in `pose`, in the tree's own frame (trunk base at the origin); at rest
/// this is Skeleton::tip(i).
Vec3 segment_tip(const Skeleton& rest, const Pose& pose, size_t i);
/// How far segment i's tip moved from rest: segment_tip(rest, pose, i) - rest.tip(i), tree frame, m.
Vec3 tip_displacement(const Skeleton& rest, const Pose& pose, size_t i);

/// Tip of segment `segment` of tree `tree` in world coordinates (the tree's instance matrix
/// applied), m.
Vec3 segment_tip_world(const Scene& scene, size_t tree, size_t segment);
/// Displacement of tree `tree`'s top (top_segment) from rest, in world axes (turned by the
/// tree's yaw), m. Pass `top` to skip finding the top again.
Vec3 top_displacement_world(const Scene& scene, size_t tree, size_t top = SIZE_MAX);

/// Bend figures of one pose (segment_bend_rad for every segment).
struct BendStats {
  double max_rad = 0.0;      ///< largest bend of any segment, radians
  size_t max_segment = 0;    ///< the segment that has it (the lowest index on ties)
  size_t at_limit = 0;       ///< segments bent to the limit (within 0.1 % of it)
  /// at_limit split by branch level (index 0: the trunk); as long as the deepest level + 1.
  std::vector<size_t> at_limit_by_level;
};

/// Measures the bend of every segment of one tree quickly and repeatably: the rest relative
/// rotations are computed once, each pose costs one quaternion product per segment, and the
/// work is split into fixed blocks over `threads` threads (the result does not depend on the
/// thread count).
class BendMeter {
 public:
  explicit BendMeter(const Skeleton& rest);
  /// Bend statistics of `pose`; `limit_rad` <= 0 counts no segment as at the limit.
  BendStats measure(const Pose& pose, double limit_rad, int threads = 1) const;
  size_t size() const { return parent_.size(); }

 private:
  std::vector<int32_t> parent_;
  std::vector<uint8_t> level_;
  std::vector<Quat> rest_rel_;  ///< rotation relative to the parent at rest, normalised
  size_t levels_ = 1;
};

}  // namespace treesway
