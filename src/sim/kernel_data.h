// Internal: the flat, plain-float data the sway kernels read and write (sim/beam_kernel.h,
// sim/leaf_kernel.h). Only raw pointers and fixed-size arrays cross into the kernels, so the
// translation unit compiled for AVX2 includes no glm or standard-library code that the linker
// could share with the portable build (see sim/lanes_scalar.h).
#pragma once

#include <cstdint>

namespace treesway::sim {

/// Branches posed side by side: one per SIMD lane. Eight lanes = one AVX2 register of floats.
inline constexpr int kLanes = 8;

/// Segment k of the eight branches of a lane group, structure-of-arrays. A lane whose branch is
/// shorter than the group's longest (or an empty lane) holds a padding entry: identity
/// rotation, no offset, no stiffness or drag, seg = -1; it moves nothing and loads nothing.
struct alignas(32) BeamLaneStep {
  float rel[4][kLanes];    ///< rest rotation relative to the predecessor's frame (x, y, z, w)
  float off[3][kLanes];    ///< base offset in the predecessor's frame (rest), m
  float half_len[kLanes];  ///< m
  float dslope[2][kLanes]; ///< mode slope at this midpoint minus at the previous midpoint
  float phi[2][kLanes];    ///< mode shape value at the midpoint
  float drag_k[kLanes];    ///< bark drag 0.5 rho C_D (2 R L), kg/m
  float leaf_k[kLanes];    ///< leaf drag on this segment, kg/m
  int32_t seg[kLanes];     ///< the segment (pose index), -1 for padding
};
static_assert(sizeof(BeamLaneStep) == 15 * 4 * kLanes, "no hidden padding");

/// Up to eight branches of one level (no branch is the ancestor of another), similar in length.
struct BeamLaneGroup {
  int32_t first_step = 0;  ///< index of its first BeamLaneStep
  int32_t steps = 0;       ///< its longest branch's segment count
  int32_t branch[kLanes] = {-1, -1, -1, -1, -1, -1, -1, -1};  ///< -1: empty lane
};

/// What the pose pass gathers per branch (plain floats; read by BeamSolver::gather_children).
struct BeamBranchLoad {
  float f[4];       ///< generalised forces (x mode 0, x mode 1, y mode 0, y mode 1)
  float ca[2];      ///< aerodynamic damping per mode (implicit), 1/s
  float csum;       ///< sum of the linearised drag coefficients of the branch and its descendants, kg/s
  float total[3];   ///< force of this branch and its descendants, N
  float ex[3], ey[3], ez[3];  ///< parent's frame at the attach point (bending directions, axis)
  float moment[9];  ///< column-major: column c = sum F r_c (r from the branch base), N m
};

/// The wind lattice as the kernels see it: n^3 velocities, xyz interleaved, x fastest.
struct LatticeView {
  const float* v = nullptr;
  int32_t n = 2;
  float lo[3] = {0, 0, 0};
  float scale[3] = {1, 1, 1};
};

struct BeamKernelArgs {
  const BeamLaneStep* steps = nullptr;
  const BeamLaneGroup* groups = nullptr;
  const int32_t* parent_segment = nullptr;  ///< per branch, -1 for the trunk
  const float* state = nullptr;             ///< per branch: q[4], v[4]
  LatticeView lattice;
  float max_bend = 0.4f;  ///< rad
  float inv_ur = 0.0f;    ///< 1 / leaf reconfiguration speed, s/m
  float* rot = nullptr;   ///< pose: 4 floats per segment (x, y, z, w)
  float* base = nullptr;  ///< pose: 3 floats per segment
  BeamBranchLoad* loads = nullptr;
};

/// Eight consecutive leaves, structure-of-arrays (sim/leaf_kernel.h). The last block of a tree
/// is padded with copies of its first leaf (seg valid, so every lane reads real data); their
/// results are never stored.
struct alignas(32) LeafLaneBlock {
  float pos[3][kLanes];      ///< stalk in the segment frame, m
  float normal[3][kLanes];   ///< rest face normal in the segment frame
  float width[3][kLanes];    ///< rest width axis (leaf local x) in the segment frame
  float flap_gain[kLanes];   ///< angular acceleration per aerodynamic pressure term, (rad/s^2) / (m/s)^2
  float twist_gain[kLanes];
  float omega_flap[kLanes], omega_twist[kLanes];  ///< rad/s
  float flutter_omega[kLanes], flutter_phase[kLanes];
  int32_t seg[kLanes];       ///< the segment it grows on
};
static_assert(sizeof(LeafLaneBlock) == 16 * 4 * kLanes, "no hidden padding");

/// Leaf state in blocks of eight: flap and twist angles (rad) and rates (rad/s).
struct alignas(32) LeafStateBlock {
  float flap[kLanes], twist[kLanes], flap_rate[kLanes], twist_rate[kLanes];
};

struct LeafKernelArgs {
  const LeafLaneBlock* blocks = nullptr;
  LeafStateBlock* state = nullptr;
  const float* rot = nullptr;   ///< segment pose: 4 floats per segment (x, y, z, w)
  const float* base = nullptr;  ///< 3 floats per segment
  LatticeView lattice;
  float* leaf_rot = nullptr;    ///< out: 4 floats per leaf (x, y, z, w)
  float dt = 0.0f;
  float time = 0.0f;            ///< folded time for the flutter phase, s
  float zeta2 = 0.0f;           ///< 2 x damping ratio
  float cd = 0.0f, cl = 0.0f, max_angle = 0.0f, flutter = 0.0f;
};

/// Advances the leaves of blocks [k0, k1), all eight lanes; the portable one also does single
/// lanes (lane0 .. lane1 of block k) for ranges that do not start or end on a block.
void leaf_step_blocks_avx2(const LeafKernelArgs& a, int64_t k0, int64_t k1);
void leaf_step_lanes_scalar(const LeafKernelArgs& a, int64_t block, int lane0, int lane1);

/// Poses lane groups [g0, g1) (one level or less) and gathers their own loads.
void beam_pose_groups_scalar(const BeamKernelArgs& a, int32_t g0, int32_t g1);
void beam_pose_groups_avx2(const BeamKernelArgs& a, int32_t g0, int32_t g1);

/// Whether the AVX2 kernels run: the CPU has AVX2, the build has the kernels, and
/// TREESWAY_SIMD is not "scalar" (read once). Both give bit-identical results.
bool simd_avx2_enabled();
/// Forces the portable kernels (tests compare the two); returns the previous setting.
bool set_simd_avx2_enabled(bool on);

}  // namespace treesway::sim
