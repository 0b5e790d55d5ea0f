// CPU skinning (src/sim/skinning.h), no GL context: the matrices the renderer uploads and the
// vertex blend its bark shader applies, checked against the direct transform of each vertex
// by its segment's (and its parent's) rotation and base in a bent pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/skinning.h"
#include "sim_trees.h"
#include "treesway/sim/pose.h"
#include "treesway/tree/mesh.h"

using namespace treesway;

namespace {

// A bent pose by forward kinematics: every segment turned by its own angle (0.05 .. 0.25 rad)
// about a horizontal axis relative to its parent, and carried along by its parent's motion.
Pose bent_pose(const Skeleton& sk) {
  Pose p;
  p.rotation.resize(sk.size());
  p.base.resize(sk.size());
  const Vec3 axis = glm::normalize(Vec3(1.0f, 0.4f, 0.0f));
  for (size_t i = 0; i < sk.size(); ++i) {
    const Quat bend = glm::angleAxis(0.05f + 0.2f * static_cast<float>(i % 7) / 6.0f, axis);
    const int32_t j = sk.parent[i];
    if (j < 0) {
      p.rotation[i] = glm::normalize(bend * sk.rotation[i]);
      p.base[i] = sk.base[i];
      continue;
    }
    const auto pj = static_cast<size_t>(j);
    const Quat rel = glm::conjugate(sk.rotation[pj]) * sk.rotation[i];                  // rest, in the parent's frame
    const Vec3 offset = glm::conjugate(sk.rotation[pj]) * (sk.base[i] - sk.base[pj]);  // likewise
    p.rotation[i] = glm::normalize(p.rotation[pj] * bend * rel);
    p.base[i] = p.base[pj] + p.rotation[pj] * offset;
  }
  return p;
}

// Where segment s carries the rest point x in `pose`, by quaternions (no matrices).
Vec3 carry(const Skeleton& sk, const Pose& pose, size_t s, const Vec3& x) {
  return pose.base[s] + pose.rotation[s] * (glm::conjugate(sk.rotation[s]) * (x - sk.base[s]));
}
Vec3 turn(const Skeleton& sk, const Pose& pose, size_t s, const Vec3& n) {
  return pose.rotation[s] * (glm::conjugate(sk.rotation[s]) * n);
}

float max_abs(const Mat4& a, const Mat4& b) {
  float m = 0.0f;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

}  // namespace

TEST(Skinning, RowsAreInstanceTimesSegmentSkinMatrix) {
  const Tree tree = simtest::branched_tree(3, 2, 5, 0);
  const Skeleton& sk = tree.skeleton;
  const Pose pose = bent_pose(sk);
  const Mat4 instance = glm::translate(Mat4(1.0f), Vec3(30.0f, -4.0f, 0.5f)) * glm::mat4_cast(glm::angleAxis(0.7f, kUp));
  std::vector<Vec4> rows, rest_rows;
  for (size_t i = 0; i < sk.size(); ++i) {
    append_skin_rows(rows, instance, sk, &pose, i);
    append_skin_rows(rest_rows, instance, sk, nullptr, i);
  }
  ASSERT_EQ(rows.size(), 3 * sk.size());
  for (size_t i = 0; i < sk.size(); ++i) {
    EXPECT_LT(max_abs(skin_rows_matrix(&rows[3 * i]), instance * segment_skin_matrix(sk, pose, i)), 1e-4f) << "segment " << i;
    // No pose: the rest pose, the instance matrix alone.
    EXPECT_EQ(skin_rows_matrix(&rest_rows[3 * i]), instance) << "segment " << i;
  }
}

TEST(Skinning, BentPoseMatchesDirectTransformWithBlendedWeights) {
  const Tree tree = simtest::branched_tree(3, 2, 5, 0);
  const Skeleton& sk = tree.skeleton;
  const Mesh bark = build_bark_mesh(sk);
  ASSERT_FALSE(bark.vertices.empty());
  size_t blended = 0;
  for (const MeshVertex& v : bark.vertices) blended += v.weight < 0.999f && sk.parent[v.segment] >= 0;
  ASSERT_GT(blended, 0u) << "the bark mesh should blend some vertices with their parent segment";

  const Pose pose = bent_pose(sk);
  const Mat4 instance = glm::translate(Mat4(1.0f), Vec3(-7.0f, 12.0f, 0.0f)) * glm::mat4_cast(glm::angleAxis(-1.2f, kUp));
  const std::vector<SkinnedVertex> out = skin_vertices(sk, pose, bark.vertices, instance);
  ASSERT_EQ(out.size(), bark.vertices.size());
  float moved = 0.0f;
  for (size_t k = 0; k < out.size(); ++k) {
    const MeshVertex& v = bark.vertices[k];
    const size_t s = v.segment;
    const size_t p = sk.parent[s] < 0 ? s : static_cast<size_t>(sk.parent[s]);
    const Vec3 pos = v.weight * carry(sk, pose, s, v.position) + (1.0f - v.weight) * carry(sk, pose, p, v.position);
    const Vec3 nrm = glm::normalize(v.weight * turn(sk, pose, s, v.normal) + (1.0f - v.weight) * turn(sk, pose, p, v.normal));
    const Vec3 want_pos = Vec3(instance * Vec4(pos, 1.0f));
    const Vec3 want_nrm = Vec3(instance * Vec4(nrm, 0.0f));
    ASSERT_LT(glm::length(out[k].position - want_pos), 2e-4f) << "vertex " << k << " segment " << s << " weight " << v.weight;
    ASSERT_LT(glm::length(out[k].normal - want_nrm), 1e-4f) << "vertex " << k << " segment " << s << " weight " << v.weight;
    moved = std::max(moved, glm::length(pos - v.position));
  }
  // The pose really is bent: the crown moves by metres, not by rounding.
  EXPECT_GT(moved, 1.0f);
}

TEST(Skinning, RestPoseLeavesVerticesInPlace) {
  const Tree tree = simtest::branched_tree(2, 1, 4, 0);
  const Mesh bark = build_bark_mesh(tree.skeleton);
  const std::vector<SkinnedVertex> out = skin_vertices(tree.skeleton, Pose::rest(tree), bark.vertices);
  for (size_t k = 0; k < out.size(); ++k) {
    ASSERT_LT(glm::length(out[k].position - bark.vertices[k].position), 1e-5f) << "vertex " << k;
    ASSERT_LT(glm::length(out[k].normal - bark.vertices[k].normal), 1e-5f) << "vertex " << k;
  }
}

TEST(Skinning, RejectsPoseOfAnotherTree) {
  const Tree tree = simtest::branched_tree(2, 1, 4, 0);
  const Tree other = simtest::straight_trunk(3, 5.0f, 0.1f);
  const Mesh bark = build_bark_mesh(tree.skeleton);
  EXPECT_THROW(skin_vertices(tree.skeleton, Pose::rest(other), bark.vertices), std::exception);
}
