// Internal: vectors, quaternions and lattice sampling on lane types (sim/lanes_scalar.h,
// sim/lanes_avx2.h). Templates only: instantiated with internal-linkage lane types.
#pragma once

#include "sim/kernel_data.h"

namespace treesway::sim::lanes {

template <class V>
struct V3 {
  V x, y, z;
};
template <class V>
struct Q4 {
  V x, y, z, w;
};

template <class V>
inline V dot(const V3<V>& a, const V3<V>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class V>
inline V3<V> operator+(const V3<V>& a, const V3<V>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class V>
inline V3<V> operator-(const V3<V>& a, const V3<V>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class V>
inline V3<V> operator*(const V3<V>& a, V s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class V>
inline V3<V> cross(const V3<V>& a, const V3<V>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// Hamilton product p q (the rotation q first, then p), as glm's quat operator*.
template <class V>
inline Q4<V> qmul(const Q4<V>& p, const Q4<V>& q) {
  return {p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y, p.w * q.y + p.y * q.w + p.z * q.x - p.x * q.z,
          p.w * q.z + p.z * q.w + p.x * q.y - p.y * q.x, p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z};
}
/// q v q* for a unit quaternion: v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z).
template <class V>
inline V3<V> rotate(const Q4<V>& q, const V3<V>& v) {
  const V3<V> u{q.x, q.y, q.z};
  const V3<V> uv = cross(u, v), uuv = cross(u, uv);
  const V two = V::set(2.0f);
  return v + (uv * q.w + uuv) * two;
}
/// The columns of q's rotation matrix: the segment frame's x, y and z (axis) directions.
template <class V>
inline void axes(const Q4<V>& q, V3<V>& ex, V3<V>& ey, V3<V>& ez) {
  const V one = V::set(1.0f), two = V::set(2.0f);
  const V xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const V xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const V wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  ex = {one - two * (yy + zz), two * (xy + wz), two * (xz - wy)};
  ey = {two * (xy - wz), one - two * (xx + zz), two * (yz + wx)};
  ez = {two * (xz + wy), two * (yz - wx), one - two * (xx + yy)};
}

/// Trilinear interpolation in the lattice, points outside clamped onto it; a non-finite
/// coordinate lands on index 0 (the comparisons are false for NaN). Same arithmetic as
/// WindLattice::sample.
template <class V>
inline V3<V> sample(const LatticeView& L, const V3<V>& p) {
  const V top = V::set(static_cast<float>(L.n - 1) - 1e-4f), zero = V::zero();
  V gx = (p.x - V::set(L.lo[0])) * V::set(L.scale[0]);
  V gy = (p.y - V::set(L.lo[1])) * V::set(L.scale[1]);
  V gz = (p.z - V::set(L.lo[2])) * V::set(L.scale[2]);
  gx = select(gx > zero, vmin(gx, top), zero);
  gy = select(gy > zero, vmin(gy, top), zero);
  gz = select(gz > zero, vmin(gz, top), zero);
  const V cx = to_float(to_int(gx)), cy = to_float(to_int(gy)), cz = to_float(to_int(gz));  // cell corner
  const V fx = gx - cx, fy = gy - cy, fz = gz - cz;
  // The flat index (of the corner's x component) in float arithmetic, exact for n <= 16:
  // float multiplies have a third of the latency of 32-bit integer ones.
  const V n = V::set(static_cast<float>(L.n));
  const auto idx = to_int(((cz * n + cy) * n + cx) * V::set(3.0f));
  const int sy = 3 * L.n, sz = 3 * L.n * L.n;
  V3<V> out;
  V* const comp[3] = {&out.x, &out.y, &out.z};
  for (int c = 0; c < 3; ++c) {
    const float* b = L.v + c;
    const V c000 = gather(b, idx), c100 = gather(b + 3, idx);
    const V c010 = gather(b + sy, idx), c110 = gather(b + sy + 3, idx);
    const V c001 = gather(b + sz, idx), c101 = gather(b + sz + 3, idx);
    const V c011 = gather(b + sz + sy, idx), c111 = gather(b + sz + sy + 3, idx);
    const V x00 = c000 + (c100 - c000) * fx, x10 = c010 + (c110 - c010) * fx;
    const V x01 = c001 + (c101 - c001) * fx, x11 = c011 + (c111 - c011) * fx;
    const V y0 = x00 + (x10 - x00) * fy, y1 = x01 + (x11 - x01) * fy;
    *comp[c] = y0 + (y1 - y0) * fz;
  }
  return out;
}

}  // namespace treesway::sim::lanes
