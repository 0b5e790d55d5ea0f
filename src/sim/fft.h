// The radix-2 FFT behind dominant_frequency (treesway/sim/spectrum.h), for the tests'
// spectral checks too (tests/wind_test.cpp: Welch's method). Internal header.
#pragma once

#include <complex>
#include <vector>

namespace treesway::sim {

/// In place, iterative (Cooley & Tukey 1965): forward transform, no scaling; a.size() a
/// power of two.
void fft(std::vector<std::complex<double>>& a);

}  // namespace treesway::sim
