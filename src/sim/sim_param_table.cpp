#include "sim/sim_param_table.h"

#include <cstdio>

#include "core/config.h"

namespace treesway::sim {

const std::vector<SimParamInfo>& sim_param_table() {
  using P = SimParams;
  static const std::vector<SimParamInfo> table = {
      {"air_density", &P::air_density, "kg/m^3", 1e-9, 10.0, true, "rho in the drag and lift equations (1), (2)"},
      {"bark_drag_coefficient", &P::bark_drag_coefficient, "", 0.0, 5.0, false,
       "C_D of a branch (cylinder in cross flow, Hoerner 1965: 1.0 - 1.2)"},
      {"bark_lift_coefficient", &P::bark_lift_coefficient, "", 0.0, 5.0, false,
       "C_L of a branch (paper solver; a cylinder has none on average)"},
      {"leaf_drag_coefficient", &P::leaf_drag_coefficient, "", 0.0, 5.0, false,
       "C_D of a leaf blade normal to the flow (flat plate 1.17)"},
      {"leaf_lift_coefficient", &P::leaf_lift_coefficient, "", 0.0, 5.0, false,
       "C_L(a) = value x sin 2a (the paper prints 0.75)"},
      {"leaf_frequency", &P::leaf_frequency_hz, "Hz", 1e-6, 50.0, true, "mean natural frequency of a leaf on its stalk"},
      {"leaf_frequency_spread", &P::leaf_frequency_spread, "", 0.0, 0.9, false, "+- relative variation per leaf"},
      {"leaf_damping_ratio", &P::leaf_damping_ratio, "", 0.0, 2.0, false, "damping ratio of the stalk rotation"},
      {"leaf_areal_density", &P::leaf_areal_density, "kg/m^2", 1e-9, 5.0, true,
       "fresh leaf mass per area; a species whose tree file sets `[leaves] areal_density` (the spruce and pine "
       "presets: needle shoots) uses its own (docs/tree-format.md)"},
      {"leaf_max_angle", &P::leaf_max_angle_deg, "degrees", 1e-6, 90.0, true, "clamp of flap and twist"},
      {"leaf_twist_ratio", &P::leaf_twist_ratio, "", 1e-6, 10.0, true, "twist frequency / flap frequency"},
      {"leaf_flutter", &P::leaf_flutter, "", 0.0, 2.0, false, "relative amplitude of the sub-lattice flutter forcing"},
      {"leaf_reconfiguration_speed", &P::leaf_reconfiguration_speed, "m/s", 0.0, 100.0, false,
       "leaves' drag on their segment is k u^2 / (1 + u / value) (reconfiguration, Vogel 1989); 0 = rigid leaves"},
      {"leaf_dynamics", &P::leaf_dynamics, "", 0.0, 1.0, false,
       "leaves flap and twist on their stalks; false: they ride rigidly on their segments (their drag still loads "
       "the branches) and cost nothing per step"},
      {"max_bend", &P::max_bend_deg, "degrees", 1e-6, 90.0, true,
       "beam: largest bend of one segment against its predecessor"},
      {"wind_lattice", &P::wind_lattice, "", 2.0, 16.0, false,
       "wind samples per axis of each tree's lattice (n^3 points)"},
      {"wind_sample_dt", &P::wind_sample_dt, "s", 0.0, 1.0, false,
       "the lattice is refreshed on this time grid and interpolated between; 0 = every solver step"},
      {"paper_restoring", &P::paper_restoring, "", 0.0, 0.99, false, "k in F2 = -k F(t-1)"},
      {"paper_damping", &P::paper_damping, "N s^2", 0.0, 1e6, false, "k in F3 = -k W abs(W)"},
      {"paper_drag_coefficient", &P::paper_drag_coefficient, "", 0.0, 5.0, false,
       "paper solver C_D (the paper's printed C_L and C_D read as swapped)"},
      {"paper_lift_coefficient", &P::paper_lift_coefficient, "", 0.0, 5.0, false, "paper solver C_L"},
      {"paper_max_sine", &P::paper_max_sine, "", 1e-6, 1.0, true, "clamp of delta / L before asin (eq. 4)"},
      {"beam_max_dt", &P::beam_max_dt, "s", 1e-6, 1.0, true, "largest time step the beam solver accepts"},
      {"paper_max_dt", &P::paper_max_dt, "s", 1e-6, 1.0, true, "largest time step the paper solver accepts"},
  };
  return table;
}

namespace {
std::string num(double v) { return config::short_number(v); }
}  // namespace

std::string sim_params_markdown() {
  const SimParams d;
  std::string s = "| key | unit | default | allowed | meaning |\n|---|---|---|---|---|\n";
  s += "| `solver` | - | \"" + std::string(solver_name(d.solver)) +
       "\" | \"beam\", \"paper\" | the physical modal beam model, or the paper's model as published |\n";
  for (const SimParamInfo& r : sim_param_table()) {
    std::string def, allowed;
    if (auto m = std::get_if<double SimParams::*>(&r.member)) {
      def = num(d.**m);
      allowed = (r.positive ? "(0" : "[" + num(r.lo)) + ", " + num(r.hi) + "]";
    } else if (auto i = std::get_if<int SimParams::*>(&r.member)) {
      def = std::to_string(d.**i);
      allowed = num(r.lo) + " .. " + num(r.hi);
    } else {
      def = d.*std::get<bool SimParams::*>(r.member) ? "true" : "false";
      allowed = "true / false";
    }
    s += "| `" + std::string(r.key) + "` | " + (*r.unit ? r.unit : "-") + " | " + def + " | " + allowed + " | " +
         r.help + " |\n";
  }
  return s;
}

}  // namespace treesway::sim
