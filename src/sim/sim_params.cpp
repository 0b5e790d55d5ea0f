#include "treesway/sim/sim_params.h"

#include <cmath>

#include "treesway/core/error.h"

namespace treesway {

void validate_sim_params(const SimParams& p) {
  auto where = [](const char* key) { return SourceLocation{"", 0, std::string("sim.") + key}; };
  require_range(p.air_density, 1e-9, 10.0, "air density", where("air_density"), "kg/m^3");
  require_range(p.bark_drag_coefficient, 0.0, 5.0, "bark drag coefficient", where("bark_drag_coefficient"));
  require_range(p.bark_lift_coefficient, 0.0, 5.0, "bark lift coefficient", where("bark_lift_coefficient"));
  require_range(p.leaf_drag_coefficient, 0.0, 5.0, "leaf drag coefficient", where("leaf_drag_coefficient"));
  require_range(p.leaf_lift_coefficient, 0.0, 5.0, "leaf lift coefficient", where("leaf_lift_coefficient"));
  require_range(p.leaf_frequency_hz, 1e-6, 50.0, "leaf frequency", where("leaf_frequency"), "Hz");
  require_range(p.leaf_frequency_spread, 0.0, 0.9, "leaf frequency spread", where("leaf_frequency_spread"));
  require_range(p.leaf_damping_ratio, 0.0, 2.0, "leaf damping ratio", where("leaf_damping_ratio"));
  require_range(p.leaf_areal_density, 1e-9, 5.0, "leaf areal density", where("leaf_areal_density"), "kg/m^2");
  require_range(p.leaf_max_angle_deg, 1e-6, 90.0, "leaf max angle", where("leaf_max_angle"), "degrees");
  require_range(p.leaf_twist_ratio, 1e-6, 10.0, "leaf twist ratio", where("leaf_twist_ratio"));
  require_range(p.leaf_flutter, 0.0, 2.0, "leaf flutter", where("leaf_flutter"));
  require_range(p.leaf_reconfiguration_speed, 0.0, 100.0, "leaf reconfiguration speed", where("leaf_reconfiguration_speed"), "m/s");
  require_range(p.max_bend_deg, 1e-6, 90.0, "max bend", where("max_bend"), "degrees");
  require_range(p.wind_lattice, 2, 16, "wind lattice points per axis", where("wind_lattice"));
  require_range(p.wind_sample_dt, 0.0, 1.0, "wind sample interval", where("wind_sample_dt"), "s");
  require_range(p.paper_restoring, 0.0, 0.99, "paper restoring factor", where("paper_restoring"));
  require_range(p.paper_damping, 0.0, 1e6, "paper damping", where("paper_damping"), "N s^2");
  require_range(p.paper_drag_coefficient, 0.0, 5.0, "paper drag coefficient", where("paper_drag_coefficient"));
  require_range(p.paper_lift_coefficient, 0.0, 5.0, "paper lift coefficient", where("paper_lift_coefficient"));
  require_range(p.paper_max_sine, 1e-6, 1.0, "paper max sine", where("paper_max_sine"));
  require_range(p.beam_max_dt, 1e-6, 1.0, "beam max dt", where("beam_max_dt"), "s");
  require_range(p.paper_max_dt, 1e-6, 1.0, "paper max dt", where("paper_max_dt"), "s");
}

const char* solver_name(SolverKind kind) { return kind == SolverKind::Paper ? "paper" : "beam"; }

SolverKind parse_solver_name(const std::string& name) {
  if (name == "beam") return SolverKind::Beam;
  if (name == "paper") return SolverKind::Paper;
  throw InputError("unknown solver '" + name + "': allowed are beam, paper");
}

const char* sway_isa_name(SwayIsa isa) {
  switch (isa) {
    case SwayIsa::portable: return "portable";
    case SwayIsa::avx2: return "avx2";
    case SwayIsa::avx512: return "avx512";
    case SwayIsa::best: break;
  }
  return "best";
}

SwayIsa parse_sway_isa(const std::string& name, const std::string& where) {
  if (name == "portable" || name == "scalar") return SwayIsa::portable;
  if (name == "avx2") return SwayIsa::avx2;
  if (name == "avx512") return SwayIsa::avx512;
  if (name == "best" || name.empty()) return SwayIsa::best;
  throw InputError(where + ": unknown sway kernels '" + name + "': allowed are portable, avx2, avx512, best");
}

double max_dt(const SimParams& p) { return p.solver == SolverKind::Paper ? p.paper_max_dt : p.beam_max_dt; }

void validate_dt(const SimParams& p, double dt, const std::string& where) {
  if (!std::isfinite(dt) || !(dt > 0.0))
    throw InputError(where + ": time step must be a positive finite number of seconds (got " + std::to_string(dt) + ")");
  if (dt > max_dt(p))
    throw InputError(where + ": time step " + std::to_string(dt) + " s is too large for the " + solver_name(p.solver) +
                     " solver: allowed (0, " + std::to_string(max_dt(p)) + "] s");
}

}  // namespace treesway
