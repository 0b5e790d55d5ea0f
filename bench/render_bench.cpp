// Frame time of headless rendering (EGL) at 1280x720: one tree and a forest of 100 trees of
// the default species, drawing only and simulation + drawing; and BM_ForestFrame, forests of
// 1 / 100 / 1,000 / 10,000 trees of three species (culling, levels of detail, impostors) with
// the default camera framing the whole scene. Runs unchanged on Mesa's llvmpipe (CPU) and on
// a GPU's EGL ($TREESWAY_EGL_DEVICE picks the device, $TREESWAY_BENCH_SIZE=WxH the frame;
// bench/gpu.sh). Counters per frame: draw calls, triangles, leaves, trees per level.
// Results with the machine they ran on: bench/results/render.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "treesway/render/egl_context.h"
#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"
#include "treesway/core/rng.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

render::EglContext& context() {
  static render::EglContext ctx;
  return ctx;
}

// n trees of the default species on a square grid 9 m apart, the same seed, so they share
// one template (one bark and one leaf draw per pass for all of them).
SceneDesc forest(int n) {
  SceneDesc desc = scene_from_preset("spruce", 1);
  const SceneTreeDesc one = desc.trees.at(0);
  desc.trees.clear();
  int side = 1;
  while (side * side < n) ++side;
  for (int i = 0; i < n; ++i) {
    SceneTreeDesc t = one;
    t.position = Vec3(9.0f * float(i % side - side / 2), 9.0f * float(i / side - side / 2), 0.0f);
    t.yaw_deg = float((i * 137) % 360);
    desc.trees.push_back(t);
  }
  return desc;
}

struct Rig {
  Scene scene;
  render::Renderer renderer;
  render::Camera camera;
  explicit Rig(int n)
      : scene(forest(n)), renderer([] {
          context().make_current();
          render::RendererOptions o;
          o.width = 1280;
          o.height = 720;
          return o;
        }()) {
    render::add_scene(renderer, scene);
    render::CameraParams p;
    p.preset = n > 1 ? "orbit" : "front";
    camera = render::make_camera(p, renderer.bounds(), 2.0, 1280.0f / 720.0f);
  }
};

void counters(benchmark::State& state, const render::RenderStats& s) {
  state.counters["draw_calls"] = double(s.draw_calls);
  state.counters["triangles"] = double(s.triangles);
  state.counters["leaves"] = double(s.leaves);
  state.counters["segments"] = double(s.segments);
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_DrawFrame(benchmark::State& state) {
  Rig rig(int(state.range(0)));
  rig.scene.step(1.0 / 60.0);
  render::update_poses(rig.renderer, rig.scene);
  rig.renderer.render(rig.camera);  // warm-up: shader compilation, first uploads
  rig.renderer.finish();
  for (auto _ : state) {
    rig.renderer.render(rig.camera);
    rig.renderer.finish();
  }
  counters(state, rig.renderer.stats());
  state.SetLabel(render::Renderer::gl_description());
}
BENCHMARK(BM_DrawFrame)->Arg(1)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the shadow pass costs: the same frame without it.
void BM_DrawFrameNoShadows(benchmark::State& state) {
  Rig rig(int(state.range(0)));
  render::DrawOptions d;
  d.shadows = false;
  rig.renderer.render(rig.camera, d);
  rig.renderer.finish();
  for (auto _ : state) {
    rig.renderer.render(rig.camera, d);
    rig.renderer.finish();
  }
  counters(state, rig.renderer.stats());
}
BENCHMARK(BM_DrawFrameNoShadows)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The 60-fps target's loop: one 1/60 s simulation step of every tree, pose upload, draw.
void BM_SimulateAndDrawFrame(benchmark::State& state) {
  Rig rig(int(state.range(0)));
  rig.renderer.render(rig.camera);
  rig.renderer.finish();
  for (auto _ : state) {
    rig.scene.step(1.0 / 60.0);
    render::update_poses(rig.renderer, rig.scene);
    rig.renderer.render(rig.camera);
    rig.renderer.finish();
  }
  counters(state, rig.renderer.stats());
}
BENCHMARK(BM_SimulateAndDrawFrame)->Arg(1)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reading a 1280x720 frame back (what `treesway render` adds per frame before encoding).
void BM_ReadPixels(benchmark::State& state) {
  Rig rig(1);
  rig.renderer.render(rig.camera);
  for (auto _ : state) benchmark::DoNotOptimize(rig.renderer.read_pixels());
}
BENCHMARK(BM_ReadPixels)->Unit(benchmark::kMillisecond)->UseRealTime();


// --- Forests at scale (issue 14): the renderer alone, poses supplied as the scene would ---

std::pair<int, int> bench_size() {
  int w = 1280, h = 720;
  if (const char* s = std::getenv("TREESWAY_BENCH_SIZE")) {
    if (std::sscanf(s, "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192) {
      std::fprintf(stderr, "TREESWAY_BENCH_SIZE='%s': WIDTHxHEIGHT expected, 16..8192 each\n", s);
      std::exit(2);
    }
  }
  return {w, h};
}

// Three species (spruce, pine, birch; seed 1 each, grown once per process), n trees on a
// jittered square grid 8 m apart, each turned at random; every tree posed through the pose
// source (a per-species pose, so skinning costs what it costs with a Scene).
struct ForestRig {
  struct Kind {
    Tree tree;
    Pose pose;
    render::SpeciesLook look;
    float aspect = 0.6f;
    bool crossed = false;
  };
  static const std::vector<Kind>& kinds() {
    static const std::vector<Kind> k = [] {
      std::vector<Kind> out;
      for (const char* name : {"spruce", "pine", "birch"}) {
        const TreeParams p = load_preset(name);
        Kind kind;
        kind.tree = generate_tree(p, 1);
        kind.pose = Pose::rest(kind.tree);
        kind.look = render::species_look(p);
        kind.aspect = p.leaves.aspect;
        kind.crossed = p.leaves.crossed;
        out.push_back(std::move(kind));
      }
      return out;
    }();
    return k;
  }
  render::Renderer renderer;
  render::Camera camera;
  std::vector<size_t> species_of;
  explicit ForestRig(int n)
      : renderer([] {
          context().make_current();
          render::RendererOptions o;
          std::tie(o.width, o.height) = bench_size();
          return o;
        }()) {
    const auto& k = kinds();
    // Each species with its LOD1 and LOD2 meshes, as `treesway render` gives a forest's
    // templates (render::add_scene); without them full detail stands in down to the impostors.
    for (const auto& kind : k) {
      const Mesh bark = build_bark_mesh(kind.tree.skeleton), model = build_leaf_model(kind.aspect, kind.crossed);
      const size_t id = renderer.add_species(kind.tree, bark, model, kind.look);
      if (n > 1) render::add_species_levels(renderer, id, kind.tree, build_tree_lods(kind.tree, bark, model), kind.look);
    }
    int side = 1;
    while (side * side < n) ++side;
    Pcg32 rng(42);
    for (int i = 0; i < n; ++i) {
      const size_t sp = n == 1 ? 0 : static_cast<size_t>(i) % k.size();
      const Vec3 at(8.0f * (float(i % side - side / 2) + rng.uniform(-0.3f, 0.3f)),
                    8.0f * (float(i / side - side / 2) + rng.uniform(-0.3f, 0.3f)), 0.0f);
      renderer.add_tree(sp, glm::rotate(glm::translate(Mat4(1.0f), at), rng.uniform(0.0f, 6.2831853f), kUp));
      species_of.push_back(sp);
    }
    renderer.set_pose_source([this](size_t i, bool) { return &kinds()[species_of[i]].pose; });
    camera = render::make_camera({}, renderer.bounds(), 0.0, float(renderer.width()) / float(renderer.height()));
  }
};

void BM_ForestFrame(benchmark::State& state) {
  ForestRig rig(int(state.range(0)));
  rig.renderer.render(rig.camera);  // warm-up: shaders, impostor atlases, first uploads
  rig.renderer.finish();
  for (auto _ : state) {
    rig.renderer.render(rig.camera);
    rig.renderer.finish();
  }
  const auto& s = rig.renderer.stats();
  counters(state, s);
  state.counters["visible"] = double(s.visible);
  state.counters["full"] = double(s.per_level[0]);
  state.counters["lod1"] = double(s.per_level[1]);
  state.counters["lod2"] = double(s.per_level[2]);
  state.counters["impostor"] = double(s.per_level[3]);
  state.counters["matrices"] = double(s.matrices);
  state.SetLabel(render::Renderer::gl_description() + ", " + std::to_string(rig.renderer.width()) + "x" +
                 std::to_string(rig.renderer.height()));
}
BENCHMARK(BM_ForestFrame)->Arg(1)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
