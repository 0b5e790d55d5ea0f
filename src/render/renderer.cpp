// The renderer's set-up, trees, poses and read-back (treesway/render/renderer.h); the rest of
// Renderer is in the files src/render/renderer_impl.h lists.
#include "treesway/render/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "render/renderer_impl.h"
#include "render/shaders.h"
#include "treesway/core/error.h"

namespace treesway::render {

SpeciesLook species_look(const TreeParams& params) {
  SpeciesLook look;
  look.leaf_color = params.leaves.color;
  look.bark_color = params.bark_color;
  look.leaf_shape = resolve_leaf_shape(params.leaves.shape, params.name, params.leaves.crossed);
  look.bark = resolve_bark_pattern(params.bark, params.name);
  look.season = params.leaves.season;
  look.leaf_aspect = params.leaves.aspect;
  look.crossed_leaves = params.leaves.crossed;
  return look;
}

Vec3 Lighting::sun_direction() const {
  const float az = glm::radians(sun_azimuth_deg), el = glm::radians(std::clamp(sun_elevation_deg, 1.0f, 90.0f));
  return Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

namespace {

Bounds transform_bounds(const Bounds& b, const Mat4& m) {
  Bounds out{Vec3(1e30f), Vec3(-1e30f)};
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? b.hi.x : b.lo.x, (i & 2) ? b.hi.y : b.lo.y, (i & 4) ? b.hi.z : b.lo.z);
    const Vec3 w = Vec3(m * Vec4(c, 1.0f));
    out.lo = glm::min(out.lo, w);
    out.hi = glm::max(out.hi, w);
  }
  return out;
}

}  // namespace

Renderer::Renderer(const RendererOptions& options) : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.options = options;
  if (m.options.leaf_texture && m.options.leaf_texture->channels != 4)
    throw InputError("leaf texture: RGBA pixels expected (load it with load_image_rgba)");
  require_range(options.width, 1, 16384, "image width", {}, "pixels");
  require_range(options.height, 1, 16384, "image height", {}, "pixels");
  if (epoxy_gl_version() < 33)
    throw RuntimeError("the renderer needs OpenGL 3.3 core; this context offers " +
                       std::to_string(epoxy_gl_version() / 10) + "." + std::to_string(epoxy_gl_version() % 10));
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  m.samples = std::clamp(options.msaa_samples, 1, std::max(1, static_cast<int>(max_samples)));

  m.bark = ShaderProgram(glsl::kBarkVertex, std::string(glsl::kBakeTargets) + glsl::kBarkFragment, "bark");
  m.leaf = ShaderProgram(glsl::kLeafVertex, std::string(glsl::kBakeTargets) + glsl::kAlphaTest + glsl::kLeafFragment, "leaf");
  m.bark_depth = ShaderProgram(glsl::kBarkVertex, glsl::kDepthFragment, "bark depth");
  m.leaf_depth = ShaderProgram(glsl::kLeafVertex, glsl::kLeafDepthFragment, "leaf depth");
  m.ground = ShaderProgram(glsl::kGroundVertex, glsl::kGroundFragment, "ground");
  m.sky = ShaderProgram(glsl::kSkyVertex, glsl::kSkyFragment, "sky");
  m.lines = ShaderProgram(glsl::kLineVertex, glsl::kLineFragment, "lines");
  m.impostor = ShaderProgram(glsl::kImpostorVertex, std::string(glsl::kImpostorSample) + glsl::kAlphaTest + glsl::kImpostorFragment, "impostor");
  m.impostor_depth = ShaderProgram(glsl::kImpostorVertex, std::string(glsl::kImpostorSample) + glsl::kImpostorDepthFragment, "impostor depth");
  require_range(options.impostor_views, 4, 16, "impostor views", {}, "views");
  require_range(options.impostor_size, 32, 2048, "impostor size", {}, "pixels");

  require_range(options.texture_size, 16, 4096, "texture size", {}, "pixels");
  if (m.options.leaf_texture) m.user_leaf_tex = upload_texture(*m.options.leaf_texture, false, true);
  Image flat(2, 2, 4);
  for (size_t i = 0; i < flat.pixels.size(); i += 4) flat.pixels[i] = flat.pixels[i + 1] = 128, flat.pixels[i + 2] = flat.pixels[i + 3] = 255;
  m.flat_normal_tex = upload_texture(flat, true);
  m.frames_tb.create();
  m.flutter_tb.create();
  m.targets = FrameTargets(options.width, options.height, m.samples);
  if (options.shadow_map_size > 0) m.shadow = ShadowTarget(std::clamp(options.shadow_map_size, 64, 8192));
  m.empty_vao = gl::VertexArray::generate();
  m.ground_vao = gl::VertexArray::generate();
  m.ground_vbo = gl::Buffer::generate();
  m.update_ground();
  check_gl("renderer set-up");
}

// Every GL name is held by a gl:: handle: dropping the state deletes them all.
Renderer::~Renderer() = default;

void Renderer::resize(int width, int height) {
  require_range(width, 1, 16384, "image width", {}, "pixels");
  require_range(height, 1, 16384, "image height", {}, "pixels");
  if (width == impl_->options.width && height == impl_->options.height) return;
  impl_->options.width = width;
  impl_->options.height = height;
  impl_->targets = FrameTargets{};  // the old targets go before the new ones are made
  impl_->targets = FrameTargets(width, height, impl_->samples);
}

int Renderer::width() const { return impl_->options.width; }
int Renderer::height() const { return impl_->options.height; }
Lighting& Renderer::lighting() { return impl_->lighting; }
const Lighting& Renderer::lighting() const { return impl_->lighting; }
const RenderStats& Renderer::stats() const { return impl_->stats; }
size_t Renderer::tree_count() const { return impl_->trees.size(); }
size_t Renderer::species_count() const { return impl_->species.size(); }

// World bounding sphere and height of a tree from its species' rest box and its matrix.
void Renderer::Impl::place_tree(TreeInstance& t) {
  const Bounds& b = species[t.species].rest_bounds;
  const Bounds w = transform_bounds(b, t.matrix);
  const float h = w.hi.z - w.lo.z;
  t.height = h;
  t.center = Vec3(t.matrix * Vec4(b.center(), 1.0f));
  const float scale = std::max({glm::length(Vec3(t.matrix[0])), glm::length(Vec3(t.matrix[1])), glm::length(Vec3(t.matrix[2]))});
  // Sway moves the crown sideways by up to a tenth of the height (as bounds() allows).
  t.radius = b.radius() * scale + 0.1f * h;
  rest_bounds.lo = glm::min(rest_bounds.lo, w.lo);
  rest_bounds.hi = glm::max(rest_bounds.hi, w.hi);
}

size_t Renderer::add_tree(size_t species, const Mat4& instance_matrix) {
  auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  TreeInstance t;
  t.species = species;
  t.matrix = instance_matrix;
  m.place_tree(t);
  m.trees.push_back(std::move(t));
  m.species[species].trees.push_back(m.trees.size() - 1);
  m.update_ground();
  return m.trees.size() - 1;
}

void Renderer::clear() {
  auto& m = *impl_;
  // Dropping a species deletes its GL objects (gl:: handles).
  m.species.clear();
  m.trees.clear();
  m.draws.clear();
  m.pose_source = nullptr;
  m.rest_bounds = Bounds{Vec3(1e30f), Vec3(-1e30f)};
}

const Pose* Renderer::Impl::pose_of(size_t tree, bool trunk_only) const {
  const TreeInstance& t = trees[tree];
  if (t.pose) return t.pose.get();
  if (!pose_source) return nullptr;
  const Pose* p = pose_source(tree, trunk_only);
  if (p) {
    const size_t n = species[t.species].segment_count;
    TREESWAY_CHECK(p->rotation.size() == n && p->base.size() == n,
                   "pose of tree " + std::to_string(tree) + " has " + std::to_string(p->rotation.size()) + " segments, the tree " +
                       std::to_string(n));
  }
  return p;
}

void Renderer::set_pose(size_t tree, const Pose& pose) {
  auto& m = *impl_;
  TREESWAY_CHECK(tree < m.trees.size(), "tree " + std::to_string(tree));
  const auto& sp = m.species[m.trees[tree].species];
  TREESWAY_CHECK(pose.rotation.size() == sp.segment_count && pose.base.size() == sp.segment_count,
                 "pose has " + std::to_string(pose.rotation.size()) + " segments, the tree " + std::to_string(sp.segment_count));
  m.trees[tree].pose = std::make_unique<Pose>(pose);
}

void Renderer::set_pose_source(PoseSource source) { impl_->pose_source = std::move(source); }

void Renderer::set_instance_matrix(size_t tree, const Mat4& instance_matrix) {
  auto& m = *impl_;
  TREESWAY_CHECK(tree < m.trees.size(), "tree " + std::to_string(tree));
  m.trees[tree].matrix = instance_matrix;
  m.rest_bounds = Bounds{Vec3(1e30f), Vec3(-1e30f)};
  for (auto& t : m.trees) m.place_tree(t);
  m.update_ground();
}

Bounds Renderer::bounds() const {
  const auto& m = *impl_;
  if (m.trees.empty()) return Bounds{Vec3(-1.0f, -1.0f, 0.0f), Vec3(1.0f, 1.0f, 2.0f)};
  Bounds out = m.rest_bounds;
  // Swaying trees leave their rest box: widen it sideways by a tenth of the height.
  const float sway = 0.1f * (out.hi.z - out.lo.z);
  out.lo -= Vec3(sway, sway, 0.0f);
  out.hi += Vec3(sway, sway, 0.0f);
  return out;
}

float Renderer::Impl::fog_distance() const {
  float fog = std::max(lighting.fog_distance_m, 1.0f);
  if (!trees.empty() && lighting.fog_extent_scale > 0.0f) {
    const Vec3 e = rest_bounds.extent();
    fog = std::max(fog, lighting.fog_extent_scale * std::hypot(e.x, e.y));
  }
  return fog;
}

float Renderer::fog_distance() const { return impl_->fog_distance(); }

void Renderer::Impl::update_ground() {
  const Bounds b = trees.empty() ? Bounds{Vec3(0.0f), Vec3(0.0f)} : rest_bounds;
  // Far enough that distance fog has turned it into the horizon colour before its edge (the
  // haze grows with the scene: fog_distance).
  const float half = std::max({2000.0f, 4.0f * b.radius(), 3.0f * fog_distance()});
  if (half == ground_half) return;
  ground_half = half;
  const Vec3 c(b.center().x, b.center().y, 0.0f);
  const Vec3 quad[6] = {c + Vec3(-half, -half, 0), c + Vec3(half, -half, 0), c + Vec3(half, half, 0),
                        c + Vec3(-half, -half, 0), c + Vec3(half, half, 0),  c + Vec3(-half, half, 0)};
  glBindVertexArray(ground_vao.get());
  glBindBuffer(GL_ARRAY_BUFFER, ground_vbo.get());
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vec3), nullptr);
  glBindVertexArray(0);
}

const char* detail_level_name(DetailLevel level) {
  switch (level) {
    case DetailLevel::full: return "full";
    case DetailLevel::lod1: return "lod1";
    case DetailLevel::lod2: return "lod2";
    case DetailLevel::impostor: return "impostor";
  }
  return "?";
}

Image Renderer::read_pixels() const { return read_pixels_channels(3); }
Image Renderer::read_pixels_rgba() const { return read_pixels_channels(4); }

Image Renderer::read_pixels_channels(int channels) const {
  const auto& m = *impl_;
  Image img(m.options.width, m.options.height, channels);
  std::vector<uint8_t> raw(img.pixels.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.targets.resolve_fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, m.options.width, m.options.height, channels == 4 ? GL_RGBA : GL_RGB, GL_UNSIGNED_BYTE, raw.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  check_gl("read_pixels");
  const size_t row = static_cast<size_t>(m.options.width) * static_cast<size_t>(channels);
  for (int y = 0; y < m.options.height; ++y)
    std::memcpy(img.at(0, y), &raw[static_cast<size_t>(m.options.height - 1 - y) * row], row);
  return img;
}

void Renderer::blit_to(unsigned fbo, int w, int h) const {
  const auto& m = *impl_;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.targets.resolve_fbo.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
  glBlitFramebuffer(0, 0, m.options.width, m.options.height, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
}

void Renderer::finish() const { glFinish(); }

std::string Renderer::gl_description() {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string("OpenGL ") + (version ? version : "?") + " on " + (renderer ? renderer : "?");
}

}  // namespace treesway::render
