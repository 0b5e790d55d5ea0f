// A program that renders with treesway as an installed package (find_package(treesway
// COMPONENTS render), target treesway::render): a birch in a breeze, simulated for two
// seconds, drawn headless (EGL, no window) and written as a PNG to argv[1].
#include <cstdint>
#include <cstdio>
#include <exception>

#include "treesway/core/error.h"
#include "treesway/core/image.h"
#include "treesway/render/camera.h"
#include "treesway/render/egl_context.h"
#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"
#include "treesway/sim/scene.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT.png\n", argv[0]);
    return 2;
  }
  try {
    treesway::Scene scene(treesway::scene_from_preset("birch", /*seed=*/3));
    for (int i = 0; i < 60; ++i) scene.step(1.0 / 30.0);

    treesway::render::EglContext gl;  // current on this thread from here on
    treesway::render::RendererOptions options;
    options.width = 320;
    options.height = 240;
    treesway::render::Renderer renderer(options);
    treesway::render::add_scene(renderer, scene);
    treesway::render::update_poses(renderer, scene);
    const treesway::render::Camera camera =
        treesway::render::make_camera({}, renderer.bounds(), scene.time(), 320.0f / 240.0f);
    renderer.render(camera);
    const treesway::Image image = renderer.read_pixels();
    // Not a blank frame: the tree, the ground and the sky give many colours.
    size_t differ = 0;
    const uint8_t* corner = image.at(0, 0);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < image.channels; ++c) differ += image.at(x, y)[c] != corner[c] ? 1 : 0;
    if (image.width != 320 || image.height != 240 || differ < size_t(image.width) * size_t(image.height) / 10) {
      std::fprintf(stderr, "error: the frame is %dx%d and nearly uniform\n", image.width, image.height);
      return 1;
    }
    treesway::write_png(argv[1], image);
    std::printf("rendered %dx%d (%zu triangles, %s) to %s\n", image.width, image.height,
                renderer.stats().triangles, gl.description().c_str(), argv[1]);
  } catch (const treesway::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
