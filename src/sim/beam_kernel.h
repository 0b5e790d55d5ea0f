// Internal: the beam solver's pose-and-load pass (docs/physics.md "The beam solver") for one
// lane group: up to eight branches of one level posed side by side, one per SIMD lane. A
// branch is a serial chain (each segment's frame is its predecessor's times a bend), but the
// branches of one level are independent, so the chain is walked for eight branches at once.
// The template runs on sim/lanes_scalar.h (one lane at a time) and sim/lanes_avx2.h (eight);
// both execute the same operations in the same order and give bit-identical poses and loads.
#pragma once

#include <cstddef>

#include "sim/kernel_data.h"
#include "sim/lane_math.h"

namespace treesway::sim::lanes {

/// Lanes [lane0, lane0 + V::width) of group gi.
template <class V>
void beam_pose_group(const BeamKernelArgs& a, int32_t gi, int lane0) {
  constexpr int W = V::width;
  const BeamLaneGroup& g = a.groups[gi];
  // The parent segment's posed frame and the modal state of each lane's branch.
  alignas(32) float pr[4][W], pb[3][W], q[4][W], v[4][W];
  for (int l = 0; l < W; ++l) {
    const int32_t b = g.branch[lane0 + l];
    const int32_t ps = b >= 0 ? a.parent_segment[b] : -1;
    for (int c = 0; c < 4; ++c) pr[c][l] = ps >= 0 ? a.rot[4 * ps + c] : (c == 3 ? 1.0f : 0.0f);
    for (int c = 0; c < 3; ++c) pb[c][l] = ps >= 0 ? a.base[3 * ps + c] : 0.0f;
    for (int c = 0; c < 4; ++c) q[c][l] = b >= 0 ? a.state[8 * b + c] : 0.0f;
    for (int c = 0; c < 4; ++c) v[c][l] = b >= 0 ? a.state[8 * b + 4 + c] : 0.0f;
  }
  Q4<V> rp{V::load(pr[0]), V::load(pr[1]), V::load(pr[2]), V::load(pr[3])};
  V3<V> bp{V::load(pb[0]), V::load(pb[1]), V::load(pb[2])};
  if (a.modes != nullptr) {
    // Advance the modal state over dt: the exact transition of q'' + 2 zeta w q' + w^2 q = f
    // for the force f gathered by the previous pass held over the step, then the implicit
    // aerodynamic damping (split step): v /= 1 + c_a dt.
    alignas(32) float f[4][W], ca[2][W];
    for (int l = 0; l < W; ++l) {
      const int32_t b = g.branch[lane0 + l];
      for (int c = 0; c < 4; ++c) f[c][l] = b >= 0 ? a.loads[b].f[c] : 0.0f;
      for (int c = 0; c < 2; ++c) ca[c][l] = b >= 0 ? a.loads[b].ca[c] : 0.0f;
    }
    const BeamLaneModes& m = a.modes[gi];
    const V dt = V::set(a.dt), one = V::set(1.0f);
    for (int c = 0; c < 4; ++c) {
      const int j = c & 1;  // x mode 0, x mode 1, y mode 0, y mode 1
      const V qs = V::load(f[c]) * V::load(m.inv_w2[j] + lane0), dq = V::load(q[c]) - qs, vc = V::load(v[c]);
      const V qn = qs + V::load(m.a11[j] + lane0) * dq + V::load(m.a12[j] + lane0) * vc;
      const V vn = V::load(m.a21[j] + lane0) * dq + V::load(m.a22[j] + lane0) * vc;
      qn.store(q[c]);
      (vn / (one + V::load(ca[j]) * dt)).store(v[c]);
    }
    for (int l = 0; l < W; ++l) {
      const int32_t b = g.branch[lane0 + l];
      if (b < 0) continue;
      for (int c = 0; c < 4; ++c) a.state[8 * b + c] = q[c][l], a.state[8 * b + 4 + c] = v[c][l];
    }
  }
  const V q0 = V::load(q[0]), q1 = V::load(q[1]), q2 = V::load(q[2]), q3 = V::load(q[3]);
  const V v0 = V::load(v[0]), v1 = V::load(v[1]), v2 = V::load(v[2]), v3 = V::load(v[3]);
  V3<V> pex, pey, pez;
  axes(rp, pex, pey, pez);  // the parent's frame: the directions this branch bends in

  const V maxb = V::set(a.max_bend), maxb2 = V::set(a.max_bend * a.max_bend), inv_ur = V::set(a.inv_ur);
  const V one = V::set(1.0f), two = V::set(2.0f), zero = V::zero();
  const V c8 = V::set(1.0f / 8.0f), c384 = V::set(1.0f / 384.0f), half = V::set(0.5f), c48 = V::set(1.0f / 48.0f),
          c3840 = V::set(1.0f / 3840.0f);
  V f0 = zero, f1 = zero, f2 = zero, f3 = zero, ca0 = zero, ca1 = zero, csum = zero;
  V3<V> total{zero, zero, zero}, m0 = total, m1 = total, m2 = total;  // moment columns: sum F r_c
  const BeamLaneStep* st = a.steps + g.first_step;
  const V3<V> origin = bp + rotate(rp, V3<V>{V::load(st->off[0] + lane0), V::load(st->off[1] + lane0),
                                             V::load(st->off[2] + lane0)});  // the branch base, posed
  for (int32_t k = 0; k < g.steps; ++k, ++st) {
    const V ds0 = V::load(st->dslope[0] + lane0), ds1 = V::load(st->dslope[1] + lane0);
    const V phi0 = V::load(st->phi[0] + lane0), phi1 = V::load(st->phi[1] + lane0);
    // Bend relative to the predecessor from the modal slope difference at the midpoints,
    // limited to max_bend (maxb2 / a2 < 1 only where the limit applies: no division by 0).
    V tx = ds0 * q0 + ds1 * q1, ty = ds0 * q2 + ds1 * q3;
    V a2 = tx * tx + ty * ty;
    const auto over = a2 > maxb2;
    const V sc = select(over, maxb / vsqrt(vmax(a2, maxb2)), one);
    tx *= sc, ty *= sc;
    a2 = select(over, maxb2, a2);
    // Rotation vector (-ty, tx, 0): bending toward +x turns the axis about +y. The unit
    // quaternion (cos(a/2), r sin(a/2)/a) by its Taylor series: |a| <= max_bend (< pi/2) keeps
    // the error below 1e-6 at 25 degrees, with no sqrt or normalisation.
    const V a4 = a2 * a2;
    const V cw = one - a2 * c8 + a4 * c384;
    const V sh = half - a2 * c48 + a4 * c3840;
    const V bx = -ty * sh, by = tx * sh;
    // rel * bend with bend = (bx, by, 0, cw): off the serial chain, which is then one product.
    const V rx = V::load(st->rel[0] + lane0), ry = V::load(st->rel[1] + lane0), rz = V::load(st->rel[2] + lane0),
            rw = V::load(st->rel[3] + lane0);
    const Q4<V> rb{rw * bx + rx * cw - rz * by, rw * by + ry * cw + rz * bx, rz * cw + rx * by - ry * bx,
                   rw * cw - rx * bx - ry * by};
    bp = bp + rotate(rp, V3<V>{V::load(st->off[0] + lane0), V::load(st->off[1] + lane0), V::load(st->off[2] + lane0)});
    // Products of unit quaternions stay unit to rounding (~1e-7 per product): no renormalising.
    rp = qmul(rp, rb);
    {
      alignas(32) float out[7][W];
      rp.x.store(out[0]), rp.y.store(out[1]), rp.z.store(out[2]), rp.w.store(out[3]);
      bp.x.store(out[4]), bp.y.store(out[5]), bp.z.store(out[6]);
      for (int l = 0; l < W; ++l) {
        const int32_t s = st->seg[lane0 + l];
        if (s < 0) continue;
        float* r = a.rot + 4 * std::size_t(s);
        float* p = a.base + 3 * std::size_t(s);
        r[0] = out[0][l], r[1] = out[1][l], r[2] = out[2][l], r[3] = out[3][l];
        p[0] = out[4][l], p[1] = out[5][l], p[2] = out[6][l];
      }
    }
    V3<V> ex, ey, ez;
    axes(rp, ex, ey, ez);
    const V3<V> mid = bp + ez * V::load(st->half_len + lane0);
    // Drag on the wind across the (deformed) axis; the branch's own motion enters as implicit
    // damping (the linearised drag), see BeamSolver::step.
    V3<V> w = sample(a.lattice, mid);
    w = w - ez * dot(w, ez);
    const V wm = vsqrt(dot(w, w));
    const V kd = V::load(st->drag_k + lane0) + V::load(st->leaf_k + lane0) / (one + wm * inv_ur);  // leaves reconfigure
    const V3<V> F = w * (kd * wm);
    const V Fx = dot(F, ex), Fy = dot(F, ey);
    f0 += Fx * phi0, f1 += Fx * phi1, f2 += Fy * phi0, f3 += Fy * phi1;
    // dF/dv = k (|w| I + w w^T / |w|) ~ 2 k |w| along the wind, plus k |v| so that motion in
    // still air is damped quadratically.
    const V vx = phi0 * v0 + phi1 * v1, vy = phi0 * v2 + phi1 * v3;
    const V c = kd * (two * wm + vsqrt(vx * vx + vy * vy));
    ca0 += c * phi0 * phi0, ca1 += c * phi1 * phi1, csum += c;
    total = total + F;
    const V3<V> r = mid - origin;
    m0 = m0 + F * r.x, m1 = m1 + F * r.y, m2 = m2 + F * r.z;
  }
  alignas(32) float out[28][W];
  const V* const vals[28] = {&f0,    &f1,    &f2,    &f3,    &ca0,   &ca1,   &csum,  &total.x, &total.y, &total.z,
                             &pex.x, &pex.y, &pex.z, &pey.x, &pey.y, &pey.z, &pez.x, &pez.y,   &pez.z,   &m0.x,
                             &m0.y,  &m0.z,  &m1.x,  &m1.y,  &m1.z,  &m2.x,  &m2.y,  &m2.z};
  for (int j = 0; j < 28; ++j) vals[j]->store(out[j]);
  for (int l = 0; l < W; ++l) {
    const int32_t b = g.branch[lane0 + l];
    if (b < 0) continue;
    BeamBranchLoad& o = a.loads[b];
    for (int j = 0; j < 4; ++j) o.f[j] = out[j][l];
    o.ca[0] = out[4][l], o.ca[1] = out[5][l], o.csum = out[6][l];
    for (int j = 0; j < 3; ++j) {
      o.total[j] = out[7 + j][l];
      o.ex[j] = out[10 + j][l], o.ey[j] = out[13 + j][l], o.ez[j] = out[16 + j][l];
    }
    for (int j = 0; j < 9; ++j) o.moment[j] = out[19 + j][l];
  }
}

}  // namespace treesway::sim::lanes
