// The viewer's window and main loop: opens the GLFW window and the Dear ImGui context, builds
// the scene, and each frame steps the simulation, draws the scene and the panels, and saves
// screenshots.
#include "viewer.h"

#ifdef TREESWAY_HAVE_RENDER

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "imgui_impl_glfw.h"
#include "imgui_impl_opengl3.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "progress.h"
#include "treesway/core/error.h"
#include "treesway/core/image.h"
#include "treesway/render/renderer.h"
#include "treesway/render/scene_view.h"
#include "treesway/sim/measure.h"
#include "viewer_impl.h"

namespace treesway::app {
namespace viewer_detail {
namespace {

std::string g_glfw_error;
void on_glfw_error(int code, const char* text) { g_glfw_error = std::to_string(code) + ": " + (text ? text : "?"); }

const char* kNoDisplay =
    "the viewer needs a display and none is available (%s). To render without a display use "
    "'treesway render', e.g. treesway render --preset spruce -o sway.mp4 (or -o still.png)";

}  // namespace

void Viewer::rebuild() {
  try {
    auto scene = std::make_unique<Scene>(a_.desc, a_.limits);
    scene_ = std::move(scene);
    render::add_scene(*renderer_, *scene_);
    // The plotted point: the first tree's top, as `treesway simulate` reports it.
    tip_segment_ = top_segment(scene_->tree(0).skeleton);
    error_.clear();
  } catch (const std::exception& e) {
    error_ = e.what();  // keep the old scene; show why the new one was refused
  }
}

void Viewer::step_simulation(double seconds) {
  if (seconds <= 0.0 || !scene_) return;
  const double cap = std::min(max_dt(a_.desc.sim), 1.0 / 60.0);
  const int n = std::max(1, static_cast<int>(std::ceil(seconds / cap - 1e-9)));
  const auto t0 = Clock::now();
  scene_->set_viewpoint(orbit_.camera().eye);  // sway LOD: far trees step their trunk only
  for (int i = 0; i < n; ++i) scene_->step(seconds / n, a_.threads);
  sim_ms_ = ms_since(t0);
}

void Viewer::save_window_png(const std::string& path) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  Image img(w, h, 3);
  std::vector<uint8_t> raw(img.pixels.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, raw.data());
  const size_t row = static_cast<size_t>(w) * 3;
  for (int y = 0; y < h; ++y) std::copy_n(&raw[static_cast<size_t>(h - 1 - y) * row], row, img.at(0, y));
  write_png(path, img);
  if (!a_.quiet) std::printf("screenshot: %s\n", path.c_str());
  std::fflush(stdout);
}

void Viewer::run() {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland)) {
    char msg[512];
    std::snprintf(msg, sizeof msg, kNoDisplay, "$DISPLAY and $WAYLAND_DISPLAY are not set");
    throw RuntimeError(msg);
  }
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    char msg[768];
    std::snprintf(msg, sizeof msg, kNoDisplay, ("GLFW: " + g_glfw_error).c_str());
    throw RuntimeError(msg);
  }
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(a_.width, a_.height, "treesway", nullptr, nullptr);
  if (!window_) {
    char msg[768];
    std::snprintf(msg, sizeof msg, kNoDisplay, ("no OpenGL 3.3 core window: " + g_glfw_error).c_str());
    throw RuntimeError(msg);
  }
  glfwMakeContextCurrent(window_);
  const bool scripted = !a_.screenshot.empty();
  glfwSwapInterval(scripted ? 0 : 1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini litter in the user's directory
  ImGui::StyleColorsDark();
  {
    // A slider prints its value over its grab: a slim, translucent grab keeps it readable.
    ImGuiStyle& style = ImGui::GetStyle();
    style.GrabMinSize = 6.0f;
    style.Colors[ImGuiCol_SliderGrab].w = 0.45f;
    style.Colors[ImGuiCol_SliderGrabActive].w = 0.65f;
  }
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  struct ImGuiGuard {
    ~ImGuiGuard() {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  } imgui_guard;

  int fbw = 0, fbh = 0;
  glfwGetFramebufferSize(window_, &fbw, &fbh);
  renderer_ = std::make_unique<render::Renderer>(a_.look.renderer_options(std::max(fbw, 16), std::max(fbh, 16)));
  a_.look.apply(renderer_->lighting());
  draw_.lod = a_.look.lod_options();
  rebuild();
  if (!scene_) throw InputError(error_);
  beaufort_ = beaufort_force(a_.desc.wind.mean_speed);
  reset_camera(a_.look.camera.preset);
  glfwGetCursorPos(window_, &last_x_, &last_y_);

  auto last = Clock::now();
  for (int frame = 1; !glfwWindowShouldClose(window_) && !interrupted(); ++frame) {  // Ctrl-C closes too
    glfwPollEvents();
    const auto now = Clock::now();
    const double real_dt = std::min(std::chrono::duration<double>(now - last).count(), 0.1);
    last = now;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handle_input();

    if (pending_rebuild_ && !ImGui::IsAnyItemActive()) {  // rebuild when a slider is let go
      pending_rebuild_ = false;
      rebuild();
    }
    // Scripted runs step a fixed 1/60 s per frame, so their screenshot repeats.
    const double sim_dt = scripted ? 1.0 / 60.0 : real_dt * time_scale_;
    if (!paused_) step_simulation(sim_dt);
    else if (step_once_) step_simulation(1.0 / 60.0);
    step_once_ = false;

    const Vec3 rest_tip = scene_->tree(0).skeleton.tip(tip_segment_);
    tip_hist_.push(glm::length(tip_displacement(scene_->tree(0).skeleton, scene_->pose(0), tip_segment_)));
    const Vec3 probe = Vec3(scene_->instance_matrix(0) * Vec4(0.0f, 0.0f, 0.7f * rest_tip.z, 1.0f));
    wind_hist_.push(glm::length(scene_->wind().velocity(probe, scene_->time())));

    glfwGetFramebufferSize(window_, &fbw, &fbh);
    if (fbw > 0 && fbh > 0) {
      const auto t0 = Clock::now();
      renderer_->resize(fbw, fbh);
      render::update_poses(*renderer_, *scene_);
      renderer_->render(orbit_.camera(), draw_);
      renderer_->blit_to(0, fbw, fbh);
      glFinish();  // so "draw ms" is the GPU's time too, not only the submission
      draw_ms_ = ms_since(t0);
    }
    glViewport(0, 0, fbw, fbh);
    if (show_ui_) draw_panels();
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

    if (screenshot_requested_) {
      screenshot_requested_ = false;
      int n = 1;
      std::string path;
      do {
        char name[64];
        std::snprintf(name, sizeof name, "treesway-%03d.png", n++);
        path = name;
      } while (std::filesystem::exists(path) && n < 100000);
      save_window_png(path);
    }
    if (scripted && frame >= a_.frames) {
      save_window_png(a_.screenshot);
      break;
    }
    glfwSwapBuffers(window_);
  }
  renderer_.reset();
  glfwDestroyWindow(window_);
}

}  // namespace viewer_detail

void run_viewer(ViewerArgs args) {
  viewer_detail::Viewer v(std::move(args));
  v.run();
}

}  // namespace treesway::app

#endif
