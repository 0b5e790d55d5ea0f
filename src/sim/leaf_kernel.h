// Internal: the leaf flutter step (docs/physics.md "Leaves"; the model is described at the top
// of sim/leaves.cpp) for a block of kLanes consecutive leaves in SIMD lanes (8 or 16 at a
// time), or one lane at a time. All instantiations run the same operations in the same order
// (sim/lanes_scalar.h).
#pragma once

#include <cstddef>

#include "sim/kernel_data.h"
#include "sim/lane_math.h"

namespace treesway::sim::lanes {

/// sin on [-pi, pi] after range reduction: odd polynomial (Taylor to x^11), |error| < 3e-7.
template <class V>
inline V fast_sin(V x) {
  x = fnmadd(V::set(6.28318531f), vround(x * V::set(0.159154943f)), x);
  const V x2 = x * x;
  V p = fnmadd(x2, V::set(1.0f / 39916800.0f), V::set(1.0f / 362880));  // Horner
  p = fmadd(x2, p, V::set(-1.0f / 5040));
  p = fmadd(x2, p, V::set(1.0f / 120));
  p = fmadd(x2, p, V::set(-1.0f / 6));
  return x * fmadd(x2, p, V::set(1.0f));
}
/// cos and sin of h for |h| <= pi/4 (half of the leaf's clamp), Taylor, |error| < 4e-7.
template <class V>
inline void small_cos_sin(V h, V& c, V& s) {
  const V h2 = h * h;
  V pc = fmadd(h2, V::set(1.0f / 40320.0f), V::set(-1.0f / 720));  // Horner
  pc = fmadd(h2, pc, V::set(1.0f / 24));
  pc = fmadd(h2, pc, V::set(-0.5f));
  c = fmadd(h2, pc, V::set(1.0f));
  V ps = fmadd(h2, V::set(-1.0f / 5040), V::set(1.0f / 120));
  ps = fmadd(h2, ps, V::set(-1.0f / 6));
  s = h * fmadd(h2, ps, V::set(1.0f));
}

/// Lanes [lane0, lane0 + V::width) of block k; stores lanes [lane0, lane_end) only.
template <class V>
void leaf_step_lanes(const LeafKernelArgs& a, std::ptrdiff_t k, int lane0, int lane_end) {
  constexpr int W = V::width;
  const LeafLaneBlock& B = a.blocks[k];
  LeafStateBlock& S = a.state[k];
  // The posed frame of each lane's segment.
  using I = typename V::Int;
  const I seg = I::load(B.seg + lane0), seg4 = seg * I::set(4), seg3 = seg * I::set(3);
  const Q4<V> q{gather(a.rot, seg4), gather(a.rot + 1, seg4), gather(a.rot + 2, seg4), gather(a.rot + 3, seg4)};
  const V3<V> sb{gather(a.base, seg3), gather(a.base + 1, seg3), gather(a.base + 2, seg3)};
  V3<V> ex, ey, ez;
  axes(q, ex, ey, ez);  // the columns of the segment's rotation matrix
  auto to_world = [&](const float (&v)[3][kLanes]) {
    const V x = V::load(v[0] + lane0), y = V::load(v[1] + lane0), z = V::load(v[2] + lane0);
    return madd(madd(ex * x, ey, y), ez, z);
  };
  const V3<V> p = sb + to_world(B.pos);
  const V3<V> u = sample(a.lattice, p);
  const V3<V> n = to_world(B.normal), wdir = to_world(B.width);
  const V zero = V::zero(), one = V::set(1.0f);
  const V u2 = dot(u, u);
  // (C_D |sin a| sin a + C_L sin 2a cos a) |u|^2 on the face normal, and the cross-flow share
  // that twists the blade; nothing in still air (u2 tiny: no division by |u|).
  const auto moving = u2 > V::set(1e-8f);
  const V um = select(moving, vsqrt(u2), one), un = dot(u, n);
  const V ut2 = vmax(zero, fnmadd(un, un, u2));
  V fn = select(moving, fmadd(V::set(a.cd) * vabs(un), un, V::set(2.0f * a.cl) * un * ut2 / um), zero);
  const V cross = select(moving, vmax(vmin(dot(u, wdir) / um, one), -one), zero);
  // Unresolved small eddies shed near the leaf's own frequency (docs/physics.md).
  const V phase = fmadd(V::load(B.flutter_omega + lane0), V::set(a.time), V::load(B.flutter_phase + lane0));
  fn = fn * fmadd(V::set(a.flutter), fast_sin(phase), one);
  const V gf = V::load(B.flap_gain + lane0), gt = V::load(B.twist_gain + lane0);
  const V wf = V::load(B.omega_flap + lane0), wt = V::load(B.omega_twist + lane0);
  const V f_flap = gf * fn, f_twist = -(gt * fn * cross);
  const V aero = V::set(a.cd + a.cl) * u2;
  const V kf = fmadd(gf, aero, wf * wf), kt = fmadd(gt, aero, wt * wt);
  const V zeta2 = V::set(a.zeta2), dt = V::set(a.dt), dt2 = dt * dt;
  const V cf = zeta2 * vsqrt(kf), ct = zeta2 * vsqrt(kt);
  V flap = V::load(S.flap + lane0), twist = V::load(S.twist + lane0);
  V flap_rate = V::load(S.flap_rate + lane0), twist_rate = V::load(S.twist_rate + lane0);
  // Backward Euler on stiffness and damping: unconditionally stable.
  flap_rate = fmadd(dt, fnmadd(kf, flap, f_flap), flap_rate) / fmadd(dt2, kf, fmadd(dt, cf, one));
  twist_rate = fmadd(dt, fnmadd(kt, twist, f_twist), twist_rate) / fmadd(dt2, kt, fmadd(dt, ct, one));
  flap = fmadd(dt, flap_rate, flap);
  twist = fmadd(dt, twist_rate, twist);
  const V amax = V::set(a.max_angle);
  const auto flap_over = vabs(flap) > amax, twist_over = vabs(twist) > amax;
  flap = select(flap_over, vcopysign(amax, flap), flap);
  flap_rate = select(flap_over, zero, flap_rate);
  twist = select(twist_over, vcopysign(amax, twist), twist);
  twist_rate = select(twist_over, zero, twist_rate);
  // Flap about local x, then twist about the (flapped) blade axis local y:
  // (cf, sf, 0, 0) * (ct, 0, st, 0) in (w, x, y, z).
  V c_f, s_f, c_t, s_t;
  const V half = V::set(0.5f);
  small_cos_sin(half * flap, c_f, s_f);
  small_cos_sin(half * twist, c_t, s_t);
  const V rx = s_f * c_t, ry = c_f * s_t, rz = s_f * s_t, rw = c_f * c_t;
  if (lane0 + W <= lane_end) {  // all lanes stored
    flap.store(S.flap + lane0), twist.store(S.twist + lane0);
    flap_rate.store(S.flap_rate + lane0), twist_rate.store(S.twist_rate + lane0);
    store_interleaved4(a.leaf_rot + 4 * (k * kLanes + lane0), rx, ry, rz, rw);
    return;
  }
  alignas(64) float out[8][W];
  flap.store(out[0]), twist.store(out[1]), flap_rate.store(out[2]), twist_rate.store(out[3]);
  rx.store(out[4]), ry.store(out[5]), rz.store(out[6]), rw.store(out[7]);
  for (int l = 0; l < W && lane0 + l < lane_end; ++l) {
    const int j = lane0 + l;
    S.flap[j] = out[0][l], S.twist[j] = out[1][l], S.flap_rate[j] = out[2][l], S.twist_rate[j] = out[3][l];
    float* r = a.leaf_rot + 4 * (k * kLanes + j);
    r[0] = out[4][l], r[1] = out[5][l], r[2] = out[6][l], r[3] = out[7][l];
  }
}

/// Whole blocks [k0, k1), V::width lanes at a time (leaf_step_blocks_*).
template <class V>
void leaf_step_blocks(const LeafKernelArgs& a, std::ptrdiff_t k0, std::ptrdiff_t k1) {
  for (std::ptrdiff_t k = k0; k < k1; ++k)
    for (int l = 0; l < kLanes; l += V::width) leaf_step_lanes<V>(a, k, l, kLanes);
}

}  // namespace treesway::sim::lanes
