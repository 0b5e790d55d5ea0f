// treesway_web_hash: the native side of the browser test (scripts/test-web.sh). Runs a scene
// file through the same C API as the page and prints what the page prints for it, so the two
// can be compared: the pose hash after each requested step count.
//   treesway_web_hash SCENE.toml DT STEPS [STEPS ...]
// Exit 2 on bad input (the message names what), 0 otherwise.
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
  tsw_sim* sim = tsw_sim_new(argv[1], dt);
  if (!sim) {
    std::fprintf(stderr, "treesway_web_hash: %s\n", tsw_error());
    return 2;
  }
  std::printf("kernels %s, %d segments, %d leaves\n", tsw_kernel_isa(), tsw_segment_count(sim), tsw_leaf_count(sim));
  long done = 0;
  for (int a = 3; a < argc; ++a) {
    const long want = std::strtol(argv[a], &end, 10);
    if (*end != '\0' || want < done) {
      std::fprintf(stderr, "treesway_web_hash: STEPS '%s' must be a count not below the previous one\n", argv[a]);
      tsw_sim_free(sim);
      return 2;
    }
    if (tsw_sim_step(sim, int(want - done)) != 0) {
      std::fprintf(stderr, "treesway_web_hash: %s\n", tsw_error());
      tsw_sim_free(sim);
      return 1;
    }
    done = want;
    std::printf("steps %ld hash %s\n", done, tsw_pose_hash(sim));
  }
  tsw_sim_free(sim);
  return 0;
}
