// Internal: what the scene needs from a sway solver. One virtual call per tree per step (never
// per segment); the hot loops inside each solver run over flat arrays.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "sim/wind_lattice.h"
#include "treesway/sim/measure.h"
#include "treesway/sim/pose.h"

namespace treesway::sim {

/// A constant external force on a segment (tests, user loads), world direction in the tree
/// frame, applied at fraction `at` (0 base .. 1 tip) along the segment.
struct ExternalLoad {
  int32_t segment = 0;
  float at = 1.0f;
  Vec3 force{0.0f};  ///< N
};

class TreeSolver {
 public:
  virtual ~TreeSolver() = default;
  /// Advances by dt from time t; `wind` fills the lattice for the times the solver needs.
  virtual void step(double t, double dt, const WindSampler& wind) = 0;
  virtual const Pose& pose() const = 0;
  virtual Pose& mutable_pose() = 0;
  /// Replaces the external loads (none by default).
  virtual void set_external_loads(std::vector<ExternalLoad> loads) = 0;
  /// The lattice layout this solver wants (tree frame box).
  virtual const WindLattice& lattice() const = 0;
  /// Lowest natural frequency of the trunk's modal model, Hz (beam); 0 when not modal.
  virtual double trunk_frequency_hz() const { return 0.0; }
  /// Threads the solver may use inside one step (for one big tree); results do not depend on it.
  virtual void set_threads(int threads) { (void)threads; }
  /// Bend statistics of the current pose when the solver computes them while posing (beam);
  /// none otherwise (the caller measures the pose, BendMeter).
  virtual std::optional<BendStats> bend_stats() const { return std::nullopt; }
  /// Bytes of per-instance state (pose included).
  virtual size_t bytes() const = 0;
};

}  // namespace treesway::sim
