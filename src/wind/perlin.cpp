// Ken Perlin's improved noise (SIGGRAPH 2002); see perlin.h for the reference and the
// deliberate differences.
#include "treesway/wind/perlin.h"

#include <cmath>

#include "treesway/core/rng.h"
#include "wind/noise_kernel.h"
#include "wind/perlin_float.h"

namespace treesway::perlin {

namespace {

using detail::cell_noise;
using detail::fade;
using detail::lerp;
using detail::kP;
using detail::next_in_period;

inline int clamp_period(int p) { return p < 1 ? 1 : p; }

}  // namespace

int wrap_floor(double x, int period, double* frac) {
  const double f = std::floor(x);
  if (frac) *frac = x - f;
  // Integers below 2^53 are exact in double and fit int64: integer arithmetic, much faster
  // than fmod (this runs 45 times per wind evaluation).
  if (std::fabs(f) < 9.0e15) {
    const auto i = static_cast<int64_t>(f);
    if (period == 256) return static_cast<int>(i & 255);
    int64_t r = i % period;
    if (r < 0) r += period;
    return static_cast<int>(r);
  }
  // fmod is exact for doubles, so this is right even where f is beyond any integer type.
  double m = std::fmod(f, static_cast<double>(period));
  if (m < 0) m += period;
  int i = static_cast<int>(m);
  return i >= period ? 0 : i;
}

double noise3_periodic(double x, double y, double z, int px, int py, int pz) {
  px = clamp_period(px), py = clamp_period(py), pz = clamp_period(pz);
  double fx, fy, fz;
  const int X = wrap_floor(x, px, &fx), Y = wrap_floor(y, py, &fy), Z = wrap_floor(z, pz, &fz);
  return cell_noise<double>(X & 255, next_in_period(X, px) & 255, Y & 255, next_in_period(Y, py) & 255, Z & 255,
                            next_in_period(Z, pz) & 255, fx, fy, fz);
}

double noise3(double x, double y, double z) {
  double fx, fy, fz;
  const int X = wrap_floor(x, 256, &fx), Y = wrap_floor(y, 256, &fy), Z = wrap_floor(z, 256, &fz);
  return cell_noise<double>(X, (X + 1) & 255, Y, (Y + 1) & 255, Z, (Z + 1) & 255, fx, fy, fz);
}
double noise2(double x, double y) { return noise3(x, y, 0.0); }
double noise1(double x) { return noise3(x, 0.0, 0.0); }

float noise3f(float x, float y, float z) {
  const float flx = std::floor(x), fly = std::floor(y), flz = std::floor(z);
  // Float values up to 2^24 are exact integers; beyond that every float is an integer and
  // the cast to int64 stays in range up to 9e18, past which the pattern is lost anyway.
  auto wrap = [](float fl) {
    if (std::fabs(fl) < 1e9f) return static_cast<int>(static_cast<int64_t>(fl) & 255);
    double frac;
    return wrap_floor(static_cast<double>(fl), 256, &frac);
  };
  const int X = wrap(flx), Y = wrap(fly), Z = wrap(flz);
  return cell_noise<float>(X, (X + 1) & 255, Y, (Y + 1) & 255, Z, (Z + 1) & 255, x - flx, y - fly, z - flz);
}

float noise3f_cell(int ix, int iy, int iz, float fx, float fy, float fz, int px, int py, int pz) {
  px = clamp_period(px), py = clamp_period(py), pz = clamp_period(pz);
  // Callers in hot loops pass cells already wrapped; the division is only for the others.
  if (ix < 0 || ix >= px) ix = ((ix % px) + px) % px;
  if (iy < 0 || iy >= py) iy = ((iy % py) + py) % py;
  if (iz < 0 || iz >= pz) iz = ((iz % pz) + pz) % pz;
  return cell_noise<float>(ix & 255, next_in_period(ix, px) & 255, iy & 255, next_in_period(iy, py) & 255, iz & 255,
                           next_in_period(iz, pz) & 255, fx, fy, fz);
}

double Fbm::fbm3(double x, double y, double z) const {
  double sum = 0.0, amp = 1.0, freq = 1.0;
  for (int k = 0; k < octaves; ++k) {
    // Irrational-looking offsets per octave so that octave k's lattice zeros do not line up
    // with octave 0's at the origin (otherwise fbm(0) == 0 for every octave count).
    const double o = 17.31 * k;
    sum += amp * noise3(x * freq + o, y * freq + 0.5 * o, z * freq + 0.25 * o);
    amp *= persistence;
    freq *= lacunarity;
  }
  return sum;
}

double Fbm::amplitude_power() const {
  double s = 0.0, a = 1.0;
  for (int k = 0; k < octaves; ++k, a *= persistence * persistence) s += a;
  return s;
}

double lattice_value(int64_t i, uint64_t seed) {
  // Two rounds through Perlin's permutation (as his hash does) of the wrapped index, with
  // the seed folded in, give a value in {0, 1/255, ..., 1}.
  const uint64_t s = mix_seed(seed, 0);
  const int a = static_cast<int>((static_cast<uint64_t>(i) + s) & 255);
  const int b = static_cast<int>(((static_cast<uint64_t>(i) >> 8) + (s >> 8)) & 255);
  return kP.p[kP.p[a] + b] / 255.0;
}

double value_noise1(double x, uint64_t seed) {
  const double f = std::floor(x);
  const double t = x - f;
  const auto i = static_cast<int64_t>(f);
  return lerp(fade(t), lattice_value(i, seed), lattice_value(i + 1, seed));
}

}  // namespace treesway::perlin
