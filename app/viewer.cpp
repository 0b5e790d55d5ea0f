#include "viewer.h"

#ifdef TREESWAY_HAVE_RENDER

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "imgui_impl_glfw.h"
#include "imgui_impl_opengl3.h"

#include <algorithm>
#include <set>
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
#include "treesway/tree/tree_params.h"
#include "treesway/wind/wind_params.h"

namespace treesway::app {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::string g_glfw_error;
void on_glfw_error(int code, const char* text) { g_glfw_error = std::to_string(code) + ": " + (text ? text : "?"); }

const char* kNoDisplay =
    "the viewer needs a display and none is available (%s). To render without a display use "
    "'treesway render', e.g. treesway render --preset spruce -o sway.mp4 (or -o still.png)";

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

// Orbit camera: yaw/pitch/distance about a target (+z up).
struct Orbit {
  float yaw = -90.0f, pitch = 10.0f, distance = 20.0f, fov = 40.0f;
  Vec3 target{0.0f, 0.0f, 5.0f};
  void from(const render::Camera& c) {
    const Vec3 d = c.eye - c.target;
    distance = std::max(glm::length(d), 0.1f);
    yaw = glm::degrees(std::atan2(d.y, d.x));
    pitch = glm::degrees(std::asin(std::clamp(d.z / distance, -1.0f, 1.0f)));
    target = c.target;
    fov = c.fov_deg;
  }
  render::Camera camera() const {
    render::Camera c;
    const float y = glm::radians(yaw), p = glm::radians(std::clamp(pitch, -89.0f, 89.0f));
    c.target = target;
    c.eye = target + distance * Vec3(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p));
    c.fov_deg = fov;
    c.near_m = std::clamp(0.002f * distance, 0.01f, 1.0f);
    c.far_m = std::max(3000.0f, 50.0f * distance);
    return c;
  }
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

void Viewer::reset_camera(const std::string& preset) {
  render::CameraParams p = a_.look.camera;
  p.preset = preset;
  orbit_.from(render::make_camera(p, renderer_->bounds(), 0.0,
                                  static_cast<float>(renderer_->width()) / static_cast<float>(renderer_->height())));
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

void Viewer::handle_input() {
  ImGuiIO& io = ImGui::GetIO();
  double x = 0, y = 0;
  glfwGetCursorPos(window_, &x, &y);
  const float dx = static_cast<float>(x - last_x_), dy = static_cast<float>(y - last_y_);
  last_x_ = x;
  last_y_ = y;
  if (!io.WantCaptureMouse) {
    if (glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
      orbit_.yaw -= 0.3f * dx;
      orbit_.pitch = std::clamp(orbit_.pitch + 0.3f * dy, -89.0f, 89.0f);
    }
    if (glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
        glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
      const render::Camera c = orbit_.camera();
      const Vec3 fwd = glm::normalize(c.target - c.eye);
      const Vec3 right = glm::normalize(glm::cross(fwd, kUp));
      const Vec3 up = glm::cross(right, fwd);
      const float k = 0.0015f * orbit_.distance;
      orbit_.target += (-dx * right + dy * up) * k;
    }
    if (io.MouseWheel != 0.0f) orbit_.distance = std::clamp(orbit_.distance * std::pow(0.9f, io.MouseWheel), 0.2f, 5000.0f);
  }
  if (io.WantCaptureKeyboard) return;
  // Dear ImGui 1.86 names only a few keys, so keys are read from GLFW with edge detection.
  auto pressed = [&](int key) {
    const bool down = glfwGetKey(window_, key) == GLFW_PRESS;
    const bool was = key_down_[static_cast<size_t>(key)];
    key_down_[static_cast<size_t>(key)] = down;
    return down && !was;
  };
  if (pressed(GLFW_KEY_SPACE)) paused_ = !paused_;
  if (pressed(GLFW_KEY_N)) step_once_ = true;
  if (pressed(GLFW_KEY_R)) reset_camera(a_.look.camera.preset);
  if (pressed(GLFW_KEY_W)) draw_.wireframe = !draw_.wireframe;
  if (pressed(GLFW_KEY_K)) draw_.skeleton = !draw_.skeleton;
  if (pressed(GLFW_KEY_L)) draw_.leaves = !draw_.leaves;
  if (pressed(GLFW_KEY_H)) show_ui_ = !show_ui_;
  const bool f12 = pressed(GLFW_KEY_F12), p = pressed(GLFW_KEY_P);
  if (f12 || p) screenshot_requested_ = true;
  if (pressed(GLFW_KEY_ESCAPE)) glfwSetWindowShouldClose(window_, GLFW_TRUE);
  const auto& names = render::camera_preset_names();
  for (int i = 0; i < static_cast<int>(names.size()) && i < 9; ++i)
    if (pressed(GLFW_KEY_1 + i)) reset_camera(names[static_cast<size_t>(i)]);
}

bool slider_double(const char* label, double& v, double lo, double hi, const char* fmt = "%.3g", bool log = false) {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, fmt, log ? ImGuiSliderFlags_Logarithmic : 0);
}

bool Viewer::species_panel() {
  bool changed = false;
  if (presets_.empty()) presets_ = list_presets();
  TreeParams& p = a_.desc.trees[0].params;
  const std::string current = a_.desc.trees[0].species;
  if (ImGui::BeginCombo("species", current.c_str())) {
    for (int i = 0; i < static_cast<int>(presets_.size()); ++i) {
      const auto& info = presets_[static_cast<size_t>(i)];
      if (ImGui::Selectable(info.name.c_str(), info.name == current)) {
        // A new species for every tree of the scene.
        const TreeParams np = load_preset(info.name);
        for (auto& t : a_.desc.trees) {
          t.species = info.name;
          t.params = np;
        }
        preset_index_ = i;
        changed = true;
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", info.description.c_str());
    }
    ImGui::EndCombo();
  }
  int seed = static_cast<int>(a_.desc.trees[0].seed);
  if (ImGui::InputInt("seed", &seed) && seed >= 0) {
    for (size_t i = 0; i < a_.desc.trees.size(); ++i) a_.desc.trees[i].seed = static_cast<uint64_t>(seed) + i;
    changed = true;
  }
  bool edited = false;
  edited |= ImGui::SliderInt("IFS depth", &p.ifs.depth, 0, 6);
  edited |= ImGui::SliderFloat("trunk length (m)", &p.ifs.trunk.length, 0.5f, 40.0f);
  edited |= ImGui::SliderFloat("trunk radius (m)", &p.ifs.trunk.radius, 0.01f, 1.0f);
  edited |= ImGui::SliderFloat("apex angle (deg)", &p.ifs.apex.angle_deg, 0.0f, 80.0f);
  edited |= ImGui::SliderFloat("apex length scale", &p.ifs.apex.length_scale, 0.1f, 0.95f);
  for (size_t g = 0; g < p.ifs.maps.size() && g < 4; ++g) {
    auto& m = p.ifs.maps[g];
    ImGui::PushID(static_cast<int>(g));
    ImGui::Text("map group '%s'", m.name.c_str());
    edited |= ImGui::SliderInt("nodes", &m.nodes, 0, 20);
    edited |= ImGui::SliderInt("per node", &m.per_node, 1, 6);
    ImGui::PopID();
  }
  edited |= ImGui::SliderFloat("leaf density (/m)", &p.leaves.density, 0.0f, 200.0f);
  edited |= ImGui::SliderFloat("leaf size (m)", &p.leaves.size, 0.005f, 0.5f);
  edited |= ImGui::ColorEdit3("leaf colour", &p.leaves.color.x);
  edited |= ImGui::ColorEdit3("bark colour", &p.bark_color.x);
  if (edited) {
    for (auto& t : a_.desc.trees)
      if (t.species == current) t.params = p;
    changed = true;
  }
  return changed;
}

bool Viewer::wind_panel() {
  WindParams& w = a_.desc.wind;
  bool changed = false;
  if (ImGui::SliderInt("Beaufort", &beaufort_, 0, 12)) {
    apply_beaufort(w, beaufort_);
    changed = true;
  }
  ImGui::SameLine();
  ImGui::TextDisabled("(%d now)", beaufort_force(w.mean_speed));
  int mode = w.mode == WindMode::Paper ? 1 : 0;
  if (ImGui::Combo("mode", &mode, "field u(x,t)\0paper v(t)\0")) {
    w.mode = mode == 1 ? WindMode::Paper : WindMode::Field;
    changed = true;
  }
  int wind_seed = static_cast<int>(a_.desc.wind_seed);
  if (ImGui::InputInt("wind seed", &wind_seed) && wind_seed >= 0) {
    a_.desc.wind_seed = static_cast<uint64_t>(wind_seed);
    changed = true;
  }
  changed |= slider_double("mean speed (m/s)", w.mean_speed, 0.0, 60.0);
  changed |= slider_double("direction (deg)", w.direction_deg, -180.0, 180.0, "%.0f");
  changed |= ImGui::SliderInt("octaves", &w.octaves, 1, 12);
  changed |= slider_double("lacunarity", w.lacunarity, 1.5, 4.0);
  int spectrum = w.spectrum == WindSpectrum::Custom ? 1 : 0;
  if (ImGui::Combo("spectrum", &spectrum, "Kolmogorov\0custom persistence\0")) {
    w.spectrum = spectrum == 1 ? WindSpectrum::Custom : WindSpectrum::Kolmogorov;
    changed = true;
  }
  // Only the custom spectrum reads persistence (Kolmogorov fixes it from lacunarity).
  ImGui::BeginDisabled(w.spectrum != WindSpectrum::Custom);
  changed |= slider_double("persistence", w.persistence, 0.01, 1.0);
  ImGui::EndDisabled();
  if (w.spectrum != WindSpectrum::Custom) {
    ImGui::SameLine();
    ImGui::TextDisabled("(%.3f)", w.effective_persistence());
  }
  changed |= slider_double("loop period (s, 0 off)", w.loop_period, 0.0, 600.0);
  if (ImGui::TreeNode("paper v(t)")) {
    changed |= slider_double("A amplitude (m/s)", w.paper_amplitude, 0.0, 30.0);
    changed |= slider_double("omega (rad/s)", w.paper_omega, 0.0, 10.0, "%.4f", true);
    changed |= slider_double("alpha phase (rad)", w.paper_phase, -6.2832, 6.2832);
    changed |= slider_double("s noise scale (m/s)", w.paper_noise_scale, 0.0, 30.0);
    changed |= slider_double("noise frequency (Hz)", w.paper_noise_frequency, 0.01, 10.0, "%.3g", true);
    int noise = w.paper_noise == PaperNoise::Value ? 1 : 0;
    if (ImGui::Combo("noise", &noise, "gradient (Perlin)\0value [0,1]\0")) {
      w.paper_noise = noise == 1 ? PaperNoise::Value : PaperNoise::Gradient;
      changed = true;
    }
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("turbulence and profile")) {
    changed |= slider_double("intensity", w.turbulence_intensity, 0.0, 1.0);
    changed |= slider_double("lateral ratio", w.lateral_ratio, 0.0, 2.0);
    changed |= slider_double("vertical ratio", w.vertical_ratio, 0.0, 2.0);
    changed |= slider_double("gust length (m)", w.gust_length, 0.1, 1000.0, "%.3g", true);
    int profile = w.profile == WindProfile::Uniform ? 1 : 0;
    if (ImGui::Combo("profile", &profile, "log\0uniform\0")) {
      w.profile = profile == 1 ? WindProfile::Uniform : WindProfile::Log;
      changed = true;
    }
    changed |= slider_double("roughness z0 (m)", w.roughness_length, 0.0001, 2.0, "%.4g", true);
    changed |= slider_double("reference height (m)", w.reference_height, 1.0, 200.0);
    changed |= slider_double("wander (deg rms)", w.wander_deg, 0.0, 180.0);
    changed |= slider_double("wander period (s)", w.wander_period, 1.0, 3600.0, "%.3g", true);
    ImGui::TreePop();
  }
  if (ImGui::TreeNode("gusts")) {
    changed |= slider_double("interval (s)", w.gust_interval, 1.0, 600.0, "%.3g", true);
    changed |= slider_double("probability", w.gust_probability, 0.0, 1.0);
    changed |= slider_double("strength (x mean)", w.gust_strength, 0.0, 5.0);
    changed |= slider_double("rise (s)", w.gust_rise, 0.0, 60.0);
    changed |= slider_double("hold (s)", w.gust_hold, 0.0, 60.0);
    changed |= slider_double("fall (s)", w.gust_fall, 0.0, 60.0);
    ImGui::TreePop();
  }
  return changed;
}

bool Viewer::solver_panel() {
  int solver = a_.desc.sim.solver == SolverKind::Paper ? 1 : 0;
  bool changed = false;
  if (ImGui::Combo("solver", &solver, "beam (physical)\0paper (as published)\0")) {
    a_.desc.sim.solver = solver == 1 ? SolverKind::Paper : SolverKind::Beam;
    changed = true;
  }
  changed |= ImGui::Checkbox("leaf flutter", &a_.desc.sim.leaf_dynamics);
  ImGui::SameLine();
  ImGui::TextDisabled("(kernels: %s)", sway_kernel_isa(a_.desc.sim.kernels));
  return changed;
}

void Viewer::draw_panels() {
  // The panel: 28 % of the window wide (290 .. 420 px), never taller than the window
  // (it scrolls), sections folded but the first, so the scene stays in view.
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const float panel_w = std::clamp(0.28f * display.x, 290.0f, 420.0f);
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(panel_w, std::min(display.y - 16.0f, 520.0f)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(220.0f, 120.0f), ImVec2(std::max(220.0f, 0.6f * display.x), std::max(120.0f, display.y - 16.0f)));
  ImGui::Begin("treesway");
  ImGui::PushItemWidth(ImGui::GetWindowWidth() * 0.45f);  // the rest for the labels
  bool changed = false;
  if (ImGui::CollapsingHeader("Species", ImGuiTreeNodeFlags_DefaultOpen)) changed |= species_panel();
  if (ImGui::CollapsingHeader("Wind")) changed |= wind_panel();
  if (ImGui::CollapsingHeader("Solver and time")) {
    changed |= solver_panel();
    ImGui::SliderFloat("time scale", &time_scale_, 0.0f, 4.0f);
    ImGui::Checkbox("pause (Space)", &paused_);
    ImGui::SameLine();
    if (ImGui::Button("step (N)")) step_once_ = true;
    ImGui::SameLine();
    if (ImGui::Button("restart")) rebuild();
    ImGui::Text("t = %.2f s", scene_ ? scene_->time() : 0.0);
  }
  if (ImGui::CollapsingHeader("View")) {
    ImGui::Checkbox("bark", &draw_.bark);
    ImGui::SameLine();
    ImGui::Checkbox("leaves (L)", &draw_.leaves);
    ImGui::SameLine();
    ImGui::Checkbox("shadows", &draw_.shadows);
    ImGui::Checkbox("wireframe (W)", &draw_.wireframe);
    ImGui::SameLine();
    ImGui::Checkbox("skeleton (K)", &draw_.skeleton);
    const char* levels[] = {"levels by size", "all full", "all lod1", "all lod2", "all impostor"};
    int pin = draw_.lod.pin + 1;
    if (ImGui::Combo("detail", &pin, levels, 5)) draw_.lod.pin = pin - 1;
    ImGui::Checkbox("frustum culling", &draw_.lod.cull);
    ImGui::SliderFloat("sun elevation", &renderer_->lighting().sun_elevation_deg, 5.0f, 90.0f);
    ImGui::SliderFloat("sun azimuth", &renderer_->lighting().sun_azimuth_deg, -180.0f, 360.0f);
    ImGui::SliderFloat("field of view", &orbit_.fov, 10.0f, 100.0f);
    const auto& names = render::camera_preset_names();
    for (size_t i = 0; i < names.size(); ++i) {
      if (i) ImGui::SameLine();
      if (ImGui::SmallButton(names[i].c_str())) reset_camera(names[i]);
    }
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.3f, 1.0f), "not applied: %s", error_.c_str());
  ImGui::PopItemWidth();
  ImGui::End();
  if (changed) pending_rebuild_ = true;

  ImGuiIO& io = ImGui::GetIO();
  const float live_w = std::clamp(0.3f * io.DisplaySize.x, 260.0f, 400.0f);
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - live_w - 8.0f, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(live_w, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("live");
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%.2f m/s", wind_hist_.latest());
  ImGui::PlotLines("wind speed", wind_hist_.values.data(), static_cast<int>(wind_hist_.values.size()),
                   static_cast<int>(wind_hist_.next), overlay, 0.0f, FLT_MAX, ImVec2(0, 60));
  std::snprintf(overlay, sizeof overlay, "%.3f m", tip_hist_.latest());
  ImGui::PlotLines("top displacement", tip_hist_.values.data(), static_cast<int>(tip_hist_.values.size()),
                   static_cast<int>(tip_hist_.next), overlay, 0.0f, FLT_MAX, ImVec2(0, 60));
  const auto& s = renderer_->stats();
  ImGui::Text("fps %.1f   sim %.2f ms   draw %.2f ms", io.Framerate, sim_ms_, draw_ms_);
  // Species as the scene names them; the renderer's count is of distinct geometries
  // (species x seed), e.g. 3 spruce variants and 3 pines are 2 species, 6 tree shapes.
  std::set<std::string> species;
  for (const auto& t : a_.desc.trees) species.insert(t.species);
  ImGui::Text("trees %zu  species %zu  (%zu shapes)", s.trees, species.size(), s.species);
  ImGui::Text("segments %zu  leaves %zu", s.segments, s.leaves);
  ImGui::Text("triangles %zu  draw calls %zu", s.triangles, s.draw_calls);
  ImGui::Text("in view %zu: full %zu  lod1 %zu  lod2 %zu  impostor %zu", s.visible, s.per_level[0], s.per_level[1], s.per_level[2],
              s.per_level[3]);
  if (scene_) {
    const auto sway = scene_->sway_lod_counts();
    ImGui::Text("sway: full %zu  branches %zu  trunk %zu  (%zu segments stepped)", sway[0], sway[1], sway[2],
                scene_->last_step_segments());
  }
  ImGui::TextDisabled("%s", render::Renderer::gl_description().c_str());
  ImGui::End();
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

}  // namespace

void run_viewer(ViewerArgs args) {
  Viewer v(std::move(args));
  v.run();
}

}  // namespace treesway::app

#endif
