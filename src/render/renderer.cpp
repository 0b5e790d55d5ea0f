#include "treesway/render/renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <map>
#include <unordered_map>
#include <vector>

#include "render/shaders.h"
#include "treesway/core/error.h"
#include "treesway/core/rng.h"
#include "treesway/render/textures.h"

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

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", e);
    throw RuntimeError(std::string("OpenGL error ") + buf + " in " + where);
  }
}

GLuint compile(GLenum type, const std::string& src, const char* name) {
  const GLuint s = glCreateShader(type);
  const char* p = src.c_str();
  glShaderSource(s, 1, &p, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw RuntimeError(std::string("shader ") + name + " does not compile: " + log);
  }
  return s;
}

// A linked program with its uniform locations looked up once by name.
class Program {
 public:
  Program() = default;
  Program(const std::string& vs, const std::string& fs, const char* name) {
    const std::string head = "#version 330 core\n";
    const GLuint v = compile(GL_VERTEX_SHADER, head + glsl::kFrames + glsl::kLighting + vs, name);
    const GLuint f = compile(GL_FRAGMENT_SHADER, head + glsl::kLighting + fs, name);
    id_ = glCreateProgram();
    glAttachShader(id_, v);
    glAttachShader(id_, f);
    glLinkProgram(id_);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096];
      glGetProgramInfoLog(id_, sizeof log, nullptr, log);
      throw RuntimeError(std::string("shader program ") + name + " does not link: " + log);
    }
  }
  ~Program() {
    if (id_) glDeleteProgram(id_);
  }
  Program(Program&& o) noexcept : id_(o.id_), loc_(std::move(o.loc_)) { o.id_ = 0; }
  Program& operator=(Program&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(loc_, o.loc_);
    return *this;
  }
  void use() const { glUseProgram(id_); }
  GLint loc(const char* name) {
    auto it = loc_.find(name);
    if (it != loc_.end()) return it->second;
    const GLint l = glGetUniformLocation(id_, name);
    loc_.emplace(name, l);
    return l;
  }
  void set(const char* n, int v) { glUniform1i(loc(n), v); }
  void set(const char* n, float v) { glUniform1f(loc(n), v); }
  void set(const char* n, Vec2 v) { glUniform2f(loc(n), v.x, v.y); }
  void set(const char* n, Vec3 v) { glUniform3f(loc(n), v.x, v.y, v.z); }
  void set(const char* n, const Mat4& m) { glUniformMatrix4fv(loc(n), 1, GL_FALSE, &m[0][0]); }

 private:
  GLuint id_ = 0;
  std::unordered_map<std::string, GLint> loc_;
};

// A growable GL buffer viewed as an RGBA32F texture buffer.
struct TextureBuffer {
  GLuint buffer = 0, texture = 0;
  size_t capacity = 0;  // bytes
  void create() {
    glGenBuffers(1, &buffer);
    glGenTextures(1, &texture);
  }
  void destroy() {
    if (texture) glDeleteTextures(1, &texture);
    if (buffer) glDeleteBuffers(1, &buffer);
    texture = buffer = 0;
  }
  void upload(const std::vector<Vec4>& data) {
    const size_t bytes = std::max<size_t>(data.size(), 1) * sizeof(Vec4);
    glBindBuffer(GL_TEXTURE_BUFFER, buffer);
    if (bytes > capacity) {
      capacity = bytes;
      glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_DYNAMIC_DRAW);
      glBindTexture(GL_TEXTURE_BUFFER, texture);
      glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, buffer);
    } else {
      // Orphan the old storage so the driver need not wait for frames still reading it.
      glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(capacity), nullptr, GL_DYNAMIC_DRAW);
    }
    if (!data.empty())
      glBufferSubData(GL_TEXTURE_BUFFER, 0, static_cast<GLsizeiptr>(data.size() * sizeof(Vec4)), data.data());
  }
};

// The GL textures of one species look (several species may share them).
struct LookTextures {
  GLuint bark = 0, bark_normal = 0, bark_base = 0, bark_base_normal = 0;
  GLuint leaf = 0, leaf_normal = 0;
  Vec3 leaf_mean{1.0f};
};

struct Species {
  Tree tree;
  GLuint bark_vao = 0, bark_vbo = 0, bark_parent_vbo = 0, bark_ebo = 0, bark_sky_vbo = 0;
  GLsizei bark_index_count = 0;
  GLuint leaf_vao = 0, leaf_vbo = 0, leaf_ebo = 0;
  GLsizei leaf_index_count = 0;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint instance_vbo = 0;  // per tree: ivec2(frame offset, flutter offset)
  TextureBuffer leaf_data;
  size_t segment_count = 0, leaf_count = 0;
  std::vector<size_t> trees;  // ids of its trees
  Bounds rest_bounds;
  bool instances_dirty = true;
  size_t textures = 0;         // index into Impl::looks
  Vec3 leaf_scale{1.0f};       // leaf colour per unit of the per-leaf colour (1 / texture mean)
  float base_height = 0.0f;    // birch: height of the fissured base (m); 0 = none
};

struct TreeInstance {
  size_t species = 0;
  Mat4 matrix{1.0f};
  size_t frame_offset = 0;    // in segments
  size_t flutter_offset = 0;  // in leaves
};

void attrib_mesh_vertex(GLuint vbo) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  const auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, uv)));
  glEnableVertexAttribArray(3);
  glVertexAttribIPointer(3, 1, GL_UNSIGNED_INT, stride, reinterpret_cast<void*>(offsetof(MeshVertex, segment)));
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, weight)));
}

void attrib_instance(GLuint vbo, GLuint divisor) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glEnableVertexAttribArray(6);
  glVertexAttribIPointer(6, 1, GL_INT, 2 * sizeof(int32_t), nullptr);
  glVertexAttribDivisor(6, divisor);
  glEnableVertexAttribArray(7);
  glVertexAttribIPointer(7, 1, GL_INT, 2 * sizeof(int32_t), reinterpret_cast<void*>(sizeof(int32_t)));
  glVertexAttribDivisor(7, divisor);
}

// Share of texels whose alpha, scaled by `scale`, reaches the cut-off 0.5.
double alpha_coverage(const std::vector<uint8_t>& px, double scale) {
  size_t n = 0, total = px.size() / 4;
  for (size_t i = 3; i < px.size(); i += 4) n += static_cast<double>(px[i]) * scale >= 127.5;
  return total ? static_cast<double>(n) / static_cast<double>(total) : 0.0;
}

// Uploads an image with its mipmaps. With `cutout` (alpha-tested leaves) the mipmaps are made
// on the CPU with their alpha rescaled so that each level covers as much as the full image
// (Castano 2010, "Computing Alpha Mipmaps"): box-filtered alpha of thin needles and serrate
// margins would otherwise fall below the cut-off, and distant leaves would vanish.
GLuint upload_texture(const Image& img, bool repeat, bool cutout = false) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  // Our images run top to bottom; GL's v = 0 is the first row uploaded, so flip while
  // uploading: v = 0 is then the image's bottom row (the leaf's stalk).
  TREESWAY_CHECK(img.channels == 3 || img.channels == 4, "texture channels " + std::to_string(img.channels));
  std::vector<uint8_t> flipped(img.pixels.size());
  const size_t row = static_cast<size_t>(img.width) * static_cast<size_t>(img.channels);
  for (int y = 0; y < img.height; ++y)
    std::memcpy(&flipped[static_cast<size_t>(y) * row], img.at(0, img.height - 1 - y), row);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const GLint internal = img.channels == 4 ? GL_RGBA8 : GL_RGB8;
  const GLenum format = img.channels == 4 ? GL_RGBA : GL_RGB;
  glTexImage2D(GL_TEXTURE_2D, 0, internal, img.width, img.height, 0, format, GL_UNSIGNED_BYTE, flipped.data());
  if (cutout && img.channels == 4) {
    const double want = alpha_coverage(flipped, 1.0);
    std::vector<uint8_t> level = flipped;
    int w = img.width, h = img.height;
    for (int l = 1; w > 1 || h > 1; ++l) {
      const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
      std::vector<uint8_t> next(static_cast<size_t>(nw) * nh * 4);
      for (int y = 0; y < nh; ++y)
        for (int x = 0; x < nw; ++x)
          for (int c = 0; c < 4; ++c) {
            int sum = 0;
            for (int k = 0; k < 4; ++k) {
              const int sx = std::min(w - 1, 2 * x + (k & 1)), sy = std::min(h - 1, 2 * y + (k >> 1));
              sum += level[(static_cast<size_t>(sy) * w + sx) * 4 + c];
            }
            next[(static_cast<size_t>(y) * nw + x) * 4 + c] = static_cast<uint8_t>((sum + 2) / 4);
          }
      // The alpha scale that restores the coverage, by bisection (coverage grows with it).
      double lo = 1.0, hi = 8.0;
      if (alpha_coverage(next, 1.0) < want) {
        for (int it = 0; it < 12; ++it) {
          const double mid = 0.5 * (lo + hi);
          (alpha_coverage(next, mid) < want ? lo : hi) = mid;
        }
        for (size_t i = 3; i < next.size(); i += 4) next[i] = static_cast<uint8_t>(std::min(255.0, next[i] * hi + 0.5));
      }
      glTexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, nw, nh, 0, GL_RGBA, GL_UNSIGNED_BYTE, next.data());
      level.swap(next);
      w = nw;
      h = nh;
    }
  } else {
    glGenerateMipmap(GL_TEXTURE_2D);
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  return t;
}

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

struct Renderer::Impl {
  RendererOptions options;
  int samples = 1;
  Lighting lighting;
  RenderStats stats;

  Program bark, leaf, bark_depth, leaf_depth, ground, sky, lines;
  std::vector<LookTextures> looks;
  std::map<std::string, size_t> look_of;  // texture key -> index into looks
  GLuint user_leaf_tex = 0, flat_normal_tex = 0;
  size_t look_textures(const SpeciesLook& look);
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  GLuint ground_vao = 0, ground_vbo = 0, empty_vao = 0;
  float ground_half = 0.0f;

  std::vector<Species> species;
  std::vector<TreeInstance> trees;
  std::vector<Vec4> frames;   // 3 per segment of every tree
  std::vector<Vec4> flutter;  // 1 per leaf of every tree
  bool any_flutter = false;
  TextureBuffer frames_tb, flutter_tb;
  bool frames_dirty = true, flutter_dirty = true;

  void create_targets();
  void destroy_targets();
  void write_skin(size_t tree_id, const Pose* pose);
  void update_ground();
  void draw_trees(Program& bark_prog, Program& leaf_prog, const Mat4& view_proj, const Mat4& light_vp, bool color,
                  const DrawOptions& draw);
  void bind_common(Program& p, const Mat4& view_proj, const Mat4& light_vp, const Vec3& eye, bool shadows);
};

// The textures of a look, generated (io/textures.h) and uploaded once per distinct look.
size_t Renderer::Impl::look_textures(const SpeciesLook& look) {
  const uint64_t seed = options.texture_seed;
  char key[160];
  std::snprintf(key, sizeof key, "%d %d %.4f %.4f %.4f %.4f", static_cast<int>(look.leaf_shape), static_cast<int>(look.bark),
                static_cast<double>(look.leaf_aspect), static_cast<double>(look.bark_color.x), static_cast<double>(look.bark_color.y),
                static_cast<double>(look.bark_color.z));
  auto it = look_of.find(key);
  if (it != look_of.end()) return it->second;
  LookTextures t;
  const int size = options.texture_size;
  const BarkTextures bark = make_bark_textures(look.bark, look.bark_color, size, seed);
  t.bark = upload_texture(bark.albedo, true);
  t.bark_normal = upload_texture(bark.normal, true);
  if (!bark.base_albedo.empty()) {
    t.bark_base = upload_texture(bark.base_albedo, true);
    t.bark_base_normal = upload_texture(bark.base_normal, true);
  }
  if (!options.leaf_texture) {
    const LeafTextures leaf = make_leaf_textures(look.leaf_shape, std::clamp(look.leaf_aspect, 0.01f, 4.0f), size, seed);
    t.leaf = upload_texture(leaf.albedo, false, true);
    t.leaf_normal = upload_texture(leaf.normal, false);
    t.leaf_mean = leaf.mean;
  }
  looks.push_back(t);
  look_of.emplace(key, looks.size() - 1);
  return looks.size() - 1;
}

void Renderer::Impl::create_targets() {
  const int w = options.width, h = options.height;
  glGenFramebuffers(1, &msaa_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
  glGenRenderbuffers(1, &msaa_color);
  glBindRenderbuffer(GL_RENDERBUFFER, msaa_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
  glGenRenderbuffers(1, &msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH_COMPONENT24, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError("OpenGL: the " + std::to_string(w) + "x" + std::to_string(h) + " multisampled framebuffer is incomplete");

  glGenFramebuffers(1, &resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
  glGenTextures(1, &resolve_color);
  glBindTexture(GL_TEXTURE_2D, resolve_color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, resolve_color, 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError("OpenGL: the resolve framebuffer is incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("framebuffer creation");
}

void Renderer::Impl::destroy_targets() {
  if (msaa_fbo) glDeleteFramebuffers(1, &msaa_fbo);
  if (msaa_color) glDeleteRenderbuffers(1, &msaa_color);
  if (msaa_depth) glDeleteRenderbuffers(1, &msaa_depth);
  if (resolve_fbo) glDeleteFramebuffers(1, &resolve_fbo);
  if (resolve_color) glDeleteTextures(1, &resolve_color);
  msaa_fbo = msaa_color = msaa_depth = resolve_fbo = resolve_color = 0;
}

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

  m.bark = Program(glsl::kBarkVertex, glsl::kBarkFragment, "bark");
  m.leaf = Program(glsl::kLeafVertex, glsl::kLeafFragment, "leaf");
  m.bark_depth = Program(glsl::kBarkVertex, glsl::kDepthFragment, "bark depth");
  m.leaf_depth = Program(glsl::kLeafVertex, glsl::kLeafDepthFragment, "leaf depth");
  m.ground = Program(glsl::kGroundVertex, glsl::kGroundFragment, "ground");
  m.sky = Program(glsl::kSkyVertex, glsl::kSkyFragment, "sky");
  m.lines = Program(glsl::kLineVertex, glsl::kLineFragment, "lines");

  require_range(options.texture_size, 16, 4096, "texture size", {}, "pixels");
  if (m.options.leaf_texture) m.user_leaf_tex = upload_texture(*m.options.leaf_texture, false, true);
  Image flat(2, 2, 4);
  for (size_t i = 0; i < flat.pixels.size(); i += 4) flat.pixels[i] = flat.pixels[i + 1] = 128, flat.pixels[i + 2] = flat.pixels[i + 3] = 255;
  m.flat_normal_tex = upload_texture(flat, true);
  m.frames_tb.create();
  m.flutter_tb.create();
  m.create_targets();

  if (options.shadow_map_size > 0) {
    const int s = std::clamp(options.shadow_map_size, 64, 8192);
    glGenTextures(1, &m.shadow_tex);
    glBindTexture(GL_TEXTURE_2D, m.shadow_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, s, s, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &m.shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m.shadow_tex, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw RuntimeError("OpenGL: the shadow-map framebuffer is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  glGenVertexArrays(1, &m.empty_vao);
  glGenVertexArrays(1, &m.ground_vao);
  glGenBuffers(1, &m.ground_vbo);
  m.update_ground();
  check_gl("renderer set-up");
}

Renderer::~Renderer() {
  auto& m = *impl_;
  clear();
  m.destroy_targets();
  m.frames_tb.destroy();
  m.flutter_tb.destroy();
  if (m.shadow_fbo) glDeleteFramebuffers(1, &m.shadow_fbo);
  if (m.shadow_tex) glDeleteTextures(1, &m.shadow_tex);
  for (const LookTextures& t : m.looks) {
    const GLuint ids[] = {t.bark, t.bark_normal, t.bark_base, t.bark_base_normal, t.leaf, t.leaf_normal};
    for (GLuint id : ids)
      if (id) glDeleteTextures(1, &id);
  }
  if (m.user_leaf_tex) glDeleteTextures(1, &m.user_leaf_tex);
  glDeleteTextures(1, &m.flat_normal_tex);
  glDeleteVertexArrays(1, &m.empty_vao);
  glDeleteVertexArrays(1, &m.ground_vao);
  glDeleteBuffers(1, &m.ground_vbo);
}

void Renderer::resize(int width, int height) {
  require_range(width, 1, 16384, "image width", {}, "pixels");
  require_range(height, 1, 16384, "image height", {}, "pixels");
  if (width == impl_->options.width && height == impl_->options.height) return;
  impl_->options.width = width;
  impl_->options.height = height;
  impl_->destroy_targets();
  impl_->create_targets();
}

int Renderer::width() const { return impl_->options.width; }
int Renderer::height() const { return impl_->options.height; }
Lighting& Renderer::lighting() { return impl_->lighting; }
const Lighting& Renderer::lighting() const { return impl_->lighting; }
const RenderStats& Renderer::stats() const { return impl_->stats; }
size_t Renderer::tree_count() const { return impl_->trees.size(); }
size_t Renderer::species_count() const { return impl_->species.size(); }

size_t Renderer::add_species(const Tree& tree, const Mesh& bark, const Mesh& leaf_model, const SpeciesLook& look) {
  auto& m = *impl_;
  const auto& sk = tree.skeleton;
  for (const auto& v : bark.vertices)
    TREESWAY_CHECK(v.segment < sk.size(), "bark vertex segment " + std::to_string(v.segment) + " of " + std::to_string(sk.size()));
  for (int32_t s : tree.leaves.segment)
    TREESWAY_CHECK(s >= 0 && static_cast<size_t>(s) < sk.size(), "leaf segment " + std::to_string(s));
  Species sp;
  sp.tree = tree;
  sp.segment_count = sk.size();
  sp.leaf_count = tree.leaves.count();
  sp.textures = m.look_textures(look);
  // A user's leaf texture keeps its colours: the per-leaf colours then vary it relatively.
  sp.leaf_scale = m.options.leaf_texture ? 1.0f / glm::max(look.leaf_color, Vec3(0.02f))
                                         : 1.0f / glm::max(m.looks[sp.textures].leaf_mean, Vec3(0.05f));
  // The light inside the crown, from the rest geometry (tree/appearance.h).
  const CrownLight crown(tree, look.leaf_aspect, leaf_card_fill(look.leaf_shape), look.crossed_leaves);
  if (look.bark == BarkPattern::birch) {
    float top = 0.0f;
    for (size_t i = 0; i < sk.size(); ++i) top = std::max(top, sk.tip(i).z);
    sp.base_height = bark_base_height_m(top);
  }

  // Rest bounds: segment ends and leaf stalks, widened by the largest leaf.
  Bounds b{Vec3(1e30f), Vec3(-1e30f)};
  float max_leaf = 0.0f;
  for (size_t i = 0; i < sk.size(); ++i) {
    b.lo = glm::min(b.lo, glm::min(sk.base[i], sk.tip(i)) - Vec3(sk.radius_base[i]));
    b.hi = glm::max(b.hi, glm::max(sk.base[i], sk.tip(i)) + Vec3(sk.radius_base[i]));
  }
  for (float s : tree.leaves.size) max_leaf = std::max(max_leaf, s);
  if (sk.size() == 0) b = Bounds{Vec3(0.0f), Vec3(0.0f)};
  b.lo -= Vec3(max_leaf);
  b.hi += Vec3(max_leaf);
  sp.rest_bounds = b;

  glGenBuffers(1, &sp.instance_vbo);
  // Bark: the mesh as is, plus each vertex's parent segment for the two-matrix blend.
  glGenVertexArrays(1, &sp.bark_vao);
  glBindVertexArray(sp.bark_vao);
  glGenBuffers(1, &sp.bark_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, sp.bark_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bark.vertices.size() * sizeof(MeshVertex)), bark.vertices.data(),
               GL_STATIC_DRAW);
  attrib_mesh_vertex(sp.bark_vbo);
  std::vector<int32_t> parents(bark.vertices.size());
  for (size_t i = 0; i < parents.size(); ++i) parents[i] = sk.parent[bark.vertices[i].segment];
  glGenBuffers(1, &sp.bark_parent_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, sp.bark_parent_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(parents.size() * sizeof(int32_t)), parents.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(5);
  glVertexAttribIPointer(5, 1, GL_INT, sizeof(int32_t), nullptr);
  std::vector<float> sky(bark.vertices.size());
  for (size_t i = 0; i < sky.size(); ++i) sky[i] = crown.visibility(bark.vertices[i].position);
  glGenBuffers(1, &sp.bark_sky_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, sp.bark_sky_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sky.size() * sizeof(float)), sky.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(8);
  glVertexAttribPointer(8, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
  attrib_instance(sp.instance_vbo, 1);
  glGenBuffers(1, &sp.bark_ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, sp.bark_ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(bark.indices.size() * sizeof(uint32_t)), bark.indices.data(),
               GL_STATIC_DRAW);
  sp.bark_index_count = static_cast<GLsizei>(bark.indices.size());

  // Leaves: one model, instanced over (tree, leaf); the tree attributes advance every
  // leaf_count instances (the divisor), the leaf index is gl_InstanceID % leaf_count.
  if (sp.leaf_count > 0) {
    glGenVertexArrays(1, &sp.leaf_vao);
    glBindVertexArray(sp.leaf_vao);
    glGenBuffers(1, &sp.leaf_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, sp.leaf_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.vertices.size() * sizeof(MeshVertex)),
                 leaf_model.vertices.data(), GL_STATIC_DRAW);
    attrib_mesh_vertex(sp.leaf_vbo);
    attrib_instance(sp.instance_vbo, static_cast<GLuint>(sp.leaf_count));
    glGenBuffers(1, &sp.leaf_ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, sp.leaf_ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.indices.size() * sizeof(uint32_t)),
                 leaf_model.indices.data(), GL_STATIC_DRAW);
    sp.leaf_index_count = static_cast<GLsizei>(leaf_model.indices.size());
    // Rest frame of each leaf in the tree's frame: T(rest base) R(rest rot) T(position) R(rotation).
    const std::vector<float> leaf_sky = crown.leaf_visibility(tree, look.leaf_aspect);
    const std::vector<Vec3> leaf_color = leaf_colors(tree, leaf_sky, look.leaf_color, look.leaf_shape, look.season);
    std::vector<Vec4> data(sp.leaf_count * 5);
    for (size_t i = 0; i < sp.leaf_count; ++i) {
      const auto s = static_cast<size_t>(tree.leaves.segment[i]);
      const Mat4 rest = glm::translate(Mat4(1.0f), sk.base[s]) * glm::mat4_cast(sk.rotation[s]) *
                        glm::translate(Mat4(1.0f), tree.leaves.position[i]) * glm::mat4_cast(tree.leaves.rotation[i]);
      const Mat4 t = glm::transpose(rest);
      data[5 * i] = t[0];
      data[5 * i + 1] = t[1];
      data[5 * i + 2] = t[2];
      data[5 * i + 3] = Vec4(tree.leaves.size[i], leaf_sky[i], static_cast<float>(s), tree.leaves.phase[i]);
      data[5 * i + 4] = Vec4(leaf_color[i], 0.0f);
    }
    sp.leaf_data.create();
    sp.leaf_data.upload(data);
  }

  // Skeleton view: one line per segment, base to tip, skinned rigidly by its segment.
  glGenVertexArrays(1, &sp.line_vao);
  glBindVertexArray(sp.line_vao);
  std::vector<MeshVertex> lines(2 * sk.size());
  for (size_t i = 0; i < sk.size(); ++i) {
    lines[2 * i] = MeshVertex{sk.base[i], kUp, Vec2(0.0f), static_cast<uint32_t>(i), 1.0f};
    lines[2 * i + 1] = MeshVertex{sk.tip(i), kUp, Vec2(0.0f), static_cast<uint32_t>(i), 1.0f};
  }
  glGenBuffers(1, &sp.line_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, sp.line_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(lines.size() * sizeof(MeshVertex)), lines.data(), GL_STATIC_DRAW);
  attrib_mesh_vertex(sp.line_vbo);
  attrib_instance(sp.instance_vbo, 1);
  glBindVertexArray(0);
  check_gl("species upload");
  m.species.push_back(std::move(sp));
  return m.species.size() - 1;
}

size_t Renderer::add_tree(size_t species, const Mat4& instance_matrix) {
  auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  TreeInstance t;
  t.species = species;
  t.matrix = instance_matrix;
  t.frame_offset = m.frames.size() / 3;
  t.flutter_offset = m.flutter.size();
  auto& sp = m.species[species];
  m.frames.resize(m.frames.size() + 3 * sp.segment_count);
  m.flutter.resize(m.flutter.size() + sp.leaf_count, Vec4(0.0f, 0.0f, 0.0f, 1.0f));
  m.trees.push_back(t);
  sp.trees.push_back(m.trees.size() - 1);
  sp.instances_dirty = true;
  m.write_skin(m.trees.size() - 1, nullptr);
  m.update_ground();
  return m.trees.size() - 1;
}

void Renderer::clear() {
  auto& m = *impl_;
  for (auto& sp : m.species) {
    GLuint vaos[] = {sp.bark_vao, sp.leaf_vao, sp.line_vao};
    glDeleteVertexArrays(3, vaos);
    GLuint bufs[] = {sp.bark_vbo, sp.bark_parent_vbo, sp.bark_ebo, sp.bark_sky_vbo, sp.leaf_vbo, sp.leaf_ebo, sp.line_vbo, sp.instance_vbo};
    glDeleteBuffers(8, bufs);
    sp.leaf_data.destroy();
  }
  m.species.clear();
  m.trees.clear();
  m.frames.clear();
  m.flutter.clear();
  m.any_flutter = false;
  m.frames_dirty = m.flutter_dirty = true;
}

// Tree i's skinning matrices: instance * segment_skin_matrix (sim/pose.h), stored as the three
// rows of the 3x4 affine part. With no pose, the rest pose (skin = identity).
void Renderer::Impl::write_skin(size_t tree_id, const Pose* pose) {
  const TreeInstance& t = trees[tree_id];
  const Species& sp = species[t.species];
  const Skeleton& sk = sp.tree.skeleton;
  Vec4* out = &frames[3 * t.frame_offset];
  for (size_t i = 0; i < sp.segment_count; ++i) {
    Mat4 skin = t.matrix;
    if (pose) {
      // T(pose.base) R(pose.rot) R(rest.rot)^-1 T(-rest.base), with the rotations composed
      // as one quaternion first (cheaper than the three matrix products).
      const Quat q = pose->rotation[i] * glm::conjugate(sk.rotation[i]);
      Mat4 r = glm::mat4_cast(q);
      const Vec3 tr = pose->base[i] - Vec3(r * Vec4(sk.base[i], 0.0f));
      r[3] = Vec4(tr, 1.0f);
      skin = t.matrix * r;
    }
    const Mat4 tt = glm::transpose(skin);
    out[3 * i] = tt[0];
    out[3 * i + 1] = tt[1];
    out[3 * i + 2] = tt[2];
  }
  frames_dirty = true;
}

void Renderer::set_pose(size_t tree, const Pose& pose) {
  auto& m = *impl_;
  TREESWAY_CHECK(tree < m.trees.size(), "tree " + std::to_string(tree));
  const auto& sp = m.species[m.trees[tree].species];
  TREESWAY_CHECK(pose.rotation.size() == sp.segment_count && pose.base.size() == sp.segment_count,
                 "pose has " + std::to_string(pose.rotation.size()) + " segments, the tree " + std::to_string(sp.segment_count));
  m.write_skin(tree, &pose);
  if (pose.leaf_rotation.size() == sp.leaf_count && sp.leaf_count > 0) {
    Vec4* f = &m.flutter[m.trees[tree].flutter_offset];
    for (size_t i = 0; i < sp.leaf_count; ++i) {
      const Quat& q = pose.leaf_rotation[i];
      f[i] = Vec4(q.x, q.y, q.z, q.w);
    }
    m.any_flutter = true;
    m.flutter_dirty = true;
  }
}

void Renderer::set_instance_matrix(size_t tree, const Mat4& instance_matrix) {
  auto& m = *impl_;
  TREESWAY_CHECK(tree < m.trees.size(), "tree " + std::to_string(tree));
  m.trees[tree].matrix = instance_matrix;
  m.write_skin(tree, nullptr);
  m.update_ground();
}

Bounds Renderer::bounds() const {
  const auto& m = *impl_;
  Bounds out{Vec3(1e30f), Vec3(-1e30f)};
  for (const auto& t : m.trees) {
    const Bounds b = transform_bounds(m.species[t.species].rest_bounds, t.matrix);
    out.lo = glm::min(out.lo, b.lo);
    out.hi = glm::max(out.hi, b.hi);
  }
  if (m.trees.empty()) return Bounds{Vec3(-1.0f, -1.0f, 0.0f), Vec3(1.0f, 1.0f, 2.0f)};
  // Swaying trees leave their rest box: widen it sideways by a tenth of the height.
  const float sway = 0.1f * (out.hi.z - out.lo.z);
  out.lo -= Vec3(sway, sway, 0.0f);
  out.hi += Vec3(sway, sway, 0.0f);
  return out;
}

void Renderer::Impl::update_ground() {
  Bounds b{Vec3(0.0f), Vec3(0.0f)};
  if (!trees.empty()) {
    b = Bounds{Vec3(1e30f), Vec3(-1e30f)};
    for (const auto& t : trees) {
      const Bounds tb = transform_bounds(species[t.species].rest_bounds, t.matrix);
      b.lo = glm::min(b.lo, tb.lo);
      b.hi = glm::max(b.hi, tb.hi);
    }
  }
  // Far enough that distance fog has turned it into the horizon colour before its edge.
  const float half = std::max(2000.0f, 4.0f * b.radius());
  if (half == ground_half) return;
  ground_half = half;
  const Vec3 c(b.center().x, b.center().y, 0.0f);
  const Vec3 quad[6] = {c + Vec3(-half, -half, 0), c + Vec3(half, -half, 0), c + Vec3(half, half, 0),
                        c + Vec3(-half, -half, 0), c + Vec3(half, half, 0),  c + Vec3(-half, half, 0)};
  glBindVertexArray(ground_vao);
  glBindBuffer(GL_ARRAY_BUFFER, ground_vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vec3), nullptr);
  glBindVertexArray(0);
}

void Renderer::Impl::bind_common(Program& p, const Mat4& view_proj, const Mat4& light_vp, const Vec3& eye, bool shadows) {
  p.use();
  p.set("u_view_proj", view_proj);
  p.set("u_light_view_proj", light_vp);
  p.set("u_frames", 1);
  p.set("u_leaves", 2);
  p.set("u_flutter", 3);
  p.set("u_shadow", 4);
  p.set("u_bark", 0);
  p.set("u_leaf", 0);
  p.set("u_bark_normal", 5);
  p.set("u_leaf_normal", 5);
  p.set("u_bark_base", 6);
  p.set("u_bark_base_normal", 7);
  p.set("u_specular", lighting.specular);
  p.set("u_use_shadow", shadows ? 1 : 0);
  const float s = static_cast<float>(std::max(options.shadow_map_size, 1));
  p.set("u_shadow_texel", Vec2(1.0f / s));
  p.set("u_sun_dir", lighting.sun_direction());
  p.set("u_sun_color", lighting.sun_color * lighting.sun_intensity);
  p.set("u_sky_zenith", lighting.sky_zenith);
  p.set("u_sky_horizon", lighting.sky_horizon);
  p.set("u_ground_color", lighting.ground_color);
  p.set("u_ambient", lighting.ambient);
  p.set("u_eye", eye);
  p.set("u_fog_distance", std::max(lighting.fog_distance_m, 1.0f));
  p.set("u_translucency", lighting.translucency);
  p.set("u_bump", lighting.bump_m);
}

void Renderer::Impl::draw_trees(Program& bark_prog, Program& leaf_prog, const Mat4& view_proj, const Mat4& light_vp,
                                bool color, const DrawOptions& draw) {
  (void)view_proj;
  (void)light_vp;
  if (draw.bark) {
    bark_prog.use();
    bark_prog.set("u_flat", draw.wireframe ? 1 : 0);
    glEnable(GL_CULL_FACE);
    for (auto& sp : species) {
      if (sp.trees.empty() || sp.bark_index_count == 0) continue;
      const LookTextures& tx = looks[sp.textures];
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, tx.bark);
      glActiveTexture(GL_TEXTURE5);
      glBindTexture(GL_TEXTURE_2D, tx.bark_normal);
      glActiveTexture(GL_TEXTURE6);
      glBindTexture(GL_TEXTURE_2D, tx.bark_base ? tx.bark_base : tx.bark);
      glActiveTexture(GL_TEXTURE7);
      glBindTexture(GL_TEXTURE_2D, tx.bark_base_normal ? tx.bark_base_normal : tx.bark_normal);
      bark_prog.set("u_base_height", sp.base_height);
      glBindVertexArray(sp.bark_vao);
      glDrawElementsInstanced(GL_TRIANGLES, sp.bark_index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(sp.trees.size()));
      ++stats.draw_calls;
      if (color) stats.triangles += static_cast<size_t>(sp.bark_index_count / 3) * sp.trees.size();
    }
    glDisable(GL_CULL_FACE);
  }
  if (draw.leaves) {
    leaf_prog.use();
    leaf_prog.set("u_has_flutter", any_flutter ? 1 : 0);
    leaf_prog.set("u_alpha_to_coverage", color && samples > 1 ? 1 : 0);
    leaf_prog.set("u_flat", draw.wireframe ? 1 : 0);
    if (color && samples > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    for (auto& sp : species) {
      if (sp.trees.empty() || sp.leaf_count == 0) continue;
      const LookTextures& tx = looks[sp.textures];
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, user_leaf_tex ? user_leaf_tex : tx.leaf);
      glActiveTexture(GL_TEXTURE5);
      glBindTexture(GL_TEXTURE_2D, user_leaf_tex ? flat_normal_tex : tx.leaf_normal);
      leaf_prog.set("u_leaf_count", static_cast<int>(sp.leaf_count));
      leaf_prog.set("u_leaf_scale", sp.leaf_scale);
      glActiveTexture(GL_TEXTURE2);
      glBindTexture(GL_TEXTURE_BUFFER, sp.leaf_data.texture);
      glBindVertexArray(sp.leaf_vao);
      const size_t n = sp.leaf_count * sp.trees.size();
      glDrawElementsInstanced(GL_TRIANGLES, sp.leaf_index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(n));
      ++stats.draw_calls;
      if (color) {
        stats.triangles += static_cast<size_t>(sp.leaf_index_count / 3) * n;
        stats.leaves += n;
      }
    }
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  }
}

void Renderer::render(const Camera& camera, const DrawOptions& draw) {
  auto& m = *impl_;
  m.stats = RenderStats{};
  m.stats.trees = m.trees.size();
  m.stats.species = m.species.size();
  for (const auto& t : m.trees) m.stats.segments += m.species[t.species].segment_count;

  // Every tree's matrices live in one texture buffer addressed with 32-bit ints in GLSL, and
  // a draw's instance count is a GLsizei: refuse scenes beyond either rather than draw garbage.
  GLint max_texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  const size_t texel_limit = std::min<size_t>(static_cast<size_t>(std::max(max_texels, 1)), size_t{0x7fffffff});
  if (m.frames.size() > texel_limit || m.flutter.size() > texel_limit)
    throw RuntimeError("the scene has " + std::to_string(m.frames.size() / 3) + " segments in all trees; this GL draws at most " +
                       std::to_string(texel_limit / 3) + " at once (GL_MAX_TEXTURE_BUFFER_SIZE); render fewer or smaller trees");
  for (const auto& sp : m.species)
    if (sp.leaf_count * sp.trees.size() > size_t{0x7fffffff})
      throw RuntimeError("one species has " + std::to_string(sp.leaf_count * sp.trees.size()) +
                         " leaves in all its trees; at most 2^31 - 1 can be drawn at once");

  // Uploads: the matrices of every tree in one buffer, the per-tree offsets per species.
  if (m.frames_dirty) {
    m.frames_tb.upload(m.frames);
    m.frames_dirty = false;
  }
  if (m.flutter_dirty) {
    m.flutter_tb.upload(m.flutter);
    m.flutter_dirty = false;
  }
  for (auto& sp : m.species) {
    if (!sp.instances_dirty) continue;
    std::vector<int32_t> offs;
    for (size_t id : sp.trees) {
      offs.push_back(static_cast<int32_t>(m.trees[id].frame_offset));
      offs.push_back(static_cast<int32_t>(m.trees[id].flutter_offset));
    }
    glBindBuffer(GL_ARRAY_BUFFER, sp.instance_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(offs.size() * sizeof(int32_t)), offs.data(), GL_DYNAMIC_DRAW);
    sp.instances_dirty = false;
  }
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, m.frames_tb.texture);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_BUFFER, m.flutter_tb.texture);

  const float aspect = static_cast<float>(m.options.width) / static_cast<float>(m.options.height);
  const Mat4 view_proj = camera.projection(aspect) * camera.view();

  // Shadow map: an orthographic view from the sun that encloses all trees.
  const bool shadows = draw.shadows && m.shadow_fbo != 0 && !m.trees.empty();
  Mat4 light_vp(1.0f);
  if (shadows) {
    const Bounds b = bounds();
    const Vec3 c = b.center();
    const float r = std::max(b.radius(), 0.5f);
    const Vec3 l = m.lighting.sun_direction();
    const Vec3 up = std::abs(l.z) > 0.99f ? Vec3(0.0f, 1.0f, 0.0f) : kUp;
    const Mat4 lv = glm::lookAt(c + l * (2.0f * r), c, up);
    light_vp = glm::ortho(-r, r, -r, r, 0.5f * r, 3.5f * r) * lv;
    const int s = std::clamp(m.options.shadow_map_size, 64, 8192);
    glBindFramebuffer(GL_FRAMEBUFFER, m.shadow_fbo);
    glViewport(0, 0, s, s);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glClear(GL_DEPTH_BUFFER_BIT);
    // Slope-scaled depth bias against self-shadowing acne on bark and leaves.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 4.0f);
    m.bind_common(m.bark_depth, light_vp, light_vp, camera.eye, false);
    m.bind_common(m.leaf_depth, light_vp, light_vp, camera.eye, false);
    DrawOptions depth_draw = draw;
    depth_draw.wireframe = false;
    m.draw_trees(m.bark_depth, m.leaf_depth, light_vp, light_vp, false, depth_draw);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }

  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  glViewport(0, 0, m.options.width, m.options.height);
  if (m.samples > 1) glEnable(GL_MULTISAMPLE);
  if (draw.transparent) glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  else glClearColor(m.lighting.sky_horizon.x, m.lighting.sky_horizon.y, m.lighting.sky_horizon.z, 1.0f);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_2D, m.shadow_tex);

  if (draw.sky && !draw.transparent) {
    glDisable(GL_DEPTH_TEST);
    m.bind_common(m.sky, view_proj, light_vp, camera.eye, false);
    m.sky.set("u_inv_view_proj", glm::inverse(view_proj));
    glBindVertexArray(m.empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++m.stats.draw_calls;
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  if (draw.ground && !draw.transparent) {
    m.bind_common(m.ground, view_proj, light_vp, camera.eye, shadows);
    glBindVertexArray(m.ground_vao);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    ++m.stats.draw_calls;
    m.stats.triangles += 2;
  }
  if (draw.wireframe) glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  m.bind_common(m.bark, view_proj, light_vp, camera.eye, shadows);
  m.bind_common(m.leaf, view_proj, light_vp, camera.eye, shadows);
  m.draw_trees(m.bark, m.leaf, view_proj, light_vp, true, draw);
  if (draw.wireframe) glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  if (draw.skeleton) {
    glDisable(GL_DEPTH_TEST);
    m.bind_common(m.lines, view_proj, light_vp, camera.eye, false);
    m.lines.set("u_color", Vec3(1.0f, 0.55f, 0.1f));
    for (auto& sp : m.species) {
      if (sp.trees.empty() || sp.segment_count == 0) continue;
      glBindVertexArray(sp.line_vao);
      glDrawArraysInstanced(GL_LINES, 0, static_cast<GLsizei>(2 * sp.segment_count), static_cast<GLsizei>(sp.trees.size()));
      ++m.stats.draw_calls;
    }
    glEnable(GL_DEPTH_TEST);
  }
  glBindVertexArray(0);

  // Resolve the samples into the single-sample texture that read_pixels and blit_to use.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolve_fbo);
  glBlitFramebuffer(0, 0, m.options.width, m.options.height, 0, 0, m.options.width, m.options.height, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("render");
}

Image Renderer::read_pixels() const { return read_pixels_channels(3); }
Image Renderer::read_pixels_rgba() const { return read_pixels_channels(4); }

Image Renderer::read_pixels_channels(int channels) const {
  const auto& m = *impl_;
  Image img(m.options.width, m.options.height, channels);
  std::vector<uint8_t> raw(img.pixels.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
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
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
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
