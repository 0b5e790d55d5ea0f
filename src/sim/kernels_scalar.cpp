// The portable instantiations of the sway kernels (one lane at a time) and the choice
// between them and the AVX2 ones (sim/kernels_avx2.cpp). Both give bit-identical results;
// the AVX2 kernels are about 5x faster (bench/results/sim.md).
#include <atomic>
#include <cstdlib>
#include <cstring>

#include "sim/beam_kernel.h"
#include "sim/kernel_data.h"
#include "sim/lanes_scalar.h"
#include "sim/leaf_kernel.h"

namespace treesway::sim {

extern const bool kAvx2KernelsBuilt;

void beam_pose_groups_scalar(const BeamKernelArgs& a, int32_t g0, int32_t g1) {
  for (int32_t g = g0; g < g1; ++g)
    for (int l = 0; l < kLanes; ++l) lanes::beam_pose_group<lanes::F1>(a, g, l);
}

void leaf_step_lanes_scalar(const LeafKernelArgs& a, int64_t block, int lane0, int lane1) {
  for (int l = lane0; l < lane1; ++l) lanes::leaf_step_lanes<lanes::F1>(a, block, l, l + 1);
}

namespace {

bool cpu_has_avx2() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

std::atomic<int>& simd_setting() {
  // -1: not decided yet; 0: portable kernels; 1: AVX2.
  static std::atomic<int> s{-1};
  return s;
}

bool decide() {
  const char* env = std::getenv("TREESWAY_SIMD");
  const bool forbid = env != nullptr && std::strcmp(env, "scalar") == 0;
  return kAvx2KernelsBuilt && cpu_has_avx2() && !forbid;
}

}  // namespace

bool simd_avx2_enabled() {
  int s = simd_setting().load(std::memory_order_relaxed);
  if (s < 0) {
    s = decide() ? 1 : 0;
    simd_setting().store(s, std::memory_order_relaxed);
  }
  return s == 1;
}

bool set_simd_avx2_enabled(bool on) {
  const bool was = simd_avx2_enabled();
  simd_setting().store(on && kAvx2KernelsBuilt && cpu_has_avx2() ? 1 : 0, std::memory_order_relaxed);
  return was;
}

}  // namespace treesway::sim
