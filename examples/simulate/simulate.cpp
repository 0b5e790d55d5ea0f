// A complete simulation with the library (docs/api.md): grow a birch, put it and a copy in a
// scene with a fresh breeze, step 10 s of sway and print how far the crown's highest point
// moves. Built by CMake and run by the test suite (example_simulate).
#include <cstdio>
#include <exception>
#include <memory>

#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"

int main() {
  try {
    using namespace treesway;
    SceneDesc desc;
    desc.wind.mean_speed = 8.0;  // m/s at the reference height (docs/wind-format.md)
    SceneTreeDesc birch;
    birch.species = "birch";
    birch.params = load_preset("birch");
    // A tree grown here and handed to the scene as it is (or set `seed` and let it grow one).
    birch.tree = std::make_shared<const Tree>(generate_tree(birch.params, /*seed=*/7));
    desc.trees.push_back(birch);
    birch.position = Vec3(9.0f, 0.0f, 0.0f);  // a second instance of the same tree
    desc.trees.push_back(birch);

    Scene scene(desc);
    const Skeleton& sk = scene.tree(0).skeleton;
    size_t top = 0;  // the segment whose tip is highest at rest
    for (size_t i = 0; i < sk.size(); ++i)
      if (sk.tip(i).z > sk.tip(top).z) top = i;

    double peak = 0.0;
    for (int k = 0; k < 100; ++k) {
      scene.step(0.1);  // 0.1 s a call; sub-stepped inside if the solver needs it
      const Pose& pose = scene.pose(0);  // tree 0's frame: trunk base at the origin
      const Vec3 tip = pose.base[top] + pose.rotation[top] * Vec3(0.0f, 0.0f, sk.length[top]);
      const double moved = glm::length(tip - sk.tip(top));
      if (moved > peak) peak = moved;
    }
    std::printf("simulated %.1f s of %zu trees (%zu segments each): the crown top moved up to %.3f m\n", scene.time(),
                scene.tree_count(), sk.size(), peak);
    return peak > 0.0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simulate: %s\n", e.what());
    return 1;
  }
}
