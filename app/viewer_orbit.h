// The viewer's orbit camera: yaw, pitch and distance about a target point, +z up.
#pragma once

#ifdef TREESWAY_HAVE_RENDER

#include <algorithm>
#include <cmath>

#include "treesway/render/renderer.h"

namespace treesway::app::viewer_detail {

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

}  // namespace treesway::app::viewer_detail

#endif
