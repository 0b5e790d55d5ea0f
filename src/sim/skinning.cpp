// Skinning on the CPU (sim/skinning.h).
#include "sim/skinning.h"

#include <string>

#include "treesway/core/error.h"

namespace treesway {

void append_skin_rows(std::vector<Vec4>& out, const Mat4& instance, const Skeleton& sk, const Pose* pose, size_t i) {
  Mat4 skin = instance;
  if (pose) {
    // T(pose.base) R(pose.rot) R(rest.rot)^-1 T(-rest.base), with the rotations composed
    // as one quaternion first (cheaper than the three matrix products).
    const Quat q = pose->rotation[i] * glm::conjugate(sk.rotation[i]);
    Mat4 r = glm::mat4_cast(q);
    const Vec3 tr = pose->base[i] - Vec3(r * Vec4(sk.base[i], 0.0f));
    r[3] = Vec4(tr, 1.0f);
    skin = instance * r;
  }
  const Mat4 tt = glm::transpose(skin);
  out.push_back(tt[0]);
  out.push_back(tt[1]);
  out.push_back(tt[2]);
}

Mat4 skin_rows_matrix(const Vec4* rows) {
  return glm::transpose(Mat4(rows[0], rows[1], rows[2], Vec4(0.0f, 0.0f, 0.0f, 1.0f)));
}

std::vector<SkinnedVertex> skin_vertices(const Skeleton& rest, const Pose& pose, const MeshVertices& vertices,
                                         const Mat4& instance) {
  TREESWAY_CHECK(pose.rotation.size() == rest.size() && pose.base.size() == rest.size(),
                 "pose has " + std::to_string(pose.rotation.size()) + " segments, the skeleton " + std::to_string(rest.size()));
  std::vector<Vec4> rows;
  rows.reserve(3 * rest.size());
  for (size_t i = 0; i < rest.size(); ++i) append_skin_rows(rows, instance, rest, &pose, i);
  std::vector<SkinnedVertex> out(vertices.size());
  for (size_t k = 0; k < vertices.size(); ++k) {
    const MeshVertex& v = vertices[k];
    TREESWAY_CHECK(v.segment < rest.size(), "vertex segment " + std::to_string(v.segment) + " of " + std::to_string(rest.size()));
    const size_t s = v.segment;
    const size_t p = rest.parent[s] < 0 ? s : static_cast<size_t>(rest.parent[s]);
    const Mat4 m = v.weight * skin_rows_matrix(&rows[3 * s]) + (1.0f - v.weight) * skin_rows_matrix(&rows[3 * p]);
    out[k].position = Vec3(m * Vec4(v.position, 1.0f));
    out[k].normal = glm::normalize(glm::mat3(m) * v.normal);
  }
  return out;
}

}  // namespace treesway
