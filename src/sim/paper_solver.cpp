// The paper's model (section 4), as published. Per segment, a cantilever fixed at its base:
//   F1 = drag (eq. 1) + lift (eq. 2) on the windward area S = 2 R L at the segment's midpoint,
//        F_D = 1/2 C_D rho v^2 S along the wind, F_L = 1/2 C_L rho v^2 S across it;
//   F2 = -k_r F(t-1), "restoring, tied to the force of the previous step";
//   F3 = -k_d W |W|, "k W^2 against the motion", W the segment's angular velocity;
//   F(t) = F1 + F2 + F3; only the component perpendicular to the axis bends the segment:
//   delta = 4 F L^3 / (3 pi E R^4)   (eq. 3, = F L^3 / 3EI with I = pi R^4 / 4)
//   theta = asin(delta / L)          (eq. 4), delta / L clamped to +-paper_max_sine.
// Segments are chained: each segment's free end is the next one's fixed base, so the angles
// compose through successive frames (the paper's figure 7).
// Our readings of the damaged text (docs/physics.md): F(t-1) is the previous step's TOTAL
// force F per segment (not F1), applied with a minus sign and a dimensionless k_r in [0, 1);
// F3's sign opposes W per component, with its own coefficient k_d (N s^2); the wind speed v
// is the absolute wind at the segment (the paper has no branch velocity); R is the mean of
// the base and tip radii. The model has no mass or time constant: F2 makes F(t) a discrete
// low-pass filter of F1 whose time constant is a number of STEPS, so the motion depends on dt.
#include "sim/paper_solver.h"

#include <algorithm>
#include <cmath>

#include "treesway/core/det_math.h"
#include "treesway/core/error.h"

namespace treesway::sim {

PaperModel::PaperModel(const Tree& tree, const WoodParams& wood, const SimParams& sim) : sim_(sim) {
  validate_sim_params(sim);
  validate(wood);  // the ranges a tree file allows
  const Skeleton& sk = tree.skeleton;
  TREESWAY_CHECK(sk.size() > 0, "a tree needs a segment");
  segs_.resize(sk.size());
  lo_ = Vec3(1e30f);
  hi_ = Vec3(-1e30f);
  for (size_t i = 0; i < sk.size(); ++i) {
    const double L = sk.length[i], R = 0.5 * (double(sk.radius_base[i]) + sk.radius_tip[i]);
    if (!(L > 0.0) || !(R > 0.0) || !std::isfinite(L) || !std::isfinite(R))
      throw InputError("segment " + std::to_string(i) + ": length and radius must be positive and finite");
    PaperSegment& s = segs_[i];
    s.pred = sk.parent[i];
    TREESWAY_CHECK(s.pred < int32_t(i), "parents before children");
    const Quat rp = s.pred >= 0 ? sk.rotation[s.pred] : Quat(1, 0, 0, 0);
    const Vec3 bp = s.pred >= 0 ? sk.base[s.pred] : Vec3(0.0f);
    s.rel = glm::normalize(glm::conjugate(rp) * sk.rotation[i]);
    s.off = glm::conjugate(rp) * (sk.base[i] - bp);
    s.half_len = static_cast<float>(0.5 * L);
    s.area = static_cast<float>(2.0 * R * L);
    s.compliance = static_cast<float>(4.0 * L * L * L / (3.0 * kPi * wood.youngs_modulus * R * R * R * R));
    s.inv_len = static_cast<float>(1.0 / L);
    lo_ = glm::min(lo_, glm::min(sk.base[i], sk.tip(i)));
    hi_ = glm::max(hi_, glm::max(sk.base[i], sk.tip(i)));
  }
  const Vec3 pad(0.15f * std::max(1.0f, hi_.z - lo_.z) + 0.5f);
  lo_ -= pad;
  hi_ += pad;
}

PaperSolver::PaperSolver(std::shared_ptr<const PaperModel> model, const Tree& tree) : model_(std::move(model)) {
  state_.assign(model_->segments().size(), PaperState{{0, 0}, {0, 0}});
  extra_.assign(state_.size(), Vec3(0.0f));
  pose_ = Pose::rest(tree);
  lattice_.setup(model_->box_lo(), model_->box_hi(), model_->sim().wind_lattice);
}

void PaperSolver::set_external_loads(std::vector<ExternalLoad> loads) {
  std::fill(extra_.begin(), extra_.end(), Vec3(0.0f));
  for (const auto& l : loads) {
    TREESWAY_CHECK(l.segment >= 0 && size_t(l.segment) < extra_.size(), "external load on no segment");
    extra_[l.segment] += l.force;  // the paper applies every force at the segment's free end
  }
  external_ = std::move(loads);
}

void PaperSolver::update_pose() {
  const PaperSegment* segs = model_->segments().data();
  Quat* rot = pose_.rotation.data();
  Vec3* base = pose_.base.data();
  for (size_t i = 0; i < state_.size(); ++i) {
    const PaperSegment& s = segs[i];
    const Quat rp = s.pred >= 0 ? rot[s.pred] : Quat(1, 0, 0, 0);
    const Vec3 bp = s.pred >= 0 ? base[s.pred] : Vec3(0.0f);
    const float tx = state_[i].theta[0], ty = state_[i].theta[1];
    const Quat bend = quat_from_rotation_vector(Vec3(-ty, tx, 0.0f));
    base[i] = bp + rp * s.off;
    rot[i] = glm::normalize(rp * s.rel * bend);
  }
}

void PaperSolver::step(double t, double dt, const WindSampler& wind) {
  const SimParams& p = model_->sim();
  wind(t + dt, lattice_);
  const PaperSegment* segs = model_->segments().data();
  const float half_rho = 0.5f * static_cast<float>(p.air_density);
  const float cd = static_cast<float>(p.paper_drag_coefficient), cl = static_cast<float>(p.paper_lift_coefficient);
  const float kr = static_cast<float>(p.paper_restoring), kd = static_cast<float>(p.paper_damping);
  const float maxs = static_cast<float>(p.paper_max_sine), inv_dt = static_cast<float>(1.0 / dt);
  for (size_t i = 0; i < state_.size(); ++i) {
    const PaperSegment& s = segs[i];
    PaperState& st = state_[i];
    const Quat& r = pose_.rotation[i];
    const Vec3 ex = r * Vec3(1, 0, 0), ey = r * Vec3(0, 1, 0), ez = r * Vec3(0, 0, 1);
    Vec3 v = lattice_.sample(pose_.base[i] + ez * s.half_len);
    v -= ez * glm::dot(v, ez);  // the perpendicular part (paper: F_y in the local frame)
    const float v2 = glm::dot(v, v);
    Vec3 f1(0.0f);
    if (v2 > 0.0f) {
      const Vec3 dir = v / std::sqrt(v2);
      // Lift acts across the flow and the axis.
      f1 = (cd * dir + cl * glm::cross(ez, dir)) * (half_rho * v2 * s.area);
    }
    f1 += extra_[i];
    const float F1[2] = {glm::dot(f1, ex), glm::dot(f1, ey)};
    float theta_new[2];
    for (int k = 0; k < 2; ++k) {
      const float F2 = -kr * st.force[k];
      // F3 needs W over this step: predict theta without F3, take W from the prediction,
      // then correct once (one fixed-point pass; see physics.md).
      const float F = F1[k] + F2;
      float d = F * s.compliance * s.inv_len;
      theta_new[k] = dm::asin(std::clamp(d, -maxs, maxs));
      const float W = (theta_new[k] - st.theta[k]) * inv_dt;
      const float F3 = -kd * W * std::abs(W);
      const float Ft = F + F3;
      d = Ft * s.compliance * s.inv_len;
      theta_new[k] = dm::asin(std::clamp(d, -maxs, maxs));
      st.force[k] = Ft;
    }
    st.theta[0] = theta_new[0];
    st.theta[1] = theta_new[1];
  }
  update_pose();
}

}  // namespace treesway::sim
