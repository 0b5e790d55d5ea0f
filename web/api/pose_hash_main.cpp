// treesway_web_hash: the native side of the browser test (scripts/test-web.sh). Runs a scene
// file through the same C API as the page and prints what the page prints for it, so the two
// can be compared: the pose hash after each requested step count.
//   treesway_web_hash SCENE.toml DT STEPS [STEPS ...]
// Also prints the time of tsw_sim_new and of each stretch of steps (ms a step), the native
// figures that web/test/step_bench.mjs gives for the browser module.
// Exit 2 on bad input (the message names what), 0 otherwise.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "treesway_c.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: treesway_web_hash SCENE.toml DT STEPS [STEPS ...]\n");
    return 2;
  }
  char* end = nullptr;
  const double dt = std::strtod(argv[2], &end);
  if (*end != '\0') {
    std::fprintf(stderr, "treesway_web_hash: DT '%s' is not a number\n", argv[2]);
    return 2;
  }
  using clock = std::chrono::steady_clock;
  const auto ms_since = [](clock::time_point t) {
    return std::chrono::duration<double, std::milli>(clock::now() - t).count();
  };
  const auto t_new = clock::now();
  tsw_sim* sim = tsw_sim_new(argv[1], dt);
  const double new_ms = ms_since(t_new);
  if (!sim) {
    std::fprintf(stderr, "treesway_web_hash: %s\n", tsw_error());
    return 2;
  }
  std::printf("kernels %s, %d segments, %d leaves, tsw_sim_new %.0f ms\n", tsw_sim_kernels(sim), tsw_segment_count(sim),
              tsw_leaf_count(sim), new_ms);
  long done = 0;
  for (int a = 3; a < argc; ++a) {
    const long want = std::strtol(argv[a], &end, 10);
    if (*end != '\0' || want < done) {
      std::fprintf(stderr, "treesway_web_hash: STEPS '%s' must be a count not below the previous one\n", argv[a]);
      tsw_sim_free(sim);
      return 2;
    }
    const auto t_step = clock::now();
    if (tsw_sim_step(sim, int(want - done)) != 0) {
      std::fprintf(stderr, "treesway_web_hash: %s\n", tsw_error());
      tsw_sim_free(sim);
      return 1;
    }
    const double step_ms = want > done ? ms_since(t_step) / double(want - done) : 0.0;
    done = want;
    std::printf("steps %ld hash %s (%.3f ms a step)\n", done, tsw_pose_hash(sim), step_ms);
  }
  tsw_sim_free(sim);
  return 0;
}
