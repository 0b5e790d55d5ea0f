// A scene: many trees, each with its own position, species, seed and solver state, in one
// wind field sampled where each tree stands, so gusts cross the forest.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "treesway/core/limits.h"
#include "treesway/sim/measure.h"
#include "treesway/sim/pose.h"
#include "treesway/sim/sim_params.h"
#include "treesway/tree/tree_params.h"
#include "treesway/wind/wind_field.h"
#include "treesway/wind/wind_params.h"

namespace treesway {

/// One tree of a scene description.
struct SceneTreeDesc {
  std::string species;   ///< preset name or tree file path (for messages and export extras)
  TreeParams params;
  uint64_t seed = 1;
  Vec3 position{0.0f};   ///< world position of the trunk base (m)
  float yaw_deg = 0.0f;  ///< rotation about +z (degrees)
  /// A tree the caller already grew (generate_tree): used as it is instead of growing one
  /// from `params` and `seed` (`params` still gives the wood, leaf weight and colours).
  /// Instances holding the same pointer share its models, as instances of one species and
  /// seed do. Null: grown from params and seed.
  std::shared_ptr<const Tree> tree;
};

/// Everything a scene file says (docs/scene-format.md).
struct SceneDesc {
  std::vector<SceneTreeDesc> trees;
  WindParams wind;
  uint64_t wind_seed = 1;
  SimParams sim;
  std::string source;  ///< file it came from, or "preset:NAME"
};

/// Loads a scene file (TOML); errors name file:line and key.
SceneDesc load_scene_file(const std::string& path, const Limits& limits = {});
/// A one-tree scene of a preset species in default wind.
SceneDesc scene_from_preset(const std::string& preset, uint64_t seed = 1);

/// The instruction set the sway kernels of a scene with `sim.kernels = requested` use on this
/// machine: "avx512", "avx2" or "portable" (the request lowered to what CPUID and the build
/// have). All three give bit-identical motion; they differ only in speed.
const char* sway_kernel_isa(SwayIsa requested = SwayIsa::best);

class Scene {
 public:
  explicit Scene(const SceneDesc& desc, const Limits& limits = {});
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  /// Advances every tree by dt seconds (> 0, finite; else InputError). A dt above the
  /// solver's largest step (max_dt(desc().sim)) is split into equal sub-steps no longer than
  /// it. threads: 0 = all hardware threads (the default, as `treesway simulate` and `render`
  /// use), n = n threads; the result is bit-identical at any count.
  void step(double dt, int threads = 0);
  double time() const;

  size_t tree_count() const;
  /// Rest geometry of tree i (instances of one species and seed share it).
  const Tree& tree(size_t i) const;
  /// Current pose of tree i, in the tree's own frame (trunk base at the origin).
  const Pose& pose(size_t i) const;
  /// Tree i's frame to world (translation by position, rotation by yaw).
  Mat4 instance_matrix(size_t i) const;
  const WindField& wind() const;
  const SceneDesc& desc() const;

  /// The first natural sway frequency of tree i's trunk from its modal model (beam solver;
  /// 0 for the paper solver, which has no natural frequency), Hz.
  double trunk_frequency_hz(size_t i) const;
  /// Bend statistics of tree i's current pose (measure.h): the largest bend of any segment
  /// against its predecessor and the segments the beam solver holds at `max_bend`, by branch
  /// order. The beam solver records them while it poses the tree, so this costs a pass over
  /// its branches, not its segments; for the paper solver the pose is measured (BendMeter),
  /// with no segment counted as at a limit.
  BendStats bend_stats(size_t i) const;
  /// Number of distinct tree templates (species x seed) the instances share.
  size_t template_count() const;
  /// Bytes held by the simulation: shared models + per-instance state.
  size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace treesway
