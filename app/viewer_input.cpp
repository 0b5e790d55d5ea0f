// The viewer's mouse and keyboard: orbit, pan and zoom the camera, camera presets, and the
// key bindings (Space, N, R, W, K, L, H, F12/P, Esc, 1-9).
#include "viewer_impl.h"

#ifdef TREESWAY_HAVE_RENDER

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace treesway::app::viewer_detail {

void Viewer::reset_camera(const std::string& preset) {
  render::CameraParams p = a_.look.camera;
  p.preset = preset;
  orbit_.from(render::make_camera(p, renderer_->bounds(), 0.0,
                                  static_cast<float>(renderer_->width()) / static_cast<float>(renderer_->height())));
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

}  // namespace treesway::app::viewer_detail

#endif
