// libFuzzer target: scene files ([wind], [sim], [[tree]] ...). Each input is written to a
// file in memory-backed /dev/shm and loaded the way the CLI loads it. Accepted scenes are
// stepped a few times with a tight tree-size limit.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "treesway/core/error.h"
#include "treesway/io/scene_file.h"
#include "treesway/sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/treesway-scene-fuzz-" + std::to_string(::getpid()) + ".toml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    treesway::Limits limits;
    limits.max_segments = 20000;
    limits.max_leaves = 20000;
    limits.max_trees = 16;
    const treesway::SceneDesc desc = treesway::load_scene_file(path, limits);
    treesway::Scene scene(desc, limits);
    for (int i = 0; i < 3; ++i) scene.step(1.0 / 30.0, 1);
  } catch (const treesway::InputError&) {
  }
  return 0;
}
