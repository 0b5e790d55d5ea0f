// The AVX-512 instantiations of the sway kernels: a 16-lane group or block in one register.
// CMakeLists.txt compiles this file alone with -mavx512f (x86-64 only); the rest of the library
// stays baseline x86-64, and these functions run only through sway_kernels(), which checks the CPU.
// Nothing here but the kernel templates and intrinsics: no glm and no standard-library inline
// code that the linker could merge with the baseline build's copies (see sim/lanes_scalar.h).
#include "sim/kernel_data.h"

#if defined(__AVX512F__)
#include "sim/beam_kernel.h"
#include "sim/lanes_avx512.h"
#include "sim/leaf_kernel.h"

namespace treesway::sim {

extern const bool kAvx512KernelsBuilt = true;

void beam_pose_groups_avx512(const BeamKernelArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_pose_groups<lanes::F16>(a, g0, g1);
}
void beam_gather_groups_avx512(const BeamGatherArgs& a, int32_t g0, int32_t g1) {
  lanes::beam_gather_groups<lanes::F16>(a, g0, g1);
}
void leaf_step_blocks_avx512(const LeafKernelArgs& a, int64_t k0, int64_t k1) { lanes::leaf_step_blocks<lanes::F16>(a, k0, k1); }

}  // namespace treesway::sim

#else

#include <cstdlib>

namespace treesway::sim {

extern const bool kAvx512KernelsBuilt = false;

// Not built for AVX-512 (another architecture): never called, sway_kernels() lowers the level.
void beam_pose_groups_avx512(const BeamKernelArgs&, int32_t, int32_t) { std::abort(); }
void leaf_step_blocks_avx512(const LeafKernelArgs&, int64_t, int64_t) { std::abort(); }
void beam_gather_groups_avx512(const BeamGatherArgs&, int32_t, int32_t) { std::abort(); }

}  // namespace treesway::sim

#endif
