// Bark tubes and leaf cards in the rest pose, every vertex tagged with its segment.
#include "treesway/core/det_math.h"
#include "treesway/tree/mesh.h"

#include <algorithm>
#include <cmath>

#include "treesway/core/error.h"

namespace treesway {
namespace {

/// Vertices around a ring of one branch: full count at the trunk's radius, fewer on thin
/// twigs. sqrt keeps mid-sized limbs round while 1 cm twigs drop to the minimum: the
/// silhouette error of an n-gon is r (1 - cos(pi/n)), so thin tubes tolerate small n.
int radial_count(const Skeleton& sk, const Branch& br, const BarkMeshOptions& o) {
  const float r_trunk = std::max(sk.radius_base[0], 1e-6f);
  const float r = sk.radius_base[size_t(br.first_segment)];
  const int n = int(std::lround(float(o.radial_segments) * std::sqrt(r / r_trunk)));
  return std::clamp(n, std::max(3, o.min_radial_segments), std::max(3, o.radial_segments));
}

// Rings per branch of s segments: one at each joint (base of every segment), one in the
// middle of every segment, one at the tip: 2 s + 1. Joint rings are skinned half to the
// segment and half to its parent so a bend at the joint stays smooth; mid and tip rings
// follow their segment alone.
int ring_count(const Branch& br) { return 2 * br.segment_count + 1; }

void check_options(const BarkMeshOptions& o) {
  require_range(o.radial_segments, 3, 256, "radial_segments");
  require_range(o.min_radial_segments, 3, 256, "min_radial_segments");
  require_positive(o.uv_scale_m, "uv_scale_m", {}, "m");
}

}  // namespace

MeshSizes bark_mesh_sizes(const Skeleton& skeleton, const BarkMeshOptions& options) {
  check_options(options);
  MeshSizes s;
  for (const Branch& br : skeleton.branches) {
    const size_t n = size_t(radial_count(skeleton, br, options));
    const size_t rings = size_t(ring_count(br));
    s.vertices += rings * (n + 1);  // +1: the seam vertex at u = 1 carries its own UV
    s.indices += (rings - 1) * n * 6;
  }
  return s;
}

void build_bark_mesh(const Skeleton& sk, const BarkMeshOptions& options, MeshVertex* vertices, uint32_t* indices) {
  check_options(options);
  size_t v = 0, ix = 0;
  std::vector<float> cos_t, sin_t;
  for (const Branch& br : sk.branches) {
    const int n = radial_count(sk, br, options);
    cos_t.resize(size_t(n) + 1);
    sin_t.resize(size_t(n) + 1);
    for (int k = 0; k <= n; ++k) {
      const float a = 2.0f * kPiF * float(k) / float(n);
      cos_t[size_t(k)] = dm::cos(a);
      sin_t[size_t(k)] = dm::sin(a);
    }
    const int rings = ring_count(br);
    const auto first_vertex = static_cast<uint32_t>(v);
    float along = 0.0f;  // metres from the branch base, for the bark texture's v
    for (int j = 0; j < rings; ++j) {
      const int i = std::min(j / 2, br.segment_count - 1);
      const auto s = size_t(br.first_segment + i);
      Vec3 center;
      Quat q;
      float radius, weight;
      if (j == rings - 1) {  // tip
        center = sk.tip(s);
        q = sk.rotation[s];
        radius = sk.radius_tip[s];
        weight = 1.0f;
      } else if (j % 2 == 1) {  // middle of segment i
        center = sk.base[s] + sk.axis(s) * (0.5f * sk.length[s]);
        q = sk.rotation[s];
        radius = 0.5f * (sk.radius_base[s] + sk.radius_tip[s]);
        weight = 1.0f;
      } else {  // joint at the base of segment i
        center = sk.base[s];
        const bool has_parent = sk.parent[s] >= 0;
        // Inside a branch the ring bisects the two segments' directions; the branch's first
        // ring keeps its own direction (its parent runs across it, not along it).
        q = (i > 0) ? glm::slerp(sk.rotation[s - 1], sk.rotation[s], 0.5f) : sk.rotation[s];
        radius = sk.radius_base[s];
        weight = has_parent ? 0.5f : 1.0f;
      }
      if (j > 0) along += 0.5f * sk.length[size_t(br.first_segment + std::min((j - 1) / 2, br.segment_count - 1))];
      const Vec3 x = q * Vec3(1.0f, 0.0f, 0.0f), y = q * Vec3(0.0f, 1.0f, 0.0f), z = q * Vec3(0.0f, 0.0f, 1.0f);
      // A tapered tube is a cone: its surface normal leans toward the tip by the taper slope
      // dr/dl, which keeps the shading of thick, fast-tapering trunks right.
      const float slope = (sk.radius_base[s] - sk.radius_tip[s]) / std::max(sk.length[s], 1e-9f);
      for (int k = 0; k <= n; ++k) {
        const Vec3 radial = cos_t[size_t(k)] * x + sin_t[size_t(k)] * y;
        MeshVertex& mv = vertices[v++];
        mv.position = center + radius * radial;
        const Vec3 normal = glm::normalize(radial + slope * z);
        mv.normal = normal;
        mv.uv = Vec2(float(k) / float(n), along / options.uv_scale_m);
        mv.segment = static_cast<uint32_t>(s);
        mv.weight = weight;
      }
    }
    const auto stride = static_cast<uint32_t>(n + 1);
    for (int j = 0; j + 1 < rings; ++j) {
      const uint32_t r0 = first_vertex + uint32_t(j) * stride, r1 = r0 + stride;
      for (uint32_t k = 0; k < uint32_t(n); ++k) {
        // Counter-clockwise seen from outside: around the ring (+u) then up the branch (+v).
        indices[ix++] = r0 + k;
        indices[ix++] = r0 + k + 1;
        indices[ix++] = r1 + k + 1;
        indices[ix++] = r0 + k;
        indices[ix++] = r1 + k + 1;
        indices[ix++] = r1 + k;
      }
    }
  }
}

Mesh build_bark_mesh(const Skeleton& skeleton, const BarkMeshOptions& options) {
  const MeshSizes s = bark_mesh_sizes(skeleton, options);
  Mesh m;
  m.vertices.resize(s.vertices);
  m.indices.resize(s.indices);
  build_bark_mesh(skeleton, options, m.vertices.data(), m.indices.data());
  return m;
}

Mesh build_leaf_model(float aspect, bool crossed) {
  require_range(aspect, 0.01, 4.0, "leaf aspect");
  const float h = 0.5f * aspect;
  Mesh m;
  auto quad = [&](Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, Vec3 normal) {
    const auto base = static_cast<uint32_t>(m.vertices.size());
    const Vec3 p[4] = {p0, p1, p2, p3};
    const Vec2 uv[4] = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
    for (int k = 0; k < 4; ++k) m.vertices.push_back({p[k], normal, uv[k], 0u, 1.0f});
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
  };
  // The blade along +y from the stalk at the origin, face normal +z (skeleton.h's leaf frame).
  quad({-h, 0.0f, 0.0f}, {h, 0.0f, 0.0f}, {h, 1.0f, 0.0f}, {-h, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  // The crossed card: the same blade turned 90 degrees about its length, normal +x.
  if (crossed) quad({0.0f, 0.0f, h}, {0.0f, 0.0f, -h}, {0.0f, 1.0f, -h}, {0.0f, 1.0f, h}, {1.0f, 0.0f, 0.0f});
  return m;
}

Mesh build_leaf_mesh(const Tree& tree, const Mesh& leaf_model, std::vector<uint32_t>* leaf_of_vertex) {
  const Skeleton& sk = tree.skeleton;
  const Leaves& lv = tree.leaves;
  const size_t nl = lv.count(), mv = leaf_model.vertices.size(), mi = leaf_model.indices.size();
  Mesh m;
  m.vertices.resize(nl * mv);
  m.indices.resize(nl * mi);
  if (leaf_of_vertex) leaf_of_vertex->resize(nl * mv);
  for (size_t i = 0; i < nl; ++i) {
    const auto s = size_t(lv.segment[i]);
    TREESWAY_CHECK(s < sk.size(), "leaf " + std::to_string(i) + " on segment " + std::to_string(s));
    // The paper's glTranslatef / glRotatef / glScalef on the one leaf model, in the rest pose.
    const Quat q = sk.rotation[s] * lv.rotation[i];
    const Vec3 origin = sk.base[s] + sk.rotation[s] * lv.position[i];
    const float size = lv.size[i];
    for (size_t k = 0; k < mv; ++k) {
      const MeshVertex& src = leaf_model.vertices[k];
      MeshVertex& dst = m.vertices[i * mv + k];
      dst.position = origin + q * (src.position * size);
      dst.normal = glm::normalize(q * src.normal);
      dst.uv = src.uv;
      dst.segment = static_cast<uint32_t>(s);
      dst.weight = 1.0f;
      if (leaf_of_vertex) (*leaf_of_vertex)[i * mv + k] = static_cast<uint32_t>(i);
    }
    const auto base = static_cast<uint32_t>(i * mv);
    for (size_t k = 0; k < mi; ++k) m.indices[i * mi + k] = base + leaf_model.indices[k];
  }
  return m;
}

}  // namespace treesway
