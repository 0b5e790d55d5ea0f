// The portable instantiations of the sway kernels (one lane at a time) and the table of
// each level (SwayKernels) with the AVX2 / AVX-512 ones (sim/kernels_avx2.cpp, sim/kernels_avx512.cpp)
// and, in the browser module's SIMD build, the wasm simd128 ones (sim/kernels_wasm128.cpp).
// All give bit-identical results; the SIMD ones are 5-8x faster (bench/results/sim.md).
#include <algorithm>

#include "sim/beam_kernel.h"
#include "sim/kernel_data.h"
#include "sim/lanes_scalar.h"
#include "sim/leaf_kernel.h"
#include "treesway/sim/sim_params.h"

namespace treesway::sim {

extern const bool kAvx2KernelsBuilt;
extern const bool kAvx512KernelsBuilt;
extern const bool kWasm128KernelsBuilt;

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
  // A module with simd128 instructions validates only where the browser has them.
  if (kWasm128KernelsBuilt) return SimdLevel::Wasm128;
  return SimdLevel::Portable;
}

// The one mapping from a level to its functions.
const SwayKernels kTables[4] = {
    {SimdLevel::Portable, beam_pose_groups_scalar, beam_gather_groups_scalar, nullptr, leaf_step_lanes_scalar},
    {SimdLevel::Wasm128, beam_pose_groups_wasm128, beam_gather_groups_wasm128, leaf_step_blocks_wasm128,
     leaf_step_lanes_scalar},
    {SimdLevel::Avx2, beam_pose_groups_avx2, beam_gather_groups_avx2, leaf_step_blocks_avx2, leaf_step_lanes_scalar},
    {SimdLevel::Avx512, beam_pose_groups_avx512, beam_gather_groups_avx512, leaf_step_blocks_avx512,
     leaf_step_lanes_scalar},
};

}  // namespace

SimdLevel simd_level_supported() {
  static const SimdLevel best = detect();
  return best;
}

const SwayKernels& sway_kernels(SimdLevel level) {
  const SimdLevel best = simd_level_supported();
  // Wasm128 sits below Avx2 in width but exists only in the browser's SIMD build.
  if (best != SimdLevel::Wasm128 && level == SimdLevel::Wasm128) level = SimdLevel::Portable;
  return kTables[static_cast<int>(std::min(level, best))];
}

const SwayKernels& sway_kernels(SwayIsa requested) {
  switch (requested) {
    case SwayIsa::portable: return sway_kernels(SimdLevel::Portable);
    case SwayIsa::avx2: return sway_kernels(SimdLevel::Avx2);
    case SwayIsa::avx512:
    case SwayIsa::best: break;
  }
  return sway_kernels(SimdLevel::Avx512);
}

const char* simd_level_name(SimdLevel level) {
  switch (level) {
    case SimdLevel::Avx512: return "avx512";
    case SimdLevel::Avx2: return "avx2";
    case SimdLevel::Wasm128: return "wasm-simd128";
    case SimdLevel::Portable: break;
  }
  return "portable";
}

}  // namespace treesway::sim
