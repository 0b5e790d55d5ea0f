// The C API of the browser module (web/, docs/web.md): a scene file in, poses out.
//
// One `tsw_sim` holds a Scene (its first tree is the one shown), the rest geometry of that
// tree as flat float arrays for the GPU, and the series the page plots. Arrays returned as
// pointers live in the module's memory as long as the sim does and are read in place by the
// page (typed-array views, no per-frame copies of meshes): per frame only the packed pose
// (8 floats per segment) and the leaf flutter quaternions change.
//
// Errors never abort: a function that fails returns NULL / -1 and tsw_error() says what and
// where (the library's InputError text: file:line: key: allowed range).
//
// Compiled for WebAssembly (the page) and natively (treesway_web_hash, which the browser test
// uses to check that both give the same bits).
#pragma once

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct tsw_sim tsw_sim;

/// Message of the last failed call ("" when the last call succeeded).
const char* tsw_error(void);
const char* tsw_version(void);
/// The widest sway kernels of this build and machine: "wasm-simd128" (the SIMD module) or
/// "portable" in the browser; "avx512" / "avx2" / "portable" natively.
const char* tsw_kernel_isa(void);
/// The shipped presets, one "name<TAB>description" line each.
const char* tsw_presets(void);

/// Mean wind speed at 10 m (m/s) that `beaufort = b` gives in a scene file; -1 outside 0..12.
double tsw_beaufort_speed(int b);

/// Loads the scene file at `scene_path` (TOML, docs/scene-format.md; in the browser a file the
/// page wrote into the module's in-memory file system), grows its trees and builds the solver;
/// the scene steps by `dt` seconds per step (within the solver's limit, [sim] beam_max_dt).
/// NULL on error.
tsw_sim* tsw_sim_new(const char* scene_path, double dt);
void tsw_sim_free(tsw_sim* sim);
/// The kernels this sim steps with (the scene's [sim] kernels, natively lowered by the
/// environment variable TREESWAY_SIMD as in the command-line tool). All give the same bits.
const char* tsw_sim_kernels(const tsw_sim* sim);
/// Advances `steps` steps of dt and records the top series (the tree top, as treesway simulate) after each. 0, or -1 on error.
int tsw_sim_step(tsw_sim* sim, int steps);
double tsw_sim_time(const tsw_sim* sim);
double tsw_sim_dt(const tsw_sim* sim);
int tsw_segment_count(const tsw_sim* sim);  ///< of tree 0
int tsw_leaf_count(const tsw_sim* sim);     ///< of tree 0

/// Texels per row of the pose and rest textures: 2 RGBA32F texels per segment, 1024 segments
/// a row. tsw_pose_texels() is the texel count of the whole texture (whole rows).
enum { TSW_TEXTURE_WIDTH = 2048 };
int tsw_pose_texels(const tsw_sim* sim);
/// Packs tree 0's current pose into its texture and returns it: per segment (base x, y, z, 1)
/// and its rotation quaternion (x, y, z, w), world metres, +z up.
const float* tsw_pose_pack(tsw_sim* sim);
/// Tree 0's rest frames in the same layout: (base x, y, z, parent segment or -1), (quat).
const float* tsw_rest_texels(const tsw_sim* sim);
/// Leaf flutter rotations of tree 0, 4 floats (x, y, z, w) per leaf, in the leaf's own frame;
/// updated in place by every step.
const float* tsw_leaf_flutter(const tsw_sim* sim);

/// Bark mesh of tree 0 in the rest pose: 8 floats per vertex (position xyz, normal xyz,
/// segment, weight of that segment; the rest of the weight goes to its parent) and triangles.
const float* tsw_bark_vertices(const tsw_sim* sim);
int tsw_bark_vertex_count(const tsw_sim* sim);
const uint32_t* tsw_bark_indices(const tsw_sim* sim);
int tsw_bark_index_count(const tsw_sim* sim);
/// Per leaf of tree 0, 12 floats: stalk position in its segment's frame (xyz), segment,
/// rotation relative to the segment (quat xyzw), blade length, tint, phase, 0.
const float* tsw_leaf_instances(const tsw_sim* sim);
/// The shared leaf model as unindexed triangles: 8 floats per vertex (position, normal, uv).
const float* tsw_leaf_model(const tsw_sim* sim);
int tsw_leaf_model_count(const tsw_sim* sim);  ///< vertices
/// Figures of tree 0: [0] height m, [1] crown width m, [2] first trunk frequency Hz,
/// [3..5] bark colour, [6..8] leaf colour (linear RGB), [9] the top segment (sim/measure.h),
/// [10] bark triangles, [11] leaf cards, [12] segments.
const double* tsw_tree_info(const tsw_sim* sim);

/// The latest sample: time s, wind speed at 2/3 of tree 0's height m/s (horizontal), top
/// horizontal displacement m, its x and y (the columns of `treesway simulate --csv`).
const double* tsw_trunk_tip(const tsw_sim* sim);
/// Every sample since t = 0 (the rest pose first), 5 doubles each as in tsw_trunk_tip; the
/// first TSW_SERIES_MAX samples are kept.
enum { TSW_SERIES_MAX = 216000 };
const double* tsw_series(const tsw_sim* sim);
int tsw_series_length(const tsw_sim* sim);

/// FNV-1a 64 of the bytes of every tree's pose (segment rotations, bases, leaf flutter), as
/// 16 hex digits: equal hashes, equal motion to the bit.
const char* tsw_pose_hash(const tsw_sim* sim);

/// Simulates the scene from t = 0 again and writes an animated GLB (the sway clip,
/// docs/gltf.md) to `path`: `duration` s at `fps`, `loop` != 0 for a seamless clip. 0 or -1.
int tsw_export_glb(const tsw_sim* sim, const char* path, double duration, double fps, int loop);
/// Writes tree 0 in the rest pose as OBJ + MTL (`path` and the .mtl beside it). 0 or -1.
int tsw_export_obj(const tsw_sim* sim, const char* path);

#ifdef __cplusplus
}
#endif
