// Internal: the wind sampled on a coarse lattice over one tree's bounding box (tree frame),
// trilinearly interpolated per segment and leaf. Sampling WindField once per lattice point
// per step instead of once per segment is what makes the sway solvers' cost independent of
// the wind model's cost. Resolution: with n points per axis over a box of side S the lattice
// resolves wind structures longer than about 2 S / (n - 1) (Nyquist); for a 20 m tree and
// n = 4 that is ~13 m, well below typical gust length scales of 50..300 m (ESDU 85020 integral
// length scales near the ground), so the interpolation loses little of the turbulence that
// drives whole-tree sway; branch-scale (~1 m) eddies are not represented.
#pragma once

#include <functional>
#include <vector>

#include "treesway/core/math.h"

namespace treesway::sim {

struct WindLattice {
  int n = 4;
  Vec3 lo{0.0f}, hi{1.0f};
  Vec3 scale{1.0f};          ///< (n - 1) / (hi - lo) per axis
  std::vector<Vec3> points;  ///< n^3 sample points, tree frame, x fastest
  std::vector<Vec3> v;       ///< velocities at `points`, tree frame, m/s

  /// Lays out an n^3 lattice over [lo, hi] (each side at least 1e-3 m).
  void setup(Vec3 box_lo, Vec3 box_hi, int points_per_axis);
  /// The velocities as three planes (x components, then y, then z), as the sway kernels read
  /// them (sim/kernel_data.h LatticeView).
  void to_planar(float* out) const {
    const size_t m = v.size();
    for (size_t k = 0; k < m; ++k) out[k] = v[k].x, out[m + k] = v[k].y, out[2 * m + k] = v[k].z;
  }
  void to_planar(std::vector<float>& out) const {
    out.resize(3 * v.size());
    to_planar(out.data());
  }
  /// Trilinear interpolation; points outside the box are clamped onto it.
  Vec3 sample(Vec3 p) const {
    // Written so that a non-finite p lands on the lattice (index 0) instead of out of it.
    const float top = static_cast<float>(n - 1) - 1e-4f;
    Vec3 g = (p - lo) * scale;
    g.x = g.x > 0.0f ? (g.x < top ? g.x : top) : 0.0f;
    g.y = g.y > 0.0f ? (g.y < top ? g.y : top) : 0.0f;
    g.z = g.z > 0.0f ? (g.z < top ? g.z : top) : 0.0f;
    const int ix = static_cast<int>(g.x), iy = static_cast<int>(g.y), iz = static_cast<int>(g.z);
    const float fx = g.x - static_cast<float>(ix), fy = g.y - static_cast<float>(iy), fz = g.z - static_cast<float>(iz);
    const Vec3* c = v.data() + (iz * n + iy) * n + ix;
    const int sy = n, sz = n * n;
    const Vec3 x00 = c[0] + (c[1] - c[0]) * fx;
    const Vec3 x10 = c[sy] + (c[sy + 1] - c[sy]) * fx;
    const Vec3 x01 = c[sz] + (c[sz + 1] - c[sz]) * fx;
    const Vec3 x11 = c[sz + sy] + (c[sz + sy + 1] - c[sz + sy]) * fx;
    const Vec3 y0 = x00 + (x10 - x00) * fy, y1 = x01 + (x11 - x01) * fy;
    return y0 + (y1 - y0) * fz;
  }
};

/// Fills lattice.v for time t (the caller knows where the tree stands in the world).
using WindSampler = std::function<void(double t, WindLattice& lattice)>;

}  // namespace treesway::sim
