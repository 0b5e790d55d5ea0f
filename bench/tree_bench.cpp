// Tree generation throughput per preset: skeleton + leaves (segments/s) and the meshes built
// from them (vertices/s). Peer: ez-tree (npm @dgreenheck/ez-tree 1.1.0), Oak Large, about
// 9k bark + 21k leaf vertices in ~20 ms; results and the comparison in bench/results/tree.md.
#include <benchmark/benchmark.h>

#include <string>

#include "treesway/ifs/ifs.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;

namespace {

const char* const kPresets[] = {"spruce", "pine", "oak", "maple", "birch", "willow"};

// The skeleton and leaves only.
void BM_Generate(benchmark::State& state) {
  const TreeParams p = load_preset(kPresets[state.range(0)]);
  size_t segments = 0, leaves = 0;
  for (auto _ : state) {
    Tree t = generate_tree(p, 1, {}, 1);
    segments = t.skeleton.size();
    leaves = t.leaves.count();
    benchmark::DoNotOptimize(t.skeleton.base.data());
  }
  state.SetLabel(kPresets[state.range(0)]);
  state.counters["segments"] = double(segments);
  state.counters["leaves"] = double(leaves);
  state.counters["segments/s"] = benchmark::Counter(double(segments), benchmark::Counter::kIsIterationInvariantRate);
}

// Everything ez-tree does for a tree: skeleton, leaves, bark mesh and leaf mesh, on `threads`
// threads (leaf placement and the leaf mesh run in parallel; the bits do not depend on it).
void generate_with_meshes(benchmark::State& state, int threads) {
  const TreeParams p = load_preset(kPresets[state.range(0)]);
  const Mesh model = build_leaf_model(p.leaves.aspect, p.leaves.crossed);
  size_t bark_v = 0, leaf_v = 0;
  for (auto _ : state) {
    Tree t = generate_tree(p, 1, {}, threads);
    Mesh bark = build_bark_mesh(t.skeleton);
    Mesh leaves = build_leaf_mesh(t, model, nullptr, threads);
    bark_v = bark.vertices.size();
    leaf_v = leaves.vertices.size();
    benchmark::DoNotOptimize(bark.vertices.data());
    benchmark::DoNotOptimize(leaves.vertices.data());
  }
  state.SetLabel(std::string(kPresets[state.range(0)]) + ", " + std::to_string(threads) + " thread" +
                 (threads == 1 ? "" : "s"));
  state.counters["bark_vertices"] = double(bark_v);
  state.counters["leaf_vertices"] = double(leaf_v);
  state.counters["vertices/s"] = benchmark::Counter(double(bark_v + leaf_v), benchmark::Counter::kIsIterationInvariantRate);
}

// One thread: the CPU-time figure of bench/results/tree.md's earlier runs.
void BM_GenerateWithMeshes(benchmark::State& state) { generate_with_meshes(state, 1); }

// Several threads (range 1): read the wall-clock column and vertices/s from real time, since
// the CPU column counts the calling thread only.
void BM_GenerateWithMeshesThreads(benchmark::State& state) { generate_with_meshes(state, int(state.range(1))); }

// Filling caller-owned memory (the GPU-upload path): no allocation inside the loop.
void BM_BarkMeshInto(benchmark::State& state) {
  const Tree t = generate_tree(load_preset(kPresets[state.range(0)]), 1);
  const MeshSizes s = bark_mesh_sizes(t.skeleton);
  std::vector<MeshVertex> v(s.vertices);
  std::vector<uint32_t> ix(s.indices);
  for (auto _ : state) {
    build_bark_mesh(t.skeleton, {}, v.data(), ix.data());
    benchmark::DoNotOptimize(v.data());
  }
  state.SetLabel(kPresets[state.range(0)]);
  state.counters["vertices/s"] = benchmark::Counter(double(s.vertices), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ChaosGame(benchmark::State& state) {
  const TreeParams p = load_preset("maple");
  ifs::ChaosOptions o;
  o.points = 100000;
  for (auto _ : state) {
    auto pts = ifs::chaos_game(p.ifs, 1, o);
    benchmark::DoNotOptimize(pts.data());
  }
  state.counters["points/s"] = benchmark::Counter(double(o.points), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_Generate)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GenerateWithMeshes)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GenerateWithMeshesThreads)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 5, 1), {2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_BarkMeshInto)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ChaosGame)->Unit(benchmark::kMillisecond);
