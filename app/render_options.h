// Options shared by `treesway render` and `treesway view`: camera, image quality, leaf
// texture (wind overrides: common.h). Only built with the renderer (TREESWAY_HAVE_RENDER).
#pragma once

#ifdef TREESWAY_HAVE_RENDER

#include <CLI/CLI.hpp>

#include <limits>
#include <string>

#include "common.h"
#include "treesway/core/limits.h"
#include "treesway/render/camera.h"
#include "treesway/render/renderer.h"
#include "treesway/wind/wind_params.h"

namespace treesway::app {

/// --camera, --camera-distance, --camera-height, --camera-yaw, --camera-target-height, --fov,
/// --orbit-period; --msaa, --shadow-map, --leaf-texture, --sun-elevation, --sun-azimuth;
/// --lod, --lod-scale, --lod-fade, --no-cull, --impostor-size, --impostor-views.
struct LookOptions {
  render::CameraParams camera;
  int msaa = 4;
  int shadow_map = 2048;
  std::string leaf_texture;
  float sun_elevation = std::numeric_limits<float>::quiet_NaN();
  float sun_azimuth = std::numeric_limits<float>::quiet_NaN();
  std::string lod = "auto";  ///< auto (by projected size), full, lod1, lod2, impostor
  float lod_scale = 1.0f;    ///< multiplies the projected heights at which trees change level
  float lod_fade = 0.2f;
  bool no_cull = false;
  int impostor_size = 256, impostor_views = 8;
  void add(CLI::App* cmd);
  /// Culling and levels of detail from --lod, --lod-scale, --lod-fade, --no-cull (InputError naming the flag).
  render::LodOptions lod_options() const;
  /// Validates everything and loads the leaf texture (InputError naming the flag).
  render::RendererOptions renderer_options(int width, int height) const;
  void apply(render::Lighting& lighting) const;
};

/// Parses "WxH" (e.g. 1280x720); each side 16 .. limits.max_image_side, else InputError.
void parse_size(const std::string& text, const Limits& limits, int& width, int& height, const std::string& flag = "--size");

}  // namespace treesway::app

#endif
