// parallel_for's own cost: an empty body at 1, 2 and 4 threads, so what remains is the
// overhead of one call (posting the blocks, waking workers, waiting for them). The sway solver
// makes several calls per step (one per tree level, one for the leaves), so this is paid a few
// times per 0.5 ms step. Wall-clock time (UseRealTime): the caller mostly waits. Results:
// bench/results/core.md.
#include <benchmark/benchmark.h>

#include <atomic>

#include "treesway/core/parallel.h"

using namespace treesway;

namespace {

void BM_ParallelForOverhead(benchmark::State& state) {
  const int threads = int(state.range(0));
  for (auto _ : state) {
    parallel_for(size_t(threads), threads, [](size_t b, size_t e) { benchmark::DoNotOptimize(b + e); });
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ParallelForOverhead)->Arg(1)->Arg(2)->Arg(4)->UseRealTime();

// A body of a few us per block (~7 us for all 64k floats on one core here): overhead against
// useful work, where a worker that is slow to wake shows.
void BM_ParallelForSmallWork(benchmark::State& state) {
  const int threads = int(state.range(0));
  constexpr size_t kN = 1 << 16;
  static float data[kN];
  for (auto _ : state) {
    parallel_for(kN, threads, [](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) data[i] = data[i] * 0.999f + 1.0f;
      benchmark::ClobberMemory();
    });
  }
  state.SetItemsProcessed(state.iterations() * int64_t(kN));
}
BENCHMARK(BM_ParallelForSmallWork)->Arg(1)->Arg(2)->UseRealTime();

}  // namespace
