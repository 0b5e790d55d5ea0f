// IFS maps: singular values, map counts, the contraction check, sampling one branch's maps.
#include "treesway/core/det_math.h"
#include "treesway/ifs/ifs.h"

#include "ifs/ifs_param_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace treesway::ifs {

double largest_singular_value(const Mat3& a) {
  // M = A^T A is symmetric positive semi-definite; its eigenvalues are the squared singular
  // values of A. Cyclic Jacobi: each rotation zeroes one off-diagonal pair; converges
  // quadratically, a handful of sweeps for 3x3 (Golub & Van Loan 2013, algorithm 8.5.3).
  double m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += double(a[i][k]) * double(a[j][k]);  // glm: a[col][row]
      m[i][j] = s;
    }
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    const double diag = m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (m[p][q] == 0.0) continue;
        // Symmetric Schur decomposition of the 2x2 block (p, q).
        const double tau = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
        const double t = (tau >= 0.0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
        for (int k = 0; k < 3; ++k) {  // M <- M J (columns p, q)
          const double mkp = m[k][p], mkq = m[k][q];
          m[k][p] = c * mkp - s * mkq;
          m[k][q] = s * mkp + c * mkq;
        }
        for (int k = 0; k < 3; ++k) {  // M <- J^T M (rows p, q)
          const double mpk = m[p][k], mqk = m[q][k];
          m[p][k] = c * mpk - s * mqk;
          m[q][k] = s * mpk + c * mqk;
        }
      }
  }
  const double lmax = std::max({m[0][0], m[1][1], m[2][2], 0.0});
  return std::sqrt(lmax);
}

const char* pattern_name(Pattern p) {
  switch (p) {
    case Pattern::monopodial: return "monopodial";
    case Pattern::sympodial: return "sympodial";
    case Pattern::dichotomous: return "dichotomous";
  }
  return "?";
}

static int apical_maps(Pattern p) {
  return p == Pattern::sympodial ? 1 : p == Pattern::dichotomous ? 2 : 0;
}

int maps_at_level(const IfsParams& p, int level) {
  if (level >= p.depth) return 0;
  int n = apical_maps(p.pattern);
  for (const MapGroup& g : p.maps)
    if (g.applies(level)) n += g.map_count();
  return n;
}

static float level_fraction(const IfsParams& p, int level) {
  return p.depth > 0 ? std::clamp(float(level) / float(p.depth), 0.0f, 1.0f) : 0.0f;
}

int segments_at_level(const IfsParams& p, int level) {
  const float u = level_fraction(p, level);
  return std::max(1, int(std::lround(p.trunk.segments[0] + (p.trunk.segments[1] - p.trunk.segments[0]) * u)));
}

static size_t mul_sat(size_t a, size_t b) {
  if (a != 0 && b > std::numeric_limits<size_t>::max() / a) return std::numeric_limits<size_t>::max();
  return a * b;
}
static size_t add_sat(size_t a, size_t b) {
  return a > std::numeric_limits<size_t>::max() - b ? std::numeric_limits<size_t>::max() : a + b;
}

std::vector<size_t> branch_counts(const IfsParams& p) {
  std::vector<size_t> n(size_t(std::max(p.depth, 0)) + 1, 0);
  n[0] = 1;
  for (int k = 0; k < p.depth; ++k) n[size_t(k) + 1] = mul_sat(n[size_t(k)], size_t(maps_at_level(p, k)));
  return n;
}

size_t segment_count(const IfsParams& p) {
  const std::vector<size_t> n = branch_counts(p);
  size_t total = 0;
  for (size_t k = 0; k < n.size(); ++k) total = add_sat(total, mul_sat(n[k], size_t(segments_at_level(p, int(k)))));
  return total;
}

static std::string fmt2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

static double worst_factor(float angle_deg, float length, float radius) {
  MapInstance m;
  m.angle_rad = float(radians(angle_deg));
  m.length_scale = length;
  m.radius_scale = radius;
  return contraction_factor(m.affine());
}

double ifs_factor(const IfsParams& p) {
  double c = 0.0;
  for (const MapGroup& g : p.maps)
    c = std::max(c, worst_factor(g.angle_deg[0], std::max(g.length_scale[0], g.length_scale[1]) + g.length_variation,
                                 std::max(g.radius_scale[0], g.radius_scale[1]) + g.radius_variation));
  if (apical_maps(p.pattern) > 0)
    c = std::max(c, worst_factor(p.apex.angle_deg, p.apex.length_scale + p.apex.length_variation,
                                 p.apex.radius_scale + p.apex.radius_variation));
  return c;
}

static void check_one(const SourceLocation& where, const std::string& name, float angle_deg, float length,
                      float radius) {
  const double c = worst_factor(angle_deg, length, radius);
  if (!(c < 1.0))
    throw InputError(where, "'" + name + "': contraction factor " + fmt2(c) +
                                " >= 1 (a map must shrink: length_scale and radius_scale, plus their variation, < 1)");
}

void check_contraction(const IfsParams& p) {
  for (const MapGroup& g : p.maps)
    check_one(g.where, g.name, g.angle_deg[0], std::max(g.length_scale[0], g.length_scale[1]) + g.length_variation,
              std::max(g.radius_scale[0], g.radius_scale[1]) + g.radius_variation);
  if (apical_maps(p.pattern) > 0)
    check_one(p.apex.where, "apex", p.apex.angle_deg, p.apex.length_scale + p.apex.length_variation,
              p.apex.radius_scale + p.apex.radius_variation);
}

void validate(const IfsParams& p) {
  config::check_rows(p, ifs_top_rows(), "");
  config::check_rows(p.trunk, trunk_rows(), "trunk.");
  for (const MapGroup& g : p.maps) {
    config::check_rows(g, map_rows(), "", g.where);
    require_range(g.level_min, 0, 255, "levels", g.where);
    require_range(g.level_max, g.level_min, 255, "levels", g.where);
  }
  config::check_rows(p.apex, apex_rows(), "apex.", p.apex.where);
  check_contraction(p);
}

Quat MapInstance::rotation() const {
  const Quat rz = angle_axis(azimuth_rad, Vec3(0, 0, 1));
  const Quat rx = angle_axis(angle_rad, Vec3(1, 0, 0));
  const Quat rr = angle_axis(roll_rad, Vec3(0, 0, 1));
  return rz * rx * rr;
}

AffineMap MapInstance::affine() const {
  const Mat3 r = glm::mat3_cast(rotation());
  Mat3 s(1.0f);
  s[0][0] = radius_scale;
  s[1][1] = radius_scale;
  s[2][2] = length_scale;
  return {r * s, Vec3(0.0f, 0.0f, attach)};
}

// Angle, roll, length and radius scale of one map of group g at position u (0..1) along the
// group, with their random variation, drawn in this fixed order. Shared by sample_children
// and sample_map so the two cannot drift apart.
static void draw_shape(const MapGroup& g, float u, Pcg32& rng, MapInstance& c) {
  constexpr float kDeg = kPiF / 180.0f;
  const float angle = g.angle_deg[0] + (g.angle_deg[1] - g.angle_deg[0]) * u;
  c.angle_rad = std::clamp(angle + g.angle_variation_deg * rng.symmetric(), 0.0f, 180.0f) * kDeg;
  c.roll_rad = (g.roll_deg + g.roll_variation_deg * rng.symmetric()) * kDeg;
  const float ls = g.length_scale[0] + (g.length_scale[1] - g.length_scale[0]) * u;
  const float rs = g.radius_scale[0] + (g.radius_scale[1] - g.radius_scale[0]) * u;
  c.length_scale = std::max(1e-4f, ls + g.length_variation * rng.symmetric());
  c.radius_scale = std::max(1e-4f, rs + g.radius_variation * rng.symmetric());
}

// Apical map `m` (sympodial: one, dichotomous: a fork's two, 180 degrees apart): azimuth,
// angle, length and radius scale with their random variation, drawn in this fixed order.
// Shared by sample_children and sample_map, as draw_shape is.
static MapInstance draw_apex(const ApexParams& a, int m, Pcg32& rng) {
  constexpr float kDeg = kPiF / 180.0f;
  MapInstance c;
  c.attach = 1.0f;
  c.azimuth_rad = (a.divergence_deg + a.divergence_variation_deg * rng.symmetric() + 180.0f * float(m)) * kDeg;
  c.angle_rad = std::clamp(a.angle_deg + a.angle_variation_deg * rng.symmetric(), 0.0f, 180.0f) * kDeg;
  c.length_scale = std::max(1e-4f, a.length_scale + a.length_variation * rng.symmetric());
  c.radius_scale = std::max(1e-4f, a.radius_scale + a.radius_variation * rng.symmetric());
  return c;
}

void sample_children(const IfsParams& p, int level, Pcg32& rng, std::vector<MapInstance>& out) {
  out.clear();
  if (level >= p.depth) return;
  constexpr float kDeg = kPiF / 180.0f;
  float azimuth = rng.uniform() * 2.0f * kPiF;  // where the parent's phyllotactic spiral starts
  for (size_t gi = 0; gi < p.maps.size(); ++gi) {
    const MapGroup& g = p.maps[gi];
    if (!g.applies(level)) continue;
    for (int j = 0; j < g.nodes; ++j) {
      const float u = g.nodes > 1 ? float(j) / float(g.nodes - 1) : 0.0f;
      const float attach = std::clamp(g.attach[0] + (g.attach[1] - g.attach[0]) * u + g.attach_variation * rng.symmetric(), 0.0f, 1.0f);
      azimuth += (g.divergence_deg + g.divergence_variation_deg * rng.symmetric()) * kDeg;
      for (int m = 0; m < g.per_node; ++m) {
        MapInstance c;
        c.attach = attach;
        c.azimuth_rad = azimuth + 2.0f * kPiF * float(m) / float(g.per_node);
        draw_shape(g, u, rng, c);
        c.group = static_cast<int>(gi);
        out.push_back(c);
      }
    }
  }
  const int apical = apical_maps(p.pattern);
  for (int m = 0; m < apical; ++m) out.push_back(draw_apex(p.apex, m, rng));
}

MapInstance sample_map(const IfsParams& p, int level, int index, float azimuth0, Pcg32& rng) {
  // The same numbers sample_children draws for this map, except that the spiral position is
  // computed in closed form (start + (node + 1) * divergence) instead of accumulated.
  constexpr float kDeg = kPiF / 180.0f;
  float azimuth = azimuth0;
  for (const MapGroup& g : p.maps) {
    if (!g.applies(level)) continue;
    if (index >= g.map_count()) {
      index -= g.map_count();
      azimuth += float(g.nodes) * g.divergence_deg * kDeg;
      continue;
    }
    const int j = index / g.per_node, m = index % g.per_node;
    const float u = g.nodes > 1 ? float(j) / float(g.nodes - 1) : 0.0f;
    MapInstance c;
    c.attach = std::clamp(g.attach[0] + (g.attach[1] - g.attach[0]) * u + g.attach_variation * rng.symmetric(), 0.0f, 1.0f);
    azimuth += (float(j + 1) * g.divergence_deg + g.divergence_variation_deg * rng.symmetric()) * kDeg;
    c.azimuth_rad = azimuth + 2.0f * kPiF * float(m) / float(g.per_node);
    draw_shape(g, u, rng, c);
    return c;
  }
  return draw_apex(p.apex, index, rng);
}

}  // namespace treesway::ifs
