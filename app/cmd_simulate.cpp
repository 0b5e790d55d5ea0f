// treesway simulate: runs a scene (or one preset tree) through the wind and reports how it
// sways: a CSV time series, an SVG plot and a summary with the peak deflection and the
// dominant sway frequency. docs/scene-format.md (the command), docs/physics.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "common.h"
#include "progress.h"
#include "treesway/core/error.h"
#include "treesway/core/progress.h"
#include "treesway/io/atomic_file.h"
#include "treesway/io/plot.h"
#include "treesway/sim/scene.h"
#include "treesway/sim/spectrum.h"
#include "treesway/wind/wind_params.h"

namespace treesway::app {
namespace {

struct SimulateArgs {
  SceneSource src;
  double duration = 60.0, dt = 1.0 / 30.0, sample_dt = 0.0;
  std::string csv, plot, solver;
  int threads = 0;
  int branch_tip = -1;
  bool quiet = false;
  Limits limits;
};

void require_finite_positive(double v, const char* flag) {
  if (!std::isfinite(v) || !(v > 0.0))
    throw InputError(std::string(flag) + ": must be a positive finite number (got " + std::to_string(v) + ")");
}

Vec3 segment_tip(const Pose& p, const Skeleton& s, size_t i) {
  return p.base[i] + (p.rotation[i] * Vec3(0, 0, 1)) * s.length[i];
}

// The tip segment of the longest level-1 branch (the default --branch-tip).
int longest_lateral(const Skeleton& s) {
  int best = -1;
  float best_len = -1.0f;
  for (size_t b = 0; b < s.branches.size(); ++b) {
    if (s.branches[b].level != 1) continue;
    float len = 0.0f;
    for (int k = 0; k < s.branches[b].segment_count; ++k) len += s.length[s.branches[b].first_segment + k];
    if (len > best_len) best_len = len, best = int(b);
  }
  return best;
}

// Largest bend of any segment relative to its rest orientation to its predecessor, degrees.
double max_bend_deg(const Skeleton& s, const Pose& p) {
  double worst = 0.0;
  for (size_t i = 0; i < s.size(); ++i) worst = std::max(worst, segment_bend_rad(s, p, i));
  return degrees(worst);
}

void run(SimulateArgs& a) {
  require_finite_positive(a.duration, "--duration");
  if (a.duration > a.limits.max_duration_s)
    throw InputError("--duration: " + std::to_string(a.duration) + " s is longer than the limit of " +
                     std::to_string(a.limits.max_duration_s) + " s (--max-duration)");
  require_finite_positive(a.dt, "--dt");
  if (a.sample_dt != 0.0) require_finite_positive(a.sample_dt, "--sample-dt");
  if (a.threads < 0) throw InputError("--threads: must be 0 (all cores) or a positive number");
  SceneDesc desc = a.src.load(a.limits);
  if (!a.solver.empty()) desc.sim.solver = parse_solver_name(a.solver);
  validate_dt(desc.sim, a.dt, "--dt");
  const size_t steps = static_cast<size_t>(std::llround(a.duration / a.dt));
  if (steps == 0) throw InputError("--duration: shorter than one --dt step");
  const double sample_dt = a.sample_dt > 0.0 ? std::max(a.sample_dt, a.dt) : a.dt;
  const size_t every = std::max<size_t>(1, static_cast<size_t>(std::llround(sample_dt / a.dt)));
  const size_t rows = steps / every + 1;
  if (rows > a.limits.max_frames)
    throw InputError("--duration / --sample-dt: " + std::to_string(rows) + " samples; at most " +
                     std::to_string(a.limits.max_frames) + " are allowed (--max-frames; or use a larger --sample-dt)");
  if (!a.csv.empty()) check_writable(a.csv);
  if (!a.plot.empty()) check_writable(a.plot);

  Scene scene(desc, a.limits);
  const size_t nt = scene.tree_count();
  const Tree& t0 = scene.tree(0);
  int bt = a.branch_tip;
  if (bt < 0) bt = longest_lateral(t0.skeleton);
  if (bt >= int(t0.skeleton.branches.size()))
    throw InputError("--branch-tip: tree 0 has " + std::to_string(t0.skeleton.branches.size()) +
                     " branches; allowed 0.." + std::to_string(t0.skeleton.branches.size() - 1));
  const bool have_branch = bt >= 0;
  const size_t branch_seg =
      have_branch ? size_t(t0.skeleton.branches[bt].first_segment + t0.skeleton.branches[bt].segment_count - 1) : 0;

  // Per tree: trunk tip segment, rest trunk tip, height (wind is reported at 2/3 of it).
  std::vector<size_t> trunk_tip(nt);
  std::vector<Vec3> rest_tip(nt);
  std::vector<float> height(nt);
  for (size_t i = 0; i < nt; ++i) {
    const Skeleton& s = scene.tree(i).skeleton;
    trunk_tip[i] = size_t(s.branches[0].first_segment + s.branches[0].segment_count - 1);
    rest_tip[i] = s.tip(trunk_tip[i]);
    float h = 0.0f;
    for (size_t k = 0; k < s.size(); ++k) h = std::max(h, s.tip(k).z);
    height[i] = h;
  }
  const Vec3 rest_branch = have_branch ? t0.skeleton.tip(branch_seg) : Vec3(0.0f);
  const double dir = radians(desc.wind.direction_deg);
  const Vec3 along(float(std::cos(dir)), float(std::sin(dir)), 0.0f);

  std::vector<double> time;
  std::vector<std::vector<double>> wind(nt), tipd(nt), tipx(nt), tipy(nt);
  std::vector<double> branchd, bend, along0;
  double peak = 0.0, peak_t = 0.0, peak_bend = 0.0;
  size_t peak_tree = 0;
  auto sample = [&]() {
    const double t = scene.time();
    time.push_back(t);
    for (size_t i = 0; i < nt; ++i) {
      const Mat4 m = scene.instance_matrix(i);
      const Vec3 probe = Vec3(m * Vec4(0.0f, 0.0f, 2.0f / 3.0f * height[i], 1.0f));
      const Vec3 u = scene.wind().velocity(probe, t);
      wind[i].push_back(std::hypot(double(u.x), double(u.y)));
      // Displacement in world axes (the tree frame turned by the instance's yaw).
      const Vec3 d = Mat3(m) * (segment_tip(scene.pose(i), scene.tree(i).skeleton, trunk_tip[i]) - rest_tip[i]);
      const double h = std::hypot(double(d.x), double(d.y));
      tipd[i].push_back(h);
      tipx[i].push_back(d.x);
      tipy[i].push_back(d.y);
      if (h > peak) peak = h, peak_t = t, peak_tree = i;
      if (i == 0) along0.push_back(glm::dot(d, along));
    }
    if (have_branch)
      branchd.push_back(glm::length(segment_tip(scene.pose(0), t0.skeleton, branch_seg) - rest_branch));
    double b = 0.0;
    for (size_t i = 0; i < nt; ++i) b = std::max(b, max_bend_deg(scene.tree(i).skeleton, scene.pose(i)));
    bend.push_back(b);
    peak_bend = std::max(peak_bend, b);
  };

  size_t segments = 0, leaves = 0;
  for (size_t i = 0; i < nt; ++i) segments += scene.tree(i).skeleton.size(), leaves += scene.tree(i).leaves.count();
  if (!a.quiet)
    std::fprintf(stderr, "simulate: %zu tree(s), %zu segments, %zu leaves, %s solver, dt %.4g s, %zu steps\n", nt,
                 segments, leaves, solver_name(desc.sim.solver), a.dt, steps);
  ProgressBar bar("simulate", "steps", !a.quiet);
  sample();
  const auto start = std::chrono::steady_clock::now();
  for (size_t k = 1; k <= steps; ++k) {
    scene.step(a.dt, a.threads);
    if (k % every == 0) sample();
    if (!bar.update(k, steps)) throw Cancelled();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.finish();
  for (double v : along0)
    if (!std::isfinite(v)) throw RuntimeError("the simulation produced a non-finite pose (please report this)");

  if (!a.csv.empty()) {
    std::vector<std::string> header{"time_s"};
    std::vector<std::vector<double>> cols{time};
    for (size_t i = 0; i < nt; ++i) {
      const std::string p = "tree" + std::to_string(i) + "_";
      header.insert(header.end(), {p + "wind_mps", p + "trunk_tip_m", p + "trunk_tip_x_m", p + "trunk_tip_y_m"});
      cols.insert(cols.end(), {wind[i], tipd[i], tipx[i], tipy[i]});
    }
    if (have_branch) {
      header.push_back("branch" + std::to_string(bt) + "_tip_m");
      cols.push_back(branchd);
    }
    header.push_back("max_bend_deg");
    cols.push_back(bend);
    write_csv(a.csv, header, cols);
  }
  if (!a.plot.empty()) {
    const size_t shown = std::min<size_t>(nt, 6);
    Plot pw{"Wind at the trees (2/3 of tree height)", "time t (s)", "horizontal wind speed (m/s)", {}};
    Plot pd{"Trunk tip displacement", "time t (s)", "horizontal displacement (m)", {}};
    for (size_t i = 0; i < shown; ++i) {
      PlotSeries w;
      w.label = "tree " + std::to_string(i);
      w.x = time;
      w.y = wind[i];
      pw.series.push_back(w);
      PlotSeries d = w;
      d.y = tipd[i];
      pd.series.push_back(d);
    }
    Plot pb{"Branch tip and largest bend", "time t (s)", "", {}};
    if (have_branch) {
      PlotSeries s;
      s.label = "branch " + std::to_string(bt) + " tip displacement (m)";
      s.x = time;
      s.y = branchd;
      pb.series.push_back(s);
    }
    PlotSeries sb;
    sb.label = "largest segment bend (degrees)";
    sb.x = time;
    sb.y = bend;
    Plot pbend{"Largest bend of a segment", "time t (s)", "bend (degrees)", {sb}};
    std::vector<Plot> panels{pw, pd};
    if (have_branch) {
      pb.y_label = "displacement (m)";
      panels.push_back(pb);
    }
    panels.push_back(pbend);
    SvgOptions o;
    o.title = "treesway simulate: " + desc.source + " (" + solver_name(desc.sim.solver) + " solver)";
    write_svg_plot(a.plot, panels, o);
  }
  // Dominant sway frequency of tree 0's trunk tip: the peak of the periodogram of its
  // along-wind VELOCITY, skipping the first 10 % (the start from rest). The displacement's
  // spectrum is dominated by the slow wind itself (background response); weighting by f^2
  // (differencing) brings out the resonant sway peak.
  std::vector<double> vel;
  const double sdt = a.dt * double(every);
  for (size_t k = along0.size() / 10 + 1; k < along0.size(); ++k) vel.push_back((along0[k] - along0[k - 1]) / sdt);
  const SpectrumPeak pk = dominant_frequency(vel, sdt, 0.05);
  std::printf("treesway simulate: %s, %zu tree(s), %s solver, %.1f s simulated at dt %.4g s\n", desc.source.c_str(),
              nt, solver_name(desc.sim.solver), scene.time(), a.dt);
  std::printf("peak trunk-tip deflection: %.4f m (tree %zu at t = %.2f s); largest segment bend %.2f degrees\n", peak,
              peak_tree, peak_t, peak_bend);
  std::printf("dominant sway frequency (tree 0, trunk tip): %.3f Hz", pk.frequency_hz);
  if (scene.trunk_frequency_hz(0) > 0.0) std::printf("; first modal frequency of the trunk: %.3f Hz", scene.trunk_frequency_hz(0));
  std::printf("\n");
  if (0.5 / sdt < 1.5 * scene.trunk_frequency_hz(0))
    std::printf("note: samples every %.3g s resolve frequencies below %.3g Hz only; use a smaller --sample-dt\n", sdt,
                0.5 / sdt);
  std::printf("speed: %.3g segment-steps/s (%zu segments x %zu steps in %.2f s wall, %s kernels)\n",
              double(segments) * double(steps) / std::max(1e-9, wall), segments, steps, wall, sway_kernel_isa());
  if (!a.csv.empty()) std::printf("wrote %s\n", a.csv.c_str());
  if (!a.plot.empty()) std::printf("wrote %s\n", a.plot.c_str());
}

RegisterCommand reg(40, [](CLI::App& root) {
  auto args = std::make_shared<SimulateArgs>();
  auto* c = root.add_subcommand("simulate", "Simulate a scene or a preset tree in the wind: CSV, plot, summary");
  add_scene_options(c, args->src);
  c->add_option("--duration", args->duration, "Simulated time, s")->capture_default_str();
  c->add_option("--dt", args->dt, "Time step, s (beam solver: up to 0.1, paper solver: up to 0.05)")
      ->capture_default_str();
  c->add_option("--sample-dt", args->sample_dt, "Interval between CSV rows, s (default: every step)");
  c->add_option("--csv", args->csv, "Write the time series here (CSV)");
  c->add_option("--plot", args->plot, "Write a plot of the time series here (SVG)");
  c->add_option("--solver", args->solver, "Sway solver: beam (default) or paper; overrides the scene's [sim] solver")
      ->check(CLI::IsMember({"beam", "paper"}));
  c->add_option("--threads", args->threads, "Worker threads, 0 = all cores (results do not depend on it)")
      ->capture_default_str();
  c->add_option("--branch-tip", args->branch_tip,
                "Branch of tree 0 whose tip is reported (default: the longest level-1 branch)");
  c->add_flag("--quiet,-q", args->quiet, "No progress bar or header line");
  add_limit_options(c, args->limits);
  c->add_option("--max-duration", args->limits.max_duration_s, "Longest simulated time allowed, s")
      ->capture_default_str();
  c->callback([args] { run(*args); });
});

}  // namespace
}  // namespace treesway::app
