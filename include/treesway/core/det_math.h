// Elementary functions that give the same bits on every platform: sin, cos, exp, log, pow,
// atan2, asin, acos, hypot, from IEEE additions, multiplications, divisions and sqrt only.
//
// Why: the C libraries' versions differ in the last bit from one another (glibc vs musl, which
// the WebAssembly build uses) and even within glibc by CPU (its FMA variants), and one bit in a
// branch angle grows into a different tree and different motion. The library calls these
// wherever a result reaches a tree, the wind or the sway (docs/web.md, "Same bits"), so the
// browser build, the native one and every SIMD level agree bit for bit.
//
// Accuracy: double versions within a few units in the last place for the arguments the
// library uses (angles, |x| < 1e5 for sin / cos); float versions are the double ones rounded.
// Requires no contraction of a * b + c into fused multiply-adds (the project builds with ISO
// C++ and baseline targets, where GCC and clang do not contract; wasm has no FMA).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace treesway::dm {

namespace detail {

// sin and cos on [-pi/4, pi/4] (fdlibm's __kernel_sin / __kernel_cos coefficients).
inline double kernel_sin(double x) {
  const double z = x * x;
  const double r = 8.33333333332248946124e-03 +
                   z * (-1.98412698298579493134e-04 +
                        z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
  return x + x * z * (-1.66666666666666324348e-01 + z * r);
}
inline double kernel_cos(double x) {
  const double z = x * x;
  const double r = z * (4.16666666666666019037e-02 +
                        z * (-1.38888888888741095749e-03 +
                             z * (2.48015872894767294178e-05 +
                                  z * (-2.75573143513906633035e-07 +
                                       z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z * r);
}

// std::nearbyint(y) in the default rounding mode (to nearest, ties to even) for |y| < 2^51,
// inline: adding and subtracting 1.5 * 2^52 leaves y rounded to an integer (the sum has no
// fraction bits), and copysign gives a zero result y's sign as nearbyint does. The same bits
// as nearbyint, without its library call (on baseline x86-64, SSE2, it is one, and every
// register live across it is saved and restored around it).
inline double round_to_integer(double y) {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  return std::copysign((y + kShift) - kShift, y);
}

// x = k pi/2 + r, |r| <= ~pi/4; returns k mod 4. Cody-Waite with pi/2 in three parts (fdlibm's
// pio2_1, pio2_2, pio2_3: 33 + 33 + rest bits), exact products for |k| < 2^20; larger |x| is
// first reduced modulo 2 pi with fmod (exact, so still the same bits everywhere).
inline int reduce(double x, double& r) {
  if (!(std::fabs(x) < 1.0e6)) x = std::fmod(x, 6.28318530717958647692);
  const double k = round_to_integer(x * 6.36619772367581382433e-01);
  r = ((x - k * 1.57079632673412561417e+00) - k * 6.07710050630396597660e-11) - k * 2.02226624871116645580e-21;
  return static_cast<int>(static_cast<int64_t>(k) & 3);
}

}  // namespace detail

inline double sin(double x) {
  if (!std::isfinite(x)) return x - x;  // NaN
  double r;
  switch (detail::reduce(x, r)) {
    case 0: return detail::kernel_sin(r);
    case 1: return detail::kernel_cos(r);
    case 2: return -detail::kernel_sin(r);
    default: return -detail::kernel_cos(r);
  }
}
inline double cos(double x) {
  if (!std::isfinite(x)) return x - x;
  double r;
  switch (detail::reduce(x, r)) {
    case 0: return detail::kernel_cos(r);
    case 1: return -detail::kernel_sin(r);
    case 2: return -detail::kernel_cos(r);
    default: return detail::kernel_sin(r);
  }
}

/// sin x and cos x together: the same bits as sin(x) and cos(x), with the argument reduced
/// once and x^2 shared (where the library turns by an angle it needs both).
inline void sincos(double x, double& s, double& c) {
  if (!std::isfinite(x)) {
    s = c = x - x;
    return;
  }
  double r;
  const int k = detail::reduce(x, r);
  const double ks = detail::kernel_sin(r), kc = detail::kernel_cos(r);
  // The quadrant's swap and signs as bit operations, not a switch: for the angles of leaf
  // placement (a phyllotaxis spiral) k follows no pattern the branch predictor learns, and the
  // mispredicted jump cost more than the polynomials (44 -> 28 ns a call on random angles,
  // bench/results/tree.md run 7). k = 0: (ks, kc); 1: (kc, -ks); 2: (-ks, -kc); 3: (-kc, ks);
  // a negation is a flip of the sign bit, so the bits are those of the switch.
  uint64_t bs, bc;
  std::memcpy(&bs, &ks, sizeof bs);
  std::memcpy(&bc, &kc, sizeof bc);
  const uint64_t swap = (bs ^ bc) & (uint64_t(0) - uint64_t(k & 1));
  bs ^= swap ^ (uint64_t((k >> 1) & 1) << 63);
  bc ^= swap ^ (uint64_t(((k + 1) >> 1) & 1) << 63);
  std::memcpy(&s, &bs, sizeof bs);
  std::memcpy(&c, &bc, sizeof bc);
}

/// e^x: x = k ln 2 + r, |r| <= ln2 / 2, Taylor series of e^r to r^13 (error < 1e-17), times 2^k.
inline double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.78) return HUGE_VAL;
  if (x < -745.2) return 0.0;
  const double k = detail::round_to_integer(x * 1.44269504088896338700e+00);
  const double r = (x - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
  double p = 1.0 / 6227020800.0;  // 1/13!
  const double inv[] = {1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0, 1.0 / 362880.0, 1.0 / 40320.0,
                        1.0 / 5040.0,      1.0 / 720.0,      1.0 / 120.0,      1.0 / 24.0,     1.0 / 6.0,
                        0.5,               1.0,              1.0};
  for (double c : inv) p = p * r + c;
  return std::ldexp(p, static_cast<int>(k));
}

/// ln x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s), s = (m - 1) / (m + 1).
inline double log(double x) {
  if (std::isnan(x) || x < 0.0) return std::nan("");
  if (x == 0.0) return -HUGE_VAL;
  if (std::isinf(x)) return x;
  int e;
  double m = std::frexp(x, &e);  // [0.5, 1)
  if (m < 7.07106781186547524401e-01) {
    m *= 2.0;
    --e;
  }
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  double p = 1.0 / 23.0;
  for (int n = 21; n >= 1; n -= 2) p = p * z + 1.0 / n;
  const double de = static_cast<double>(e);
  return de * 6.93147180369123816490e-01 + (de * 1.90821492927058770002e-10 + 2.0 * s * p);
}

/// x^y for x >= 0 (what the library needs); x < 0 gives NaN unless y is an integer.
inline double pow(double x, double y) {
  if (y == 0.0) return 1.0;
  if (std::isnan(x) || std::isnan(y)) return x + y;
  if (x == 0.0) return y > 0.0 ? 0.0 : HUGE_VAL;
  if (x < 0.0) {
    if (std::nearbyint(y) != y) return std::nan("");
    const double v = exp(y * log(-x));
    return std::fmod(y, 2.0) == 0.0 ? v : -v;
  }
  return exp(y * log(x));
}

/// atan on [0, inf): reduced to |t| <= tan(pi/12) by 1/x and the pi/6 addition formula, then
/// its Taylor series to t^29.
inline double atan(double x) {
  if (std::isnan(x)) return x;
  const bool neg = x < 0.0;
  double a = std::fabs(x);
  double offset = 0.0;
  bool invert = false;
  if (a > 1.0) {
    a = 1.0 / a;
    invert = true;
  }
  if (a > 2.67949192431122706473e-01) {  // tan(pi/12)
    const double sqrt3 = 1.73205080756887729353;
    a = (a * sqrt3 - 1.0) / (a + sqrt3);
    offset = 5.23598775598298873077e-01;  // pi/6
  }
  const double z = a * a;
  double p = 1.0 / 29.0;
  for (int n = 27; n >= 1; n -= 2) p = p * -z + 1.0 / n;
  double r = offset + a * p;
  if (invert) r = 1.57079632679489661923 - r;
  return neg ? -r : r;
}
inline double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const double pi = 3.14159265358979323846;
  if (x == 0.0) {
    if (y == 0.0) return std::signbit(x) ? (std::signbit(y) ? -pi : pi) : y;
    return y > 0.0 ? pi / 2 : -pi / 2;
  }
  const double a = atan(y / x);
  if (x > 0.0) return a;
  return std::signbit(y) ? a - pi : a + pi;
}
inline double asin(double x) {
  if (!(std::fabs(x) <= 1.0)) return std::nan("");
  return atan2(x, std::sqrt((1.0 - x) * (1.0 + x)));
}
inline double acos(double x) {
  if (!(std::fabs(x) <= 1.0)) return std::nan("");
  return atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}
inline double hypot(double x, double y) { return std::sqrt(x * x + y * y); }

inline float sin(float x) { return static_cast<float>(sin(static_cast<double>(x))); }
inline float cos(float x) { return static_cast<float>(cos(static_cast<double>(x))); }
inline void sincos(float x, float& s, float& c) {
  double sd, cd;
  sincos(static_cast<double>(x), sd, cd);
  s = static_cast<float>(sd);
  c = static_cast<float>(cd);
}
inline float exp(float x) { return static_cast<float>(exp(static_cast<double>(x))); }
inline float log(float x) { return static_cast<float>(log(static_cast<double>(x))); }
inline float pow(float x, float y) { return static_cast<float>(pow(static_cast<double>(x), static_cast<double>(y))); }
inline float atan2(float y, float x) { return static_cast<float>(atan2(static_cast<double>(y), static_cast<double>(x))); }
inline float asin(float x) { return static_cast<float>(asin(static_cast<double>(x))); }
inline float acos(float x) { return static_cast<float>(acos(static_cast<double>(x))); }

}  // namespace treesway::dm
