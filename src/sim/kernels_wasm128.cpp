// The WebAssembly SIMD (simd128) instantiations of the sway kernels: a 16-lane group or block
// in four quarters of four. Built with -msimd128 only into the browser module's SIMD variant
// (cmake/web.cmake: treesway_web_simd); everywhere else (the native builds, the portable
// browser module) this file compiles to the stubs below and the table never selects them.
// Nothing here but the kernel templates and intrinsics (see sim/lanes_scalar.h).
#include "sim/kernel_data.h"

#if defined(__wasm_simd128__)
#include "sim/beam_kernel.h"
#include "sim/lanes_wasm128.h"
#include "sim/leaf_kernel.h"

namespace treesway::sim {

extern const bool kWasm128KernelsBuilt = true;

void beam_pose_groups_wasm128(const BeamKernelArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_pose_groups<lanes::F4>(a, g0, g1);
}
void beam_gather_groups_wasm128(const BeamGatherArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_gather_groups<lanes::F4>(a, g0, g1);
}
void leaf_step_blocks_wasm128(const LeafKernelArgs& a, int64_t k0, int64_t k1) {
  lanes::leaf_step_blocks<lanes::F4>(a, k0, k1);
}

}  // namespace treesway::sim

#else

#include <cstdlib>

namespace treesway::sim {

extern const bool kWasm128KernelsBuilt = false;

// Not built for wasm SIMD: never called, sway_kernels() never selects them.
void beam_pose_groups_wasm128(const BeamKernelArgs&, int32_t, int32_t) { std::abort(); }
void beam_gather_groups_wasm128(const BeamGatherArgs&, int32_t, int32_t) { std::abort(); }
void leaf_step_blocks_wasm128(const LeafKernelArgs&, int64_t, int64_t) { std::abort(); }

}  // namespace treesway::sim

#endif
