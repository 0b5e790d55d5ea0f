// The interactive viewer behind `treesway view`: a GLFW window, the shared Renderer, and Dear
// ImGui panels for species, wind, solver, time, views, live plots and statistics.
#pragma once

#ifdef TREESWAY_HAVE_RENDER

#include <string>

#include "render_options.h"
#include "treesway/core/limits.h"
#include "treesway/sim/scene.h"

namespace treesway::app {

struct ViewerArgs {
  SceneDesc desc;
  Limits limits;
  LookOptions look;
  int width = 1280, height = 800;  ///< window size
  std::string screenshot;          ///< with frames > 0: save the window here after `frames` frames and quit
  int frames = 0;
  int threads = 1;
  bool quiet = false;  ///< no console messages (the screenshot line)
};

/// Runs until the window closes. No display: RuntimeError suggesting `treesway render`.
void run_viewer(ViewerArgs args);

}  // namespace treesway::app

#endif
