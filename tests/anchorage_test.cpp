// Field-frequency levers (follow-up of issue 4, docs/physics.md "Real trees"): root-plate
// anchorage against the theory of a spring-hinged cantilever, the stem-form exponent of the
// generator, and a species' own foliage mass reaching the solver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sim/beam_solver.h"
#include "sim_trees.h"
#include "treesway/core/error.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;
using namespace treesway::sim;

namespace {

using namespace simtest::cantilever;
using simtest::kCalm;

std::shared_ptr<BeamModel> model_of(const Tree& tree, double k_root) {
  WoodParams w;
  w.youngs_modulus = kE;
  w.density = kRho;
  w.damping_ratio = 0.05;
  w.root_stiffness = k_root;
  SimParams sim;
  sim.bark_drag_coefficient = 0.0;
  return std::make_shared<BeamModel>(tree, w, sim);
}

// First root beta of the uniform cantilever on a rotational spring k (kappa = k L / EI):
// w = A cos bx + B sin bx + C cosh bx + D sinh bx with w(0) = 0, EI w''(0) = k w'(0),
// w''(L) = w'''(L) = 0 gives 1 + cos b cosh b + (b / kappa)(cos b sinh b - sin b cosh b) = 0
// (kappa -> infinity: the clamped 1 + cos b cosh b = 0, b = 1.8751). omega = b^2 sqrt(EI / (rho A L^4)).
double spring_hinged_beta(double kappa) {
  auto f = [kappa](double b) {
    return 1.0 + std::cos(b) * std::cosh(b) + (b / kappa) * (std::cos(b) * std::sinh(b) - std::sin(b) * std::cosh(b));
  };
  double lo = 1e-3, hi = 1.8751;  // f(lo) > 0, f(1.8751) <= 0 for any finite kappa
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(RootAnchorage, FirstFrequencyMatchesTheSpringHingedCantilever) {
  const Tree tree = simtest::straight_trunk(32, kL, kR);
  for (double kappa : {0.5, 2.0, 10.0, 100.0}) {
    const auto model = model_of(tree, kappa * ei() / kL);
    const double b = spring_hinged_beta(kappa);
    const double expect = b * b * std::sqrt(ei() / (rho_a() * std::pow(double(kL), 4)));
    const double got = model->branches()[0].omega[0];
    std::printf("[anchorage] kappa %6.1f: omega %.5f rad/s, theory %.5f (beta %.4f), error %+.3f %%\n", kappa, got,
                expect, b, 100.0 * (got / expect - 1.0));
    EXPECT_NEAR(got, expect, 0.01 * expect) << "kappa " << kappa;
  }
}

TEST(RootAnchorage, ZeroMeansClampedAndStiffSpringsConvergeToIt) {
  const Tree tree = simtest::straight_trunk(32, kL, kR);
  const double clamped = model_of(tree, 0.0)->branches()[0].omega[0];
  const double b = 1.87510407;
  EXPECT_NEAR(clamped, b * b * std::sqrt(ei() / (rho_a() * std::pow(double(kL), 4))), 0.001 * clamped);
  const double stiff = model_of(tree, 1e6 * ei() / kL)->branches()[0].omega[0];
  EXPECT_NEAR(stiff, clamped, 1e-4 * clamped);
  EXPECT_LT(model_of(tree, ei() / kL)->branches()[0].omega[0], 0.8 * clamped);
}

// Static tip load F: the stem bends by F L^3 / 3EI and the root plate turns by F L / k,
// carrying the tip a further F L^2 / k; the pose shows both (the base segment turns).
TEST(RootAnchorage, StaticTipLoadAddsTheRootRotation) {
  const Tree tree = simtest::straight_trunk(32, kL, kR);
  const double k = 3.0 * ei() / kL, F = 100.0;
  BeamSolver solver(model_of(tree, k), tree);
  solver.set_external_loads({{31, 1.0f, Vec3(float(F), 0, 0)}});
  solver.solve_static(0.0, kCalm);
  const Pose& p = solver.pose();
  const Vec3 tip = p.base[31] + (p.rotation[31] * Vec3(0, 0, 1)) * tree.skeleton.length[31];
  const double expect = F * std::pow(double(kL), 3) / (3.0 * ei()) + F * double(kL) * kL / k;
  std::printf("[anchorage] tip load on a sprung base: tip %.5f m, theory %.5f m\n", tip.x, expect);
  EXPECT_NEAR(tip.x, expect, 0.05 * expect);
  const Vec3 axis0 = p.rotation[0] * Vec3(0, 0, 1);
  EXPECT_GT(axis0.x, 0.3f * float(F * kL / k));  // the first segment leans: the root plate turned
}

TEST(RootAnchorage, NegativeStiffnessIsRejected) {
  const Tree tree = simtest::straight_trunk(8, kL, kR);
  EXPECT_THROW(model_of(tree, -1.0), InputError);
  const std::string text = "name = \"t\"\ndepth = 0\n[wood]\nroot_stiffness = -5.0\n";
  try {
    parse_tree_params(text, "bad.toml");
    FAIL() << "negative root_stiffness accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("root_stiffness"), std::string::npos) << e.what();
  }
}

// taper_shape p: r(t) = R ((1 - taper) + taper (1 - t)^p) along the trunk.
TEST(StemForm, TaperShapeFollowsThePowerLawAndOneIsTheCone) {
  TreeParams p = parse_tree_params("name = \"t\"\ndepth = 0\n[trunk]\nlength = 10.0\nradius = 0.2\n"
                                   "taper = [0.9, 0.9]\nsegments = [10, 3]\ntaper_shape = [0.5, 1.0]\n",
                                   "t.toml");
  const Tree t = generate_tree(p, 1);
  for (int i = 0; i < 10; ++i) {
    const double u = double(i) / 10.0;
    EXPECT_NEAR(t.skeleton.radius_base[i], 0.2 * (0.1 + 0.9 * std::sqrt(1.0 - u)), 1e-5) << i;
  }
  p.ifs.trunk.taper_shape = Vec2(1.0f);
  const Tree cone = generate_tree(p, 1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cone.skeleton.radius_base[i], 0.2f * (1.0f - 0.9f * (float(i) / 10.0f)));
  // Fuller than the cone everywhere between base and tip.
  for (int i = 1; i < 10; ++i) EXPECT_GT(t.skeleton.radius_base[i], cone.skeleton.radius_base[i]);
}

TEST(StemForm, BadTaperShapeNamesFileLineAndRange) {
  try {
    parse_tree_params("name = \"t\"\n[trunk]\ntaper_shape = [0.1, 1.0]\n", "bad.toml");
    FAIL() << "taper_shape 0.1 accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.toml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("taper_shape"), std::string::npos) << m;
    EXPECT_NE(m.find("0.2"), std::string::npos) << m;
  }
}

// A species' foliage areal density reaches the solver: heavier needle shoots lower the
// trunk frequency; 0 keeps the scene's leaf_areal_density.
TEST(FoliageMass, SpeciesArealDensityLowersTheFrequency) {
  SceneDesc d = scene_from_preset("spruce", 1);
  d.sim.leaf_areal_density = 0.25;  // exact in float and double
  d.trees[0].params.leaves.areal_density = 0.0f;
  const double light = Scene(d).trunk_frequency_hz(0);
  d.trees[0].params.leaves.areal_density = 0.25f;
  EXPECT_DOUBLE_EQ(Scene(d).trunk_frequency_hz(0), light);
  d.trees[0].params.leaves.areal_density = 3.0f;
  const double heavy = Scene(d).trunk_frequency_hz(0);
  EXPECT_LT(heavy, 0.95 * light);
  try {
    parse_tree_params("name = \"t\"\n[leaves]\nareal_density = 9.0\n", "bad.toml");
    FAIL() << "areal_density 9 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:3"), std::string::npos) << e.what();
  }
}

}  // namespace
