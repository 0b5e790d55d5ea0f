// The viewer's state, shared by its three source files: viewer.cpp (window, main loop, scene
// stepping, screenshots), viewer_input.cpp (mouse and keys, camera presets) and
// viewer_panels.cpp (the Dear ImGui panels). Internal to the app; not installed.
#pragma once

#ifdef TREESWAY_HAVE_RENDER

#ifndef GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_NONE
#endif
#include <GLFW/glfw3.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/tree_params.h"
#include "viewer.h"
#include "viewer_orbit.h"

namespace treesway::app::viewer_detail {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A fixed-size history for the live plots.
struct History {
  std::vector<float> values = std::vector<float>(300, 0.0f);
  size_t next = 0;
  void push(float v) {
    values[next] = v;
    next = (next + 1) % values.size();
  }
  float latest() const { return values[(next + values.size() - 1) % values.size()]; }
};

class Viewer {
 public:
  explicit Viewer(ViewerArgs args) : a_(std::move(args)) {}
  void run();

 private:
  void rebuild();
  void reset_camera(const std::string& preset);
  void step_simulation(double seconds);
  void handle_input();
  void draw_panels();
  bool species_panel();
  bool wind_panel();
  bool solver_panel();
  void save_window_png(const std::string& path);

  ViewerArgs a_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<Scene> scene_;
  std::vector<PresetInfo> presets_;
  int preset_index_ = -1;
  std::string error_;
  bool pending_rebuild_ = false;

  render::DrawOptions draw_;
  Orbit orbit_;
  float time_scale_ = 1.0f;
  bool paused_ = false, step_once_ = false, show_ui_ = true, screenshot_requested_ = false;
  History wind_hist_, tip_hist_;
  size_t tip_segment_ = 0;
  double sim_ms_ = 0.0, draw_ms_ = 0.0;
  double last_x_ = 0.0, last_y_ = 0.0;
  int beaufort_ = 3;
  std::vector<bool> key_down_ = std::vector<bool>(GLFW_KEY_LAST + 1, false);
};

}  // namespace treesway::app::viewer_detail

#endif
