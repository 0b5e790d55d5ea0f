// The portable instantiations of the sway kernels (one lane at a time) and the choice
// between them and the AVX2 / AVX-512 ones (sim/kernels_avx2.cpp, sim/kernels_avx512.cpp).
// All give bit-identical results; the SIMD ones are 5-8x faster (bench/results/sim.md).
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>

#include "sim/beam_kernel.h"
#include "sim/kernel_data.h"
#include "sim/lanes_scalar.h"
#include "sim/leaf_kernel.h"

namespace treesway::sim {

extern const bool kAvx2KernelsBuilt;
extern const bool kAvx512KernelsBuilt;

void beam_pose_groups_scalar(const BeamKernelArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_pose_groups<lanes::F1>(a, g0, g1);
}
void beam_gather_groups_scalar(const BeamGatherArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_gather_groups<lanes::F1>(a, g0, g1);
}

void leaf_step_lanes_scalar(const LeafKernelArgs& a, int64_t block, int lane0, int lane1) {
  for (int l = lane0; l < lane1; ++l) lanes::leaf_step_lanes<lanes::F1>(a, block, l, l + 1);
}

namespace {

SimdLevel detect() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (kAvx512KernelsBuilt && __builtin_cpu_supports("avx512f")) return SimdLevel::Avx512;
  if (kAvx2KernelsBuilt && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return SimdLevel::Avx2;
#endif
  return SimdLevel::Portable;
}

std::atomic<int>& setting() {
  static std::atomic<int> s{-1};  // -1: not decided yet, else a SimdLevel
  return s;
}

}  // namespace

SimdLevel simd_level_supported() {
  static const SimdLevel best = detect();
  return best;
}

SimdLevel simd_level() {
  int s = setting().load(std::memory_order_relaxed);
  if (s < 0) {
    SimdLevel level = simd_level_supported();
    if (const char* env = std::getenv("TREESWAY_SIMD")) {
      if (std::strcmp(env, "portable") == 0 || std::strcmp(env, "scalar") == 0) level = SimdLevel::Portable;
      if (std::strcmp(env, "avx2") == 0 && level > SimdLevel::Avx2) level = SimdLevel::Avx2;
    }
    s = static_cast<int>(level);
    setting().store(s, std::memory_order_relaxed);
  }
  return static_cast<SimdLevel>(s);
}

SimdLevel set_simd_level(SimdLevel level) {
  const SimdLevel was = simd_level();
  setting().store(static_cast<int>(std::min(level, simd_level_supported())), std::memory_order_relaxed);
  return was;
}

const char* simd_level_name(SimdLevel level) {
  switch (level) {
    case SimdLevel::Avx512: return "avx512";
    case SimdLevel::Avx2: return "avx2";
    case SimdLevel::Portable: break;
  }
  return "portable";
}

}  // namespace treesway::sim
