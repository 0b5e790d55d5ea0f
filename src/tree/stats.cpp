#include "treesway/tree/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace treesway {

float trunk_diameter_at(const Skeleton& sk, float height) {
  if (sk.branches.empty()) return 0.0f;
  const Branch& trunk = sk.branches[0];
  for (int i = 0; i < trunk.segment_count; ++i) {
    const auto s = size_t(trunk.first_segment + i);
    const float z0 = sk.base[s].z, z1 = sk.tip(s).z;
    if (z0 <= height && z1 > height) {
      const float f = (height - z0) / (z1 - z0);
      return 2.0f * (sk.radius_base[s] + (sk.radius_tip[s] - sk.radius_base[s]) * f);
    }
  }
  return 0.0f;
}

TreeStats tree_stats(const Tree& tree, bool crossed_leaves, const BarkMeshOptions& bark) {
  const Skeleton& sk = tree.skeleton;
  TreeStats st;
  st.segments = sk.size();
  st.branches = sk.branches.size();
  for (const Branch& b : sk.branches) st.terminal_branches += b.terminal ? 1 : 0;
  st.leaves = tree.leaves.count();
  const MeshSizes bs = bark_mesh_sizes(sk, bark);
  st.bark_vertices = bs.vertices;
  st.bark_triangles = bs.indices / 3;
  const Mesh model = build_leaf_model(0.5f, crossed_leaves);
  st.leaf_vertices = st.leaves * model.vertices.size();
  st.leaf_triangles = st.leaves * model.triangle_count();

  Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  auto grow = [&](Vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  };
  for (size_t i = 0; i < sk.size(); ++i) {
    grow(sk.base[i]);
    grow(sk.tip(i));
    st.total_branch_length_m += sk.length[i];
  }
  for (size_t i = 0; i < tree.leaves.count(); ++i) {
    const auto s = size_t(tree.leaves.segment[i]);
    const Vec3 stalk = sk.base[s] + sk.rotation[s] * tree.leaves.position[i];
    const Vec3 blade_tip = stalk + sk.rotation[s] * (tree.leaves.rotation[i] * Vec3(0.0f, tree.leaves.size[i], 0.0f));
    grow(stalk);
    grow(blade_tip);
  }
  if (sk.size() > 0) {
    st.height_m = hi.z;
    st.crown_width_m = 0.5f * ((hi.x - lo.x) + (hi.y - lo.y));
  }
  st.dbh_m = trunk_diameter_at(sk, kBreastHeight);
  const size_t per_segment = sizeof(int32_t) * 2 + sizeof(Vec3) + sizeof(Quat) + sizeof(float) * 3;
  const size_t per_leaf = sizeof(int32_t) + sizeof(Vec3) + sizeof(Quat) + sizeof(float) * 3;
  st.memory_bytes = st.segments * per_segment + st.branches * sizeof(Branch) + st.leaves * per_leaf +
                    (st.bark_vertices + st.leaf_vertices) * sizeof(MeshVertex) +
                    (st.bark_triangles + st.leaf_triangles) * 3 * sizeof(uint32_t);
  return st;
}

FoliageStats foliage_stats(const Tree& tree, const TreeParams& params) {
  const LeafShape shape = resolve_leaf_shape(params.leaves.shape, params.name, params.leaves.crossed);
  return foliage_stats(tree, params.leaves.aspect, leaf_card_fill(shape));
}

FoliageStats foliage_stats(const Tree& tree, float leaf_aspect, float card_fill) {
  const Skeleton& sk = tree.skeleton;
  const Leaves& lv = tree.leaves;
  FoliageStats f;
  std::vector<glm::dvec2> pts;
  pts.reserve(2 * lv.count());
  for (size_t i = 0; i < lv.count(); ++i) {
    const double size = lv.size[i];
    f.leaf_area_m2 += double(card_fill) * double(leaf_aspect) * size * size;
    const auto s = size_t(lv.segment[i]);
    const Vec3 stalk = sk.base[s] + sk.rotation[s] * lv.position[i];
    const Vec3 tip = stalk + sk.rotation[s] * (lv.rotation[i] * Vec3(0.0f, lv.size[i], 0.0f));
    pts.emplace_back(stalk.x, stalk.y);
    pts.emplace_back(tip.x, tip.y);
  }
  if (pts.size() < 3) return f;
  // Convex hull by Andrew's monotone chain, then its area by the shoelace formula.
  std::sort(pts.begin(), pts.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::dvec2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  double area = 0.0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2& a = hull[i];
    const glm::dvec2& b = hull[(i + 1) % hull.size()];
    area += a.x * b.y - a.y * b.x;
  }
  f.crown_projected_area_m2 = 0.5 * std::abs(area);
  f.crown_lai = f.crown_projected_area_m2 > 0.0 ? f.leaf_area_m2 / f.crown_projected_area_m2 : 0.0;
  return f;
}

}  // namespace treesway
