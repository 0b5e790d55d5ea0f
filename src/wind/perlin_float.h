// Internal: the float path of improved noise and the overflow-free lattice wrap, used by the
// wind field's batched sampling (wind_field.cpp) and checked against the double reference
// (tests/perlin_test.cpp). Not installed: the public noise API is treesway/wind/perlin.h.
#pragma once

namespace treesway::perlin {

/// Float path: the same algorithm as noise3 in single precision.
float noise3f(float x, float y, float z);

/// Float path of noise3_periodic; the lattice cell comes as a wrapped integer so that large
/// coordinates lose no pattern: the caller passes x = ix + fx with fx in [0, 1).
float noise3f_cell(int ix, int iy, int iz, float fx, float fy, float fz, int px, int py, int pz);

/// floor(x) wrapped into [0, period) without overflow, for any finite x (pbrt-v4 style).
/// Also returns the fractional part x - floor(x) in [0, 1).
int wrap_floor(double x, int period, double* frac);

}  // namespace treesway::perlin
