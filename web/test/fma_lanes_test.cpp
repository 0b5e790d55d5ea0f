// The fused multiply-add of the browser module's kernels, SIMD (sim/lanes_wasm128.h, f64x2)
// and portable (sim/lanes_scalar.h's exact_fmaf: musl's fmaf is not exact in wasm), against
// a reference in IEEE binary128 (long double in wasm: the product is exact and the sum of the
// cases here is too, so one rounding to float), bit for bit, lane by lane:
// crafted cases (double-sum midpoints that the fast path must hand to the exact path, tiny and
// subnormal results, signed zeros, infinities, cancellations) and random operands over the
// whole float range. Built by cmake/web.cmake with -msimd128 for node; scripts/test-web.sh
// runs it. Exit 0: all equal; 1: the first mismatches are printed.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>

#include "sim/lanes_scalar.h"
#include "sim/lanes_wasm128.h"

namespace {

using treesway::sim::lanes::F1;
using treesway::sim::lanes::F4;

float reference(float a, float b, float c) {
  return static_cast<float>(static_cast<long double>(a) * static_cast<long double>(b) + static_cast<long double>(c));
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
float from_bits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

long checked = 0, failed = 0;

// Four triples at once through the lanes, each lane against std::fma.
void check4(const float* a, const float* b, const float* c) {
  alignas(16) float r[4], n[4];
  fmadd(F4::load(a), F4::load(b), F4::load(c)).store(r);
  fnmadd(F4::load(a), F4::load(b), F4::load(c)).store(n);
  for (int l = 0; l < 4; ++l) {
    const float want = reference(a[l], b[l], c[l]), want_n = reference(-a[l], b[l], c[l]);
    float s1, n1;
    fmadd(F1::set(a[l]), F1::set(b[l]), F1::set(c[l])).store(&s1);
    fnmadd(F1::set(a[l]), F1::set(b[l]), F1::set(c[l])).store(&n1);
    // The same bits, or both NaN (a NaN's sign and payload are not compared).
    const auto same = [](float x, float y) { return bits(x) == bits(y) || (std::isnan(x) && std::isnan(y)); };
    checked += 2;
    if (!same(r[l], want) || !same(n[l], want_n) || !same(s1, want) || !same(n1, want_n)) {
      if (++failed <= 10)
        std::printf("MISMATCH fma(%a, %a, %a) / fnma: simd %a / %a, portable %a / %a, reference %a / %a\n",
                    double(a[l]), double(b[l]), double(c[l]), double(r[l]), double(n[l]), double(s1), double(n1),
                    double(want), double(want_n));
    }
  }
}

void check1(float a, float b, float c) {
  // The case in every lane position, next to ordinary neighbours.
  for (int l = 0; l < 4; ++l) {
    alignas(16) float A[4] = {1.5f, -2.25f, 3.0f, 0.75f}, B[4] = {0.5f, 1.25f, -1.0f, 2.0f}, C[4] = {1.0f, 0.0f, -0.5f, 4.0f};
    A[l] = a, B[l] = b, C[l] = c;
    check4(A, B, C);
  }
}

uint64_t rng = 0x9E3779B97F4A7C15ull;
uint32_t next32() {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return static_cast<uint32_t>(rng >> 16);
}

}  // namespace

int main() {
  const float tiny = std::ldexp(1.0f, -80);
  // a b = 1 + 2^-11 + 2^-24: a float midpoint (ulp 2^-23 at 1); + or - a tiny c makes the
  // double sum round onto the midpoint while the exact sum lies above or below it.
  const float m = 1.0f + std::ldexp(1.0f, -12);
  for (float s : {1.0f, -1.0f})
    for (float t : {tiny, -tiny, std::ldexp(1.0f, -60), -std::ldexp(1.0f, -60), 0.0f, -0.0f}) {
      check1(s * m, m, t);
      check1(m, s * m, t * 3.0f);
    }
  // Midpoints in other binades and at the overflow threshold.
  for (int e = -120; e <= 120; e += 7) check1(std::ldexp(m, e), m, std::ldexp(tiny, e));
  check1(std::ldexp(1.0f, 64), std::ldexp(0x1.fffffep0f, 63), std::ldexp(1.0f, 103));
  // Subnormal and underflowing results, near FLT_MIN from both sides.
  const float fmin = 1.17549435e-38f;
  for (float a : {fmin, -fmin, std::ldexp(fmin, -10), 0x1.000002p-126f, 0x1.fffffep-127f})
    for (float b : {0.5f, 0.75f, 1.0f - std::ldexp(1.0f, -24), 0x1.000002p0f, 1e-10f})
      for (float c : {0.0f, -0.0f, std::ldexp(fmin, -20), -std::ldexp(fmin, -23), fmin})
        check1(a, b, c);
  // Signed zeros, exact cancellation, infinities, NaN.
  const float inf = INFINITY;
  for (float a : {0.0f, -0.0f, 1.0f, -3.0f, inf, -inf})
    for (float b : {0.0f, -0.0f, 2.0f, inf})
      for (float c : {0.0f, -0.0f, -6.0f, 6.0f, inf, -inf, NAN}) check1(a, b, c);
  check1(3.0f, 1.0f / 3.0f, -1.0f);
  check1(0.1f, 10.0f, -1.0f);
  // Random bit patterns (every exponent), random operands of similar size (cancellation),
  // and kernel-like values.
  alignas(16) float A[4], B[4], C[4];
  for (int i = 0; i < 1000000; ++i) {
    for (int l = 0; l < 4; ++l) {
      switch (i % 3) {
        case 0: A[l] = from_bits(next32()), B[l] = from_bits(next32()), C[l] = from_bits(next32()); break;
        case 1: {
          const int e = int(next32() % 60) - 30;
          A[l] = std::ldexp(float(next32()) / 4294967296.0f + 0.5f, e);
          B[l] = float(next32()) / 4294967296.0f * 2.0f - 1.0f;
          C[l] = -A[l] * B[l] * (1.0f + (float(next32() % 1024) - 512.0f) * 1e-7f);
          break;
        }
        default:
          A[l] = float(next32()) / 4294967296.0f * 20.0f - 10.0f;
          B[l] = float(next32()) / 4294967296.0f * 2.0f - 1.0f;
          C[l] = float(next32()) / 4294967296.0f * 4.0f - 2.0f;
      }
    }
    check4(A, B, C);
  }
  std::printf("fma_lanes_test: %ld fused multiply-adds, SIMD and portable lanes against binary128: %ld differ\n", checked,
              failed);
  return failed == 0 ? 0 : 1;
}
