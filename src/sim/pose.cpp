// The pose functions (treesway/sim/pose.h): rest pose, bend angle, skinning and leaf matrices.
#include "treesway/sim/pose.h"
#include "treesway/core/det_math.h"

#include <algorithm>
#include <cmath>

namespace treesway {

Pose Pose::rest(const Tree& tree) {
  Pose p;
  p.rotation = tree.skeleton.rotation;
  p.base = tree.skeleton.base;
  p.leaf_rotation.assign(tree.leaves.segment.size(), Quat(1.0f, 0.0f, 0.0f, 0.0f));
  return p;
}

double segment_bend_rad(const Skeleton& rest, const Pose& pose, size_t i) {
  const int32_t j = rest.parent[i];
  const Quat rest_rel = j >= 0 ? glm::conjugate(rest.rotation[j]) * rest.rotation[i] : rest.rotation[i];
  const Quat pose_rel = j >= 0 ? glm::conjugate(pose.rotation[j]) * pose.rotation[i] : pose.rotation[i];
  const Quat d = glm::conjugate(rest_rel) * pose_rel;
  // |w| / |q| rather than w: the chained rotations are unit only to rounding.
  const double w = std::min(1.0, std::abs(double(d.w)) / std::max(1e-12, double(glm::length(d))));
  return 2.0 * dm::acos(w);
}

Mat4 segment_skin_matrix(const Skeleton& rest, const Pose& pose, size_t i) {
  const Mat4 posed = glm::translate(Mat4(1.0f), pose.base[i]) * glm::mat4_cast(pose.rotation[i]);
  const Mat4 rest_inv = glm::mat4_cast(glm::conjugate(rest.rotation[i])) * glm::translate(Mat4(1.0f), -rest.base[i]);
  return posed * rest_inv;
}

Mat4 leaf_world_matrix(const Tree& tree, const Pose& pose, size_t i) {
  const auto s = static_cast<size_t>(tree.leaves.segment[i]);
  const Mat4 seg = glm::translate(Mat4(1.0f), pose.base[s]) * glm::mat4_cast(pose.rotation[s]);
  const Mat4 local = glm::translate(Mat4(1.0f), tree.leaves.position[i]) *
                     glm::mat4_cast(i < pose.leaf_rotation.size() ? tree.leaves.rotation[i] * pose.leaf_rotation[i]
                                                                  : tree.leaves.rotation[i]) *
                     glm::scale(Mat4(1.0f), Vec3(tree.leaves.size[i]));
  return seg * local;
}

}  // namespace treesway
