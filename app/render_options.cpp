#include "render_options.h"

#ifdef TREESWAY_HAVE_RENDER

#include <cmath>
#include <cstdio>

#include "treesway/core/error.h"
#include "treesway/core/image.h"

namespace treesway::app {

void LookOptions::add(CLI::App* cmd) {
  std::string presets;
  for (const auto& n : render::camera_preset_names()) presets += (presets.empty() ? "" : ", ") + n;
  cmd->add_option("--camera", camera.preset, "Camera preset: " + presets)->capture_default_str();
  cmd->add_option("--camera-distance", camera.distance_m, "Distance from the camera to its target, m (default: frames the scene)");
  cmd->add_option("--camera-height", camera.height_m, "Eye height above the ground, m (default: per preset)");
  cmd->add_option("--camera-yaw", camera.yaw_deg, "Azimuth of the eye, degrees counter-clockwise from +x (front: -90)");
  cmd->add_option("--camera-target-height", camera.target_height_m, "Height of the point looked at, m");
  cmd->add_option("--fov", camera.fov_deg, "Vertical field of view, degrees, 5..120")->capture_default_str();
  cmd->add_option("--orbit-period", camera.orbit_period_s, "Seconds per turn of the 'orbit' camera")->capture_default_str();
  cmd->add_option("--msaa", msaa, "Multisample antialiasing samples: 1 (off), 2, 4, 8")->capture_default_str();
  cmd->add_option("--shadow-map", shadow_map, "Shadow map size in pixels, 0 (no shadows) or 256..8192")->capture_default_str();
  cmd->add_option("--leaf-texture", leaf_texture, "Leaf texture: a PNG whose alpha is the leaf's outline (default: procedural)");
  cmd->add_option("--sun-elevation", sun_elevation, "Sun height above the horizon, degrees, 5..90 (default 50)");
  cmd->add_option("--sun-azimuth", sun_azimuth, "Sun direction, degrees counter-clockwise from +x (default 225)");
  cmd->add_option("--lod", lod, "Level of detail: auto (by each tree's projected height), full, lod1, lod2, impostor (every tree)")
      ->capture_default_str();
  cmd->add_option("--lod-scale", lod_scale,
                  "Multiplies the projected heights at which trees change level (2: coarser levels twice as early), 0.05..20")
      ->capture_default_str();
  cmd->add_option("--lod-fade", lod_fade, "Cross-fade band between levels: factor either side of a threshold, 0 (hard) .. 1")
      ->capture_default_str();
  cmd->add_flag("--no-cull", no_cull, "Draw every tree, also those outside the view (for comparisons)");
  cmd->add_option("--impostor-size", impostor_size, "Impostor atlas: pixels of a view's height, 32..2048")->capture_default_str();
  cmd->add_option("--impostor-views", impostor_views, "Impostor atlas: views around each species, 4..16")->capture_default_str();
}

render::RendererOptions LookOptions::renderer_options(int width, int height) const {
  render::validate(camera);
  if (msaa != 1 && msaa != 2 && msaa != 4 && msaa != 8)
    throw InputError(SourceLocation{"", 0, "--msaa"}, std::to_string(msaa) + " samples; allowed: 1, 2, 4, 8");
  if (shadow_map != 0) require_range(shadow_map, 256, 8192, "shadow map size", {"", 0, "--shadow-map"}, "pixels");
  if (!std::isnan(sun_elevation)) require_range(sun_elevation, 5.0, 90.0, "sun elevation", {"", 0, "--sun-elevation"}, "degrees");
  if (!std::isnan(sun_azimuth)) require_range(sun_azimuth, -3600.0, 3600.0, "sun azimuth", {"", 0, "--sun-azimuth"}, "degrees");
  render::RendererOptions o;
  o.width = width;
  o.height = height;
  o.msaa_samples = msaa;
  o.shadow_map_size = shadow_map;
  if (!leaf_texture.empty()) o.leaf_texture = load_image_rgba(leaf_texture, "--leaf-texture");
  require_range(impostor_size, 32, 2048, "impostor size", {"", 0, "--impostor-size"}, "pixels");
  require_range(impostor_views, 4, 16, "impostor views", {"", 0, "--impostor-views"}, "views");
  o.impostor_size = impostor_size;
  o.impostor_views = impostor_views;
  (void)lod_options();  // validated with the rest, before any work
  return o;
}

render::LodOptions LookOptions::lod_options() const {
  render::LodOptions l;
  const char* names[] = {"full", "lod1", "lod2", "impostor"};
  if (lod != "auto") {
    l.pin = -1;
    for (int i = 0; i < 4; ++i)
      if (lod == names[i]) l.pin = i;
    if (l.pin < 0) throw InputError(SourceLocation{"", 0, "--lod"}, "'" + lod + "'; allowed: auto, full, lod1, lod2, impostor");
  }
  require_range(lod_scale, 0.05, 20.0, "level-of-detail scale", {"", 0, "--lod-scale"}, "");
  require_range(lod_fade, 0.0, 1.0, "level-of-detail fade band", {"", 0, "--lod-fade"}, "");
  l.lod1_px *= lod_scale;
  l.lod2_px *= lod_scale;
  l.impostor_px *= lod_scale;
  l.fade = lod_fade;
  l.cull = !no_cull;
  return l;
}

void LookOptions::apply(render::Lighting& lighting) const {
  if (!std::isnan(sun_elevation)) lighting.sun_elevation_deg = sun_elevation;
  if (!std::isnan(sun_azimuth)) lighting.sun_azimuth_deg = sun_azimuth;
}

void parse_size(const std::string& text, const Limits& limits, int& width, int& height, const std::string& flag) {
  long w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%ld%c%ld%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    throw InputError(SourceLocation{"", 0, flag}, "'" + text + "' is not a size; write WIDTHxHEIGHT, e.g. 1280x720");
  const auto max_side = static_cast<long>(limits.max_image_side);
  if (w < 16 || h < 16 || w > max_side || h > max_side)
    throw InputError(SourceLocation{"", 0, flag}, text + ": each side must be 16.." + std::to_string(max_side) +
                                                      " pixels (raise the limit with --max-image-side)");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
}

}  // namespace treesway::app

#endif
