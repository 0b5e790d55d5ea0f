#include "treesway/sim/spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "sim/fft.h"
#include "treesway/core/error.h"
#include "treesway/core/math.h"

namespace treesway {

namespace sim {

void fft(std::vector<std::complex<double>>& a) {
  const size_t n = a.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * kPi / double(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0);
      for (size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

}  // namespace sim

SpectrumPeak dominant_frequency(const std::vector<double>& x, double dt, double f_min, double f_max) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("dominant_frequency: dt must be positive");
  SpectrumPeak out;
  const size_t n = x.size();
  if (n < 8) return out;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= double(n);
  size_t m = 1;
  while (m < 4 * n) m <<= 1;  // zero padding x4: finer bins for the interpolation
  std::vector<std::complex<double>> a(m, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * double(i) / double(n - 1));
    a[i] = (x[i] - mean) * w;
  }
  sim::fft(a);
  const double df = 1.0 / (double(m) * dt), nyq = 0.5 / dt;
  const double hi = f_max > 0.0 ? std::min(f_max, nyq) : nyq;
  size_t best = 0;
  double bp = 0.0;
  for (size_t k = 1; k < m / 2; ++k) {
    const double f = double(k) * df;
    if (f < f_min || f > hi) continue;
    const double p = std::norm(a[k]);
    if (p > bp) bp = p, best = k;
  }
  if (best == 0 || bp <= 0.0) return out;
  double shift = 0.0;
  if (best > 1 && best + 1 < m / 2) {
    const double l = std::log(std::norm(a[best - 1]) + 1e-300), c = std::log(bp), r = std::log(std::norm(a[best + 1]) + 1e-300);
    const double den = l - 2.0 * c + r;
    if (den < 0.0) shift = std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
  }
  out.frequency_hz = (double(best) + shift) * df;
  out.power = bp;
  return out;
}

}  // namespace treesway
