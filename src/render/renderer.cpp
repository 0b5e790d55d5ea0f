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
#include "treesway/render/impostor.h"
#include "treesway/io/textures.h"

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

constexpr int kImpostorRows = 8;  // rows of an impostor card, each carried by one trunk matrix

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
    const GLuint f = compile(GL_FRAGMENT_SHADER, head + glsl::kDither + glsl::kLighting + fs, name);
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

// The per-instance record of an instanced draw: where the tree's matrices (and flutter) start
// in this frame's buffers, and the dither range it keeps (level cross-fade).
struct InstanceRecord {
  int32_t frame_offset = 0;    // in matrices
  int32_t flutter_offset = -1; // in leaves; -1: no flutter
  float fade_lo = 0.0f, fade_hi = 1.0f;
};

// One mesh level of a species (full, LOD1, LOD2): its bark and which leaves it draws. Its
// vertices address `used` (the segments whose matrices it reads) by position, so a coarse
// level's trees get matrices for those segments only.
struct MeshLevel {
  bool present = false;
  GLuint bark_vao = 0, bark_vbo = 0, bark_parent_vbo = 0, bark_ebo = 0, bark_sky_vbo = 0;
  GLsizei bark_index_count = 0;
  GLuint leaf_vao = 0, leaf_vbo = 0, leaf_ebo = 0;  // the leaf model of this level
  GLsizei leaf_index_count = 0;
  GLuint leaf_tex = 0;         // its own leaf texture (LOD2 cards), else the look's
  size_t textures = 0;         // index into Impl::looks
  Vec3 leaf_scale{1.0f};
  TextureBuffer leaf_data;
  size_t leaf_count = 0;
  std::vector<uint32_t> used;  // skeleton segments, ascending; matrix j of a tree = segment used[j]
  GLuint instance_vbo = 0;
};

// Impostor card and atlas of a species (baked on first use).
struct ImpostorLevel {
  bool baked = false;
  GLuint color = 0, normal = 0, depth = 0;
  GLuint vao = 0, vbo = 0, ebo = 0, instance_vbo = 0;
  GLsizei index_count = 0;
  std::vector<uint32_t> row_segment;  // per card row: the trunk segment that carries it
  std::vector<float> row_z;           // per card row: rest height
  ImpostorAtlas atlas;
};

struct Species {
  Tree tree;
  std::array<MeshLevel, 3> levels;
  ImpostorLevel impostor;
  GLuint line_vao = 0, line_vbo = 0;
  size_t segment_count = 0, leaf_count = 0;
  std::vector<size_t> trees;  // ids of its trees
  Bounds rest_bounds;
  size_t textures = 0;         // index into Impl::looks
  Vec3 leaf_scale{1.0f};       // leaf colour per unit of the per-leaf colour (1 / texture mean)
  float base_height = 0.0f;    // birch: height of the fissured base (m); 0 = none
  CrownLight crown;            // for the sky visibility of coarser levels' vertices
  SpeciesLook look;
  Mesh leaf_model;
};

struct TreeInstance {
  size_t species = 0;
  Mat4 matrix{1.0f};
  Vec3 center{0.0f};    // world bounding sphere: the rest box's, widened for sway
  float radius = 0.0f;
  float height = 0.0f;  // rest height (m), for the projected size
  std::unique_ptr<Pose> pose;  // set_pose's copy; null: the pose source or rest
};

// What a frame draws of one (species, level): records ordered colour-only, both passes,
// shadow-only, so each pass is one contiguous range.
struct LevelDraws {
  std::vector<InstanceRecord> color_only, both, shadow_only;
  void clear() {
    color_only.clear();
    both.clear();
    shadow_only.clear();
  }
  size_t color_count() const { return color_only.size() + both.size(); }
  size_t shadow_count() const { return both.size() + shadow_only.size(); }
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

// Points the per-instance attributes (6: frame offset, 7: flutter offset, 9: fade range) of
// the bound VAO at record `first` of `vbo`; each advances every `divisor` instances.
void attrib_instance(GLuint vbo, GLuint divisor, size_t first = 0) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  const auto stride = static_cast<GLsizei>(sizeof(InstanceRecord));
  const size_t base = first * sizeof(InstanceRecord);
  glEnableVertexAttribArray(6);
  glVertexAttribIPointer(6, 1, GL_INT, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, frame_offset)));
  glVertexAttribDivisor(6, divisor);
  glEnableVertexAttribArray(7);
  glVertexAttribIPointer(7, 1, GL_INT, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, flutter_offset)));
  glVertexAttribDivisor(7, divisor);
  glEnableVertexAttribArray(9);
  glVertexAttribPointer(9, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(base + offsetof(InstanceRecord, fade_lo)));
  glVertexAttribDivisor(9, divisor);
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

  Program bark, leaf, bark_depth, leaf_depth, ground, sky, lines, impostor, impostor_depth;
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
  Bounds rest_bounds{Vec3(1e30f), Vec3(-1e30f)};  // all trees' rest boxes (world)
  PoseSource pose_source;
  // This frame's skinning matrices (3 rows per matrix) and leaf flutter, of the trees drawn.
  std::vector<Vec4> frames;
  std::vector<Vec4> flutter;
  TextureBuffer frames_tb, flutter_tb;
  // Per species: what each level draws this frame (3 mesh levels + the impostor).
  std::vector<std::array<LevelDraws, kDetailLevels>> draws;

  void create_targets();
  void destroy_targets();
  const Pose* pose_of(size_t tree, bool trunk_only) const;
  int32_t append_matrices(const TreeInstance& t, const Pose* pose, const std::vector<uint32_t>* used);
  int32_t append_rows(const TreeInstance& t, const Pose* pose, const ImpostorLevel& imp);
  void upload_level(Species& sp, MeshLevel& lv, const Mesh& bark, const Tree& leaf_tree, const Mesh& leaf_model,
                    const SpeciesLook& look, const Image* leaf_texture);
  void destroy_level(MeshLevel& lv);
  void bake_impostor(Species& sp);
  void place_tree(TreeInstance& t);
  void update_ground();
  void draw_meshes(Program& bark_prog, Program& leaf_prog, bool color, const DrawOptions& draw);
  void draw_impostors(Program& prog, bool color, const Vec3& facing);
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
  const BarkTextures bark_tx = make_bark_textures(look.bark, look.bark_color, size, seed);
  t.bark = upload_texture(bark_tx.albedo, true);
  t.bark_normal = upload_texture(bark_tx.normal, true);
  if (!bark_tx.base_albedo.empty()) {
    t.bark_base = upload_texture(bark_tx.base_albedo, true);
    t.bark_base_normal = upload_texture(bark_tx.base_normal, true);
  }
  if (!options.leaf_texture) {
    const LeafTextures leaf_tx = make_leaf_textures(look.leaf_shape, std::clamp(look.leaf_aspect, 0.01f, 4.0f), size, seed);
    t.leaf = upload_texture(leaf_tx.albedo, false, true);
    t.leaf_normal = upload_texture(leaf_tx.normal, false);
    t.leaf_mean = leaf_tx.mean;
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
  m.impostor = Program(glsl::kImpostorVertex, std::string(glsl::kImpostorSample) + glsl::kImpostorFragment, "impostor");
  m.impostor_depth = Program(glsl::kImpostorVertex, std::string(glsl::kImpostorSample) + glsl::kImpostorDepthFragment, "impostor depth");
  require_range(options.impostor_views, 4, 16, "impostor views", {}, "views");
  require_range(options.impostor_size, 32, 2048, "impostor size", {}, "pixels");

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
  sp.look = look;
  sp.leaf_model = leaf_model;
  // A user's leaf texture keeps its colours: the per-leaf colours then vary it relatively.
  sp.leaf_scale = m.options.leaf_texture ? 1.0f / glm::max(look.leaf_color, Vec3(0.02f))
                                         : 1.0f / glm::max(m.looks[sp.textures].leaf_mean, Vec3(0.05f));
  // The light inside the crown, from the rest geometry (tree/appearance.h).
  sp.crown = CrownLight(tree, look.leaf_aspect, leaf_card_fill(look.leaf_shape), look.crossed_leaves);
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

  m.upload_level(sp, sp.levels[0], bark, sp.tree, leaf_model, look, nullptr);

  // Skeleton view: one line per segment, base to tip, skinned rigidly by its segment (full level).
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
  attrib_instance(sp.levels[0].instance_vbo, 1);
  glBindVertexArray(0);

  // Impostor rows: the trunk segment at each row's rest height carries that row of the card.
  ImpostorLevel& imp = sp.impostor;
  const Branch trunk = sk.branches.empty() ? Branch{0, static_cast<int32_t>(std::min<size_t>(sk.size(), 1)), -1, -1, 0.0f, 0, false}
                                           : sk.branches[0];
  for (int r = 0; r <= kImpostorRows; ++r) {
    const float z = b.lo.z + (b.hi.z - b.lo.z) * static_cast<float>(r) / static_cast<float>(kImpostorRows);
    uint32_t seg = static_cast<uint32_t>(std::max(trunk.first_segment, 0));
    for (int32_t k = 0; k < trunk.segment_count; ++k) {
      const auto i = static_cast<size_t>(trunk.first_segment + k);
      if (i >= sk.size()) break;
      if (sk.base[i].z <= z) seg = static_cast<uint32_t>(i);
    }
    imp.row_z.push_back(z);
    imp.row_segment.push_back(sk.size() ? seg : 0u);
  }
  check_gl("species upload");
  m.species.push_back(std::move(sp));
  return m.species.size() - 1;
}

// Uploads a mesh level: its bark with segments renumbered into `used` (the segments its
// vertices and their parents read) and its leaves' data.
void Renderer::Impl::upload_level(Species& sp, MeshLevel& lv, const Mesh& bark_mesh, const Tree& tree, const Mesh& leaf_model,
                                  const SpeciesLook& look, const Image* leaf_texture) {
  const Skeleton& sk = sp.tree.skeleton;
  std::vector<uint32_t> leaf_ids(tree.leaves.count());
  for (size_t i = 0; i < leaf_ids.size(); ++i) leaf_ids[i] = static_cast<uint32_t>(i);
  const bool full = &lv == &sp.levels[0];
  // Which segments the level reads: all of them at full detail (so the compact index is the
  // segment itself), else the bark vertices' segments, their parents and the leaves' segments.
  std::vector<int32_t> compact(sk.size(), -1);
  if (full) {
    for (size_t i = 0; i < sk.size(); ++i) compact[i] = 0;
  } else {
    for (const auto& v : bark_mesh.vertices) {
      compact[v.segment] = 0;
      if (sk.parent[v.segment] >= 0) compact[static_cast<size_t>(sk.parent[v.segment])] = 0;
    }
    for (uint32_t l : leaf_ids) compact[static_cast<size_t>(tree.leaves.segment[l])] = 0;
  }
  lv.used.clear();
  for (size_t i = 0; i < sk.size(); ++i)
    if (compact[i] >= 0) {
      compact[i] = static_cast<int32_t>(lv.used.size());
      lv.used.push_back(static_cast<uint32_t>(i));
    }
  lv.present = true;
  glGenBuffers(1, &lv.instance_vbo);

  // Bark: the mesh with renumbered segments, plus each vertex's parent for the two-matrix blend.
  std::vector<MeshVertex> verts = bark_mesh.vertices;
  std::vector<int32_t> parents(verts.size());
  std::vector<float> sky_vis(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const int32_t p = sk.parent[verts[i].segment];
    parents[i] = p < 0 ? -1 : compact[static_cast<size_t>(p)];
    sky_vis[i] = sp.crown.visibility(verts[i].position);
    verts[i].segment = static_cast<uint32_t>(compact[verts[i].segment]);
  }
  glGenVertexArrays(1, &lv.bark_vao);
  glBindVertexArray(lv.bark_vao);
  glGenBuffers(1, &lv.bark_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(MeshVertex)), verts.data(), GL_STATIC_DRAW);
  attrib_mesh_vertex(lv.bark_vbo);
  glGenBuffers(1, &lv.bark_parent_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_parent_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(parents.size() * sizeof(int32_t)), parents.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(5);
  glVertexAttribIPointer(5, 1, GL_INT, sizeof(int32_t), nullptr);
  glGenBuffers(1, &lv.bark_sky_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, lv.bark_sky_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sky_vis.size() * sizeof(float)), sky_vis.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(8);
  glVertexAttribPointer(8, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
  attrib_instance(lv.instance_vbo, 1);
  glGenBuffers(1, &lv.bark_ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, lv.bark_ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(bark_mesh.indices.size() * sizeof(uint32_t)), bark_mesh.indices.data(),
               GL_STATIC_DRAW);
  lv.bark_index_count = static_cast<GLsizei>(bark_mesh.indices.size());

  // Leaves: one model, instanced over (tree, leaf); the tree attributes advance every
  // leaf_count instances (the divisor), the leaf index is gl_InstanceID % leaf_count.
  lv.leaf_count = leaf_ids.size();
  lv.textures = full ? sp.textures : look_textures(look);
  if (leaf_texture) {
    lv.leaf_tex = upload_texture(*leaf_texture, false, true);
    lv.leaf_scale = 1.0f / glm::max(look.leaf_color, Vec3(0.02f));
  } else {
    lv.leaf_scale = full ? sp.leaf_scale
                         : options.leaf_texture ? 1.0f / glm::max(look.leaf_color, Vec3(0.02f))
                                                : 1.0f / glm::max(looks[lv.textures].leaf_mean, Vec3(0.05f));
  }
  if (lv.leaf_count > 0) {
    glGenVertexArrays(1, &lv.leaf_vao);
    glBindVertexArray(lv.leaf_vao);
    glGenBuffers(1, &lv.leaf_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, lv.leaf_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.vertices.size() * sizeof(MeshVertex)),
                 leaf_model.vertices.data(), GL_STATIC_DRAW);
    attrib_mesh_vertex(lv.leaf_vbo);
    attrib_instance(lv.instance_vbo, static_cast<GLuint>(lv.leaf_count));
    glGenBuffers(1, &lv.leaf_ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, lv.leaf_ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(leaf_model.indices.size() * sizeof(uint32_t)),
                 leaf_model.indices.data(), GL_STATIC_DRAW);
    lv.leaf_index_count = static_cast<GLsizei>(leaf_model.indices.size());
    // Rest frame of each leaf in the tree's frame: T(rest base) R(rest rot) T(position) R(rotation).
    // A coarser level's leaves get the light of their own crown (lod_look's aspect keeps its
    // leaf area density that of the full crown).
    const CrownLight crown = full ? CrownLight{} : CrownLight(tree, look.leaf_aspect, leaf_card_fill(look.leaf_shape), look.crossed_leaves);
    const CrownLight& cl = full ? sp.crown : crown;
    const std::vector<float> leaf_sky = cl.leaf_visibility(tree, look.leaf_aspect);
    const std::vector<Vec3> leaf_color = leaf_colors(tree, leaf_sky, look.leaf_color, look.leaf_shape, look.season);
    std::vector<Vec4> data(lv.leaf_count * 5);
    for (size_t j = 0; j < lv.leaf_count; ++j) {
      const size_t i = leaf_ids[j];
      const auto s = static_cast<size_t>(tree.leaves.segment[i]);
      const Mat4 rest = glm::translate(Mat4(1.0f), sk.base[s]) * glm::mat4_cast(sk.rotation[s]) *
                        glm::translate(Mat4(1.0f), tree.leaves.position[i]) * glm::mat4_cast(tree.leaves.rotation[i]);
      const Mat4 t = glm::transpose(rest);
      data[5 * j] = t[0];
      data[5 * j + 1] = t[1];
      data[5 * j + 2] = t[2];
      data[5 * j + 3] = Vec4(tree.leaves.size[i], leaf_sky[i], static_cast<float>(compact[s]), tree.leaves.phase[i]);
      data[5 * j + 4] = Vec4(leaf_color[i], 0.0f);
    }
    lv.leaf_data.create();
    lv.leaf_data.upload(data);
  }
  glBindVertexArray(0);
}

void Renderer::Impl::destroy_level(MeshLevel& lv) {
  GLuint vaos[] = {lv.bark_vao, lv.leaf_vao};
  glDeleteVertexArrays(2, vaos);
  GLuint bufs[] = {lv.bark_vbo, lv.bark_parent_vbo, lv.bark_ebo, lv.bark_sky_vbo, lv.instance_vbo, lv.leaf_vbo, lv.leaf_ebo};
  glDeleteBuffers(7, bufs);
  if (lv.leaf_tex) glDeleteTextures(1, &lv.leaf_tex);
  lv.leaf_data.destroy();
  lv = MeshLevel{};
}

void Renderer::set_species_level(size_t species, DetailLevel level, const Mesh& bark, const Leaves& leaves, const Mesh& leaf_model,
                                 const SpeciesLook& look, const Image* leaf_texture) {
  auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  if (level != DetailLevel::lod1 && level != DetailLevel::lod2)
    throw InputError(std::string("set_species_level: level ") + detail_level_name(level) + "; allowed: lod1, lod2");
  if (leaf_texture && leaf_texture->channels != 4) throw InputError("set_species_level: the leaf texture must be RGBA");
  Species& sp = m.species[species];
  for (const auto& v : bark.vertices)
    TREESWAY_CHECK(v.segment < sp.segment_count,
                   "LOD bark vertex segment " + std::to_string(v.segment) + " of " + std::to_string(sp.segment_count));
  for (int32_t s : leaves.segment)
    TREESWAY_CHECK(s >= 0 && static_cast<size_t>(s) < sp.segment_count, "LOD leaf segment " + std::to_string(s));
  Tree t;
  t.skeleton = sp.tree.skeleton;
  t.leaves = leaves;
  t.seed = sp.tree.seed;
  MeshLevel& lv = sp.levels[static_cast<size_t>(level)];
  if (lv.present) m.destroy_level(lv);
  m.upload_level(sp, lv, bark, t, leaf_model, look, leaf_texture);
  check_gl("species level upload");
}

bool Renderer::has_level(size_t species, DetailLevel level) const {
  const auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  if (level == DetailLevel::impostor) return true;
  return m.species[species].levels[static_cast<size_t>(level)].present;
}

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
  for (auto& sp : m.species) {
    for (auto& lv : sp.levels)
      if (lv.present) m.destroy_level(lv);
    GLuint vaos[] = {sp.line_vao, sp.impostor.vao};
    glDeleteVertexArrays(2, vaos);
    GLuint bufs[] = {sp.line_vbo, sp.impostor.vbo, sp.impostor.ebo, sp.impostor.instance_vbo};
    glDeleteBuffers(4, bufs);
    GLuint tex[] = {sp.impostor.color, sp.impostor.normal, sp.impostor.depth};
    glDeleteTextures(3, tex);
  }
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

// One skinning matrix (instance * segment_skin_matrix of sim/pose.h) appended as the three
// rows of its 3x4 affine part. With no pose, the rest pose (skin = identity).
inline void append_skin(std::vector<Vec4>& out, const Mat4& instance, const Skeleton& sk, const Pose* pose, size_t i) {
  Mat4 skin = instance;
  if (pose) {
    // T(pose.base) R(pose.rot) R(rest.rot)^-1 T(-rest.base), with the rotations composed
    // as one quaternion first (cheaper than the three matrix products).
    const Quat q = pose->rotation[i] * glm::conjugate(sk.rotation[i]);
    Mat4 r = glm::mat4_cast(q);
    const Vec3 tr = pose->base[i] - Vec3(r * Vec4(sk.base[i], 0.0f));
    r[3] = Vec4(tr, 1.0f);
    skin = instance * r;
  }
  const Mat4 tt = glm::transpose(skin);
  out.push_back(tt[0]);
  out.push_back(tt[1]);
  out.push_back(tt[2]);
}

// A tree's matrices for the segments `used` reads (all when null); returns the first's index.
int32_t Renderer::Impl::append_matrices(const TreeInstance& t, const Pose* pose, const std::vector<uint32_t>* used) {
  const Skeleton& sk = species[t.species].tree.skeleton;
  const auto first = static_cast<int32_t>(frames.size() / 3);
  if (!used) {
    for (size_t i = 0; i < sk.size(); ++i) append_skin(frames, t.matrix, sk, pose, i);
    stats.matrices += sk.size();
  } else {
    for (uint32_t i : *used) append_skin(frames, t.matrix, sk, pose, i);
    stats.matrices += used->size();
  }
  return first;
}

int32_t Renderer::Impl::append_rows(const TreeInstance& t, const Pose* pose, const ImpostorLevel& imp) {
  const Skeleton& sk = species[t.species].tree.skeleton;
  const auto first = static_cast<int32_t>(frames.size() / 3);
  for (uint32_t s : imp.row_segment) {
    if (sk.size() == 0) append_skin(frames, t.matrix, sk, nullptr, 0);
    else append_skin(frames, t.matrix, sk, pose, s);
  }
  stats.matrices += imp.row_segment.size();
  return first;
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

void Renderer::Impl::update_ground() {
  const Bounds b = trees.empty() ? Bounds{Vec3(0.0f), Vec3(0.0f)} : rest_bounds;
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
  p.set("u_imp_color", 0);
  p.set("u_imp_normal", 5);
  p.set("u_imp_depth", 6);
  p.set("u_mode", 0);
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

namespace {

// The instances of one (species, level) a pass draws: records [first, first + count).
struct Range {
  size_t first = 0, count = 0;
};

// Planes (a, b, c, d) of a view-projection's frustum, normalised, inside where a x + b y +
// c z + d >= 0 (Gribb & Hartmann 2001).
std::array<Vec4, 6> frustum_planes(const Mat4& vp) {
  const Mat4 t = glm::transpose(vp);
  std::array<Vec4, 6> p = {t[3] + t[0], t[3] - t[0], t[3] + t[1], t[3] - t[1], t[3] + t[2], t[3] - t[2]};
  for (auto& q : p) q /= std::max(glm::length(Vec3(q)), 1e-20f);
  return p;
}

bool sphere_inside(const std::array<Vec4, 6>& planes, const Vec3& c, float r) {
  for (const auto& q : planes)
    if (glm::dot(Vec3(q), c) + q.w < -r) return false;
  return true;
}

// The capsule from a to b of radius r: outside a plane only if both ends are.
bool capsule_inside(const std::array<Vec4, 6>& planes, const Vec3& a, const Vec3& b, float r) {
  for (const auto& q : planes)
    if (std::max(glm::dot(Vec3(q), a), glm::dot(Vec3(q), b)) + q.w < -r) return false;
  return true;
}

struct LevelPick {
  int level = 0;
  float lo = 0.0f, hi = 1.0f;  // dither range kept
};

// The level(s) of a tree with projected height `px` (LodOptions): one, or two in a cross-fade
// band (the finer keeps dither values below w, the coarser the rest).
int pick_levels(const LodOptions& lod, const std::array<bool, kDetailLevels>& have, float px, LevelPick out[2]) {
  std::array<int, kDetailLevels> avail{};
  int n = 0;
  for (int l = 0; l < static_cast<int>(kDetailLevels); ++l)
    if (have[static_cast<size_t>(l)]) avail[static_cast<size_t>(n++)] = l;
  if (lod.pin >= 0) {
    int l = 0;
    for (int k = 0; k < n; ++k)
      if (avail[static_cast<size_t>(k)] <= lod.pin) l = avail[static_cast<size_t>(k)];
    out[0] = LevelPick{l, 0.0f, 1.0f};
    return 1;
  }
  const float start[kDetailLevels] = {0.0f, lod.lod1_px, lod.lod2_px, lod.impostor_px};
  int cur = avail[0];
  for (int k = 1; k < n; ++k)
    if (px < start[avail[static_cast<size_t>(k)]]) cur = avail[static_cast<size_t>(k)];
  const float f = std::max(lod.fade, 0.0f);
  if (f > 0.0f && px > 0.0f) {
    const float band = std::log1p(f);
    for (int k = 1; k < n; ++k) {
      const int fine = avail[static_cast<size_t>(k - 1)], coarse = avail[static_cast<size_t>(k)];
      const float t = std::log(px / start[coarse]) / band;  // -1 .. 1 across the band
      if (t > -1.0f && t < 1.0f) {
        const float w = 0.5f * (t + 1.0f);  // share of the finer level
        out[0] = LevelPick{fine, 0.0f, w};
        out[1] = LevelPick{coarse, w, 1.0f};
        return 2;
      }
    }
  }
  out[0] = LevelPick{cur, 0.0f, 1.0f};
  return 1;
}

}  // namespace

void Renderer::Impl::draw_meshes(Program& bark_prog, Program& leaf_prog, bool color, const DrawOptions& draw) {
  auto range_of = [&](const LevelDraws& d) {
    return color ? Range{0, d.color_count()} : Range{d.color_only.size(), d.shadow_count()};
  };
  if (draw.bark) {
    bark_prog.use();
    bark_prog.set("u_flat", draw.wireframe ? 1 : 0);
    glEnable(GL_CULL_FACE);
    for (size_t si = 0; si < species.size(); ++si) {
      Species& sp = species[si];
      const LookTextures& tx = looks[sp.textures];
      bool bound = false;
      for (size_t l = 0; l < sp.levels.size(); ++l) {
        MeshLevel& lv = sp.levels[l];
        const Range r = range_of(draws[si][l]);
        if (!lv.present || r.count == 0 || lv.bark_index_count == 0) continue;
        if (!bound) {
          glActiveTexture(GL_TEXTURE0);
          glBindTexture(GL_TEXTURE_2D, tx.bark);
          glActiveTexture(GL_TEXTURE5);
          glBindTexture(GL_TEXTURE_2D, tx.bark_normal);
          glActiveTexture(GL_TEXTURE6);
          glBindTexture(GL_TEXTURE_2D, tx.bark_base ? tx.bark_base : tx.bark);
          glActiveTexture(GL_TEXTURE7);
          glBindTexture(GL_TEXTURE_2D, tx.bark_base_normal ? tx.bark_base_normal : tx.bark_normal);
          bark_prog.set("u_base_height", sp.base_height);
          bound = true;
        }
        glBindVertexArray(lv.bark_vao);
        attrib_instance(lv.instance_vbo, 1, r.first);
        glDrawElementsInstanced(GL_TRIANGLES, lv.bark_index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(r.count));
        ++stats.draw_calls;
        if (color) stats.triangles += static_cast<size_t>(lv.bark_index_count / 3) * r.count;
      }
    }
    glDisable(GL_CULL_FACE);
  }
  if (draw.leaves) {
    leaf_prog.use();
    leaf_prog.set("u_alpha_to_coverage", color && samples > 1 ? 1 : 0);
    leaf_prog.set("u_flat", draw.wireframe ? 1 : 0);
    if (color && samples > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    for (size_t si = 0; si < species.size(); ++si) {
      Species& sp = species[si];
      for (size_t l = 0; l < sp.levels.size(); ++l) {
        MeshLevel& lv = sp.levels[l];
        const Range r = range_of(draws[si][l]);
        if (!lv.present || r.count == 0 || lv.leaf_count == 0 || !lv.leaf_vao) continue;
        const LookTextures& tx = looks[lv.textures];
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, lv.leaf_tex ? lv.leaf_tex : user_leaf_tex ? user_leaf_tex : tx.leaf);
        glActiveTexture(GL_TEXTURE5);
        glBindTexture(GL_TEXTURE_2D, lv.leaf_tex || user_leaf_tex ? flat_normal_tex : tx.leaf_normal);
        leaf_prog.set("u_leaf_scale", lv.leaf_scale);
        leaf_prog.set("u_leaf_count", static_cast<int>(lv.leaf_count));
        glActiveTexture(GL_TEXTURE2);
        glBindTexture(GL_TEXTURE_BUFFER, lv.leaf_data.texture);
        glBindVertexArray(lv.leaf_vao);
        attrib_instance(lv.instance_vbo, static_cast<GLuint>(lv.leaf_count), r.first);
        const size_t n = lv.leaf_count * r.count;
        glDrawElementsInstanced(GL_TRIANGLES, lv.leaf_index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(n));
        ++stats.draw_calls;
        if (color) {
          stats.triangles += static_cast<size_t>(lv.leaf_index_count / 3) * n;
          stats.leaves += n;
        }
      }
    }
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  }
}

void Renderer::Impl::draw_impostors(Program& prog, bool color, const Vec3& facing) {
  const size_t il = static_cast<size_t>(DetailLevel::impostor);
  bool used = false;
  for (size_t si = 0; si < species.size(); ++si) {
    Species& sp = species[si];
    const LevelDraws& d = draws[si][il];
    const Range r = color ? Range{0, d.color_count()} : Range{d.color_only.size(), d.shadow_count()};
    if (r.count == 0 || !sp.impostor.baked) continue;
    if (!used) {
      prog.use();
      prog.set("u_view_eye", facing);
      prog.set("u_views", sp.impostor.atlas.views);
      prog.set("u_rows", kImpostorRows);
      prog.set("u_alpha_to_coverage", color && samples > 1 ? 1 : 0);
      if (color && samples > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
      used = true;
    }
    const ImpostorLevel& imp = sp.impostor;
    glUniform1fv(prog.loc("u_row_z"), static_cast<GLsizei>(imp.row_z.size()), imp.row_z.data());
    prog.set("u_half_width", imp.atlas.half_width_m);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, imp.color);
    glActiveTexture(GL_TEXTURE5);
    glBindTexture(GL_TEXTURE_2D, imp.normal);
    glActiveTexture(GL_TEXTURE6);
    glBindTexture(GL_TEXTURE_2D, imp.depth);
    glBindVertexArray(imp.vao);
    attrib_instance(imp.instance_vbo, 1, r.first);
    glDrawElementsInstanced(GL_TRIANGLES, imp.index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(r.count));
    ++stats.draw_calls;
    if (color) stats.triangles += static_cast<size_t>(imp.index_count / 3) * r.count;
  }
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
}

void Renderer::render(const Camera& camera, const DrawOptions& draw) {
  auto& m = *impl_;
  m.stats = RenderStats{};
  m.stats.trees = m.trees.size();
  m.stats.species = m.species.size();
  for (const auto& t : m.trees) m.stats.segments += m.species[t.species].segment_count;
  const LodOptions& lod = draw.lod;
  if (!(lod.lod1_px > 0.0f && lod.lod2_px > 0.0f && lod.impostor_px > 0.0f && lod.lod1_px >= lod.lod2_px &&
        lod.lod2_px >= lod.impostor_px && std::isfinite(lod.lod1_px) && lod.fade >= 0.0f && lod.fade <= 4.0f))
    throw InputError("level-of-detail thresholds: need lod1_px >= lod2_px >= impostor_px > 0 and fade in [0, 4]");
  if (lod.pin > static_cast<int>(DetailLevel::impostor)) throw InputError("level pin " + std::to_string(lod.pin) + "; allowed: -1 .. 3");

  const float aspect = static_cast<float>(m.options.width) / static_cast<float>(m.options.height);
  const Mat4 view_proj = camera.projection(aspect) * camera.view();
  const std::array<Vec4, 6> planes = frustum_planes(view_proj);

  // Shadow map: an orthographic view from the sun that encloses all trees.
  const bool shadows = draw.shadows && m.shadow_fbo != 0 && !m.trees.empty();
  Mat4 light_vp(1.0f);
  Vec3 light_eye(0.0f);
  if (shadows) {
    const Bounds b = bounds();
    const Vec3 c = b.center();
    const float r = std::max(b.radius(), 0.5f);
    const Vec3 l = m.lighting.sun_direction();
    const Vec3 up = std::abs(l.z) > 0.99f ? Vec3(0.0f, 1.0f, 0.0f) : kUp;
    light_eye = c + l * (2.0f * r);
    const Mat4 lv = glm::lookAt(light_eye, c, up);
    light_vp = glm::ortho(-r, r, -r, r, 0.5f * r, 3.5f * r) * lv;
  }

  // Culling, levels and this frame's matrices: only for the trees drawn, in tree order.
  m.draws.resize(m.species.size());
  for (auto& d : m.draws)
    for (auto& l : d) l.clear();
  m.frames.clear();
  m.flutter.clear();
  const Vec3 sun = m.lighting.sun_direction();
  const Vec3 sweep = sun.z > 1e-3f ? -sun / sun.z : Vec3(0.0f);  // toward the shadow, per metre of height
  const float px_per_m = static_cast<float>(m.options.height) / (2.0f * std::tan(glm::radians(camera.fov_deg) * 0.5f));
  for (size_t i = 0; i < m.trees.size(); ++i) {
    const TreeInstance& t = m.trees[i];
    Species& sp = m.species[t.species];
    const bool vis = !lod.cull || sphere_inside(planes, t.center, t.radius);
    // A caster matters where its shadow can fall into view: its sphere swept along the sun's
    // rays down to the ground.
    const bool caster =
        shadows && (!lod.cull || capsule_inside(planes, t.center, t.center + sweep * std::max(t.center.z + t.radius, 0.0f), t.radius));
    if (!vis && !caster) continue;
    m.stats.visible += vis;
    m.stats.shadow_casters += caster;
    std::array<bool, kDetailLevels> have{};
    for (size_t l = 0; l < 3; ++l) have[l] = sp.levels[l].present;
    have[3] = lod.impostors && sp.segment_count > 0;
    const float dist = std::max(glm::length(t.center - camera.eye), 1e-3f);
    LevelPick picks[2];
    const int np = pick_levels(lod, have, t.height / dist * px_per_m, picks);
    bool impostor_only = true;
    for (int k = 0; k < np; ++k) impostor_only = impostor_only && picks[k].level == static_cast<int>(DetailLevel::impostor);
    const Pose* pose = m.pose_of(i, impostor_only);
    for (int k = 0; k < np; ++k) {
      const auto level = static_cast<size_t>(picks[k].level);
      InstanceRecord rec;
      rec.fade_lo = picks[k].lo;
      rec.fade_hi = picks[k].hi;
      if (level == static_cast<size_t>(DetailLevel::impostor)) {
        if (!sp.impostor.baked) m.bake_impostor(sp);
        rec.frame_offset = m.append_rows(t, pose, sp.impostor);
      } else {
        const MeshLevel& lv = sp.levels[level];
        rec.frame_offset = m.append_matrices(t, pose, level == 0 ? nullptr : &lv.used);
        if (level == 0 && pose && sp.leaf_count > 0 && pose->leaf_rotation.size() == sp.leaf_count) {
          rec.flutter_offset = static_cast<int32_t>(m.flutter.size());
          for (const Quat& q : pose->leaf_rotation) m.flutter.emplace_back(q.x, q.y, q.z, q.w);
        }
      }
      LevelDraws& d = m.draws[t.species][level];
      (vis && caster ? d.both : vis ? d.color_only : d.shadow_only).push_back(rec);
      if (vis) ++m.stats.per_level[level];
    }
  }

  // Every drawn tree's matrices live in one texture buffer addressed with 32-bit ints in GLSL,
  // and a draw's instance count is a GLsizei: refuse frames beyond either rather than draw garbage.
  GLint max_texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  const size_t texel_limit = std::min<size_t>(static_cast<size_t>(std::max(max_texels, 1)), size_t{0x7fffffff});
  if (m.frames.size() > texel_limit || m.flutter.size() > texel_limit)
    throw RuntimeError("this frame draws " + std::to_string(m.frames.size() / 3) + " skinning matrices; this GL holds at most " +
                       std::to_string(texel_limit / 3) + " at once (GL_MAX_TEXTURE_BUFFER_SIZE); render fewer or smaller trees");
  for (size_t si = 0; si < m.species.size(); ++si)
    for (size_t l = 0; l < 3; ++l) {
      const LevelDraws& d = m.draws[si][l];
      if (m.species[si].levels[l].leaf_count * (d.color_count() + d.shadow_only.size()) > size_t{0x7fffffff})
        throw RuntimeError("one species draws more than 2^31 - 1 leaves in one frame; render fewer trees at full detail");
    }

  // Uploads: this frame's matrices and flutter, and per (species, level) its instance records.
  m.frames_tb.upload(m.frames);
  m.flutter_tb.upload(m.flutter);
  std::vector<InstanceRecord> recs;
  for (size_t si = 0; si < m.species.size(); ++si)
    for (size_t l = 0; l < kDetailLevels; ++l) {
      const LevelDraws& d = m.draws[si][l];
      if (d.color_count() + d.shadow_only.size() == 0) continue;
      recs.clear();
      recs.insert(recs.end(), d.color_only.begin(), d.color_only.end());
      recs.insert(recs.end(), d.both.begin(), d.both.end());
      recs.insert(recs.end(), d.shadow_only.begin(), d.shadow_only.end());
      const GLuint vbo = l == static_cast<size_t>(DetailLevel::impostor) ? m.species[si].impostor.instance_vbo
                                                                         : m.species[si].levels[l].instance_vbo;
      glBindBuffer(GL_ARRAY_BUFFER, vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(recs.size() * sizeof(InstanceRecord)), recs.data(), GL_STREAM_DRAW);
    }
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, m.frames_tb.texture);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_BUFFER, m.flutter_tb.texture);

  if (shadows) {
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
    m.draw_meshes(m.bark_depth, m.leaf_depth, false, depth_draw);
    m.bind_common(m.impostor_depth, light_vp, light_vp, camera.eye, false);
    m.draw_impostors(m.impostor_depth, false, light_eye);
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
  m.draw_meshes(m.bark, m.leaf, true, draw);
  if (draw.leaves || draw.bark) {
    m.bind_common(m.impostor, view_proj, light_vp, camera.eye, shadows);
    m.draw_impostors(m.impostor, true, camera.eye);
  }
  if (draw.wireframe) glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  if (draw.skeleton) {
    glDisable(GL_DEPTH_TEST);
    m.bind_common(m.lines, view_proj, light_vp, camera.eye, false);
    m.lines.set("u_color", Vec3(1.0f, 0.55f, 0.1f));
    for (size_t si = 0; si < m.species.size(); ++si) {
      Species& sp = m.species[si];
      const size_t n = m.draws[si][0].color_count();
      if (n == 0 || sp.segment_count == 0) continue;
      glBindVertexArray(sp.line_vao);
      attrib_instance(sp.levels[0].instance_vbo, 1, 0);
      glDrawArraysInstanced(GL_LINES, 0, static_cast<GLsizei>(2 * sp.segment_count), static_cast<GLsizei>(n));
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

const char* detail_level_name(DetailLevel level) {
  switch (level) {
    case DetailLevel::full: return "full";
    case DetailLevel::lod1: return "lod1";
    case DetailLevel::lod2: return "lod2";
    case DetailLevel::impostor: return "impostor";
  }
  return "?";
}

namespace {

// Spreads the colours of covered texels (alpha > 0 in `mask`) into the uncovered ones next to
// them, a few texels deep, so mipmaps and bilinear filtering at the cut-out's edge do not pull
// in the black of empty texels.
void dilate(Image& img, const Image& mask, int passes) {
  const int w = img.width, h = img.height, ch = img.channels;
  std::vector<uint8_t> filled(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) filled[static_cast<size_t>(y) * w + x] = mask.at(x, y)[3] > 0;
  for (int p = 0; p < passes; ++p) {
    std::vector<uint8_t> next = filled;
    Image out = img;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (filled[static_cast<size_t>(y) * w + x]) continue;
        int sum[4] = {0, 0, 0, 0}, n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int sx = x + dx, sy = y + dy;
            if (sx < 0 || sy < 0 || sx >= w || sy >= h || !filled[static_cast<size_t>(sy) * w + sx]) continue;
            for (int c = 0; c < std::min(ch, 3); ++c) sum[c] += img.at(sx, sy)[c];
            ++n;
          }
        if (n == 0) continue;
        for (int c = 0; c < std::min(ch, 3); ++c) out.at(x, y)[c] = static_cast<uint8_t>((sum[c] + n / 2) / n);
        next[static_cast<size_t>(y) * w + x] = 1;
      }
    img = std::move(out);
    filled.swap(next);
  }
}

}  // namespace

// The impostor atlas of a species: its full-detail mesh in the rest pose, unlit, drawn by the
// same bark and leaf shaders (u_mode 1, 2, 3: albedo, normal + sky, depth + leafness) from
// `views` azimuths into one row of cells, single-sampled and alpha-tested, read back.
void Renderer::Impl::bake_impostor(Species& sp) {
  ImpostorLevel& imp = sp.impostor;
  const Skeleton& sk = sp.tree.skeleton;
  const int views = options.impostor_views, ch = options.impostor_size;
  const Bounds& b = sp.rest_bounds;
  float max_leaf = 0.0f, hw = 0.05f;
  for (float s : sp.tree.leaves.size) max_leaf = std::max(max_leaf, s);
  for (size_t i = 0; i < sk.size(); ++i) {
    const Vec3 p = sk.base[i], q = sk.tip(i);
    hw = std::max(hw, std::max(std::hypot(p.x, p.y), std::hypot(q.x, q.y)) + sk.radius_base[i] + max_leaf);
  }
  const float height = std::max(b.hi.z - b.lo.z, 0.01f);
  const int cw = std::clamp(4 * static_cast<int>(std::lround(static_cast<float>(ch) * 2.0f * hw / height / 4.0f)), 8, 2 * ch);
  const int aw = views * cw;
  GLint max_tex = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_tex);
  if (aw > max_tex)
    throw RuntimeError("impostor atlas " + std::to_string(aw) + " pixels wide exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(max_tex) +
                       "; use fewer impostor views or a smaller impostor size");

  GLuint fbo = 0, color = 0, depth = 0;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &color);
  glBindRenderbuffer(GL_RENDERBUFFER, color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, aw, ch);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glGenRenderbuffers(1, &depth);
  glBindRenderbuffer(GL_RENDERBUFFER, depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, aw, ch);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RuntimeError("OpenGL: the impostor atlas framebuffer is incomplete");

  // The rest pose: identity skinning for every segment, one instance, no flutter.
  std::vector<Vec4> rest;
  rest.reserve(3 * sk.size());
  for (size_t i = 0; i < sk.size(); ++i) append_skin(rest, Mat4(1.0f), sk, nullptr, i);
  frames_tb.upload(rest);
  const InstanceRecord one{};
  MeshLevel& lv = sp.levels[0];
  glBindBuffer(GL_ARRAY_BUFFER, lv.instance_vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof one, &one, GL_STREAM_DRAW);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, frames_tb.texture);

  const size_t si = static_cast<size_t>(&sp - species.data());
  // Baking may happen in the middle of render()'s choice of levels: keep its draws aside.
  std::vector<std::array<LevelDraws, kDetailLevels>> saved = std::move(draws);
  draws.assign(species.size(), {});
  draws[si][0].both.push_back(one);

  const float zc = 0.5f * (b.lo.z + b.hi.z), dist = 2.0f * hw + 1.0f;
  const RenderStats keep = stats;
  Image images[3];
  glDisable(GL_MULTISAMPLE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  for (int mode = 1; mode <= 3; ++mode) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, aw, ch);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    for (int k = 0; k < views; ++k) {
      const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(views);
      const Vec3 dir(std::cos(a), std::sin(a), 0.0f), c(0.0f, 0.0f, zc);
      const Mat4 vp = glm::ortho(-hw, hw, -0.5f * height, 0.5f * height, dist - hw, dist + hw) * glm::lookAt(c + dir * dist, c, kUp);
      glViewport(k * cw, 0, cw, ch);
      bind_common(bark, vp, vp, c + dir * dist, false);
      bark.set("u_mode", mode);
      bind_common(leaf, vp, vp, c + dir * dist, false);
      leaf.set("u_mode", mode);
      DrawOptions d;
      draw_meshes(bark, leaf, false, d);  // "shadow" range: the one record, no alpha-to-coverage
    }
    Image img(aw, ch, 4);
    std::vector<uint8_t> raw(img.pixels.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, aw, ch, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    const size_t row = static_cast<size_t>(aw) * 4;
    for (int y = 0; y < ch; ++y) std::memcpy(img.at(0, y), &raw[static_cast<size_t>(ch - 1 - y) * row], row);
    images[mode - 1] = std::move(img);
  }
  bark.use();
  bark.set("u_mode", 0);
  leaf.use();
  leaf.set("u_mode", 0);
  stats = keep;
  draws = std::move(saved);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &color);
  glDeleteRenderbuffers(1, &depth);

  // Coverage into every image's alpha (the normal image keeps the sky in its alpha), then the
  // colours spread past the outline for filtering.
  Image& col = images[0];
  Image& nrm = images[1];
  Image& dep = images[2];
  for (size_t i = 3; i < col.pixels.size(); i += 4) {
    const uint8_t cov = col.pixels[i] > 127 ? 255 : 0;
    col.pixels[i] = cov;
    dep.pixels[i] = cov;
    if (!cov) nrm.pixels[i] = 0;
  }
  const Image mask = col;
  dilate(col, mask, 4);
  dilate(nrm, mask, 4);
  dilate(dep, mask, 4);

  imp.atlas.views = views;
  imp.atlas.cell_width = cw;
  imp.atlas.cell_height = ch;
  imp.atlas.half_width_m = hw;
  imp.atlas.bottom_m = b.lo.z;
  imp.atlas.height_m = height;
  imp.atlas.color = col;
  imp.atlas.normal = nrm;
  imp.atlas.depth = dep;
  imp.color = upload_texture(col, false, true);
  imp.normal = upload_texture(nrm, false);
  imp.depth = upload_texture(dep, false);
  // Coarse mipmaps would mix neighbouring views: stop at an eighth of a cell.
  for (GLuint t : {imp.color, imp.normal, imp.depth}) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 3);
  }

  // The card: two vertices per row (x = -1, 1; y = the row), rows joined by two triangles.
  std::vector<Vec2> verts;
  std::vector<uint32_t> idx;
  for (int r = 0; r <= kImpostorRows; ++r) {
    verts.emplace_back(-1.0f, static_cast<float>(r));
    verts.emplace_back(1.0f, static_cast<float>(r));
  }
  for (uint32_t r = 0; r < static_cast<uint32_t>(kImpostorRows); ++r) {
    const uint32_t a = 2 * r;
    idx.insert(idx.end(), {a, a + 1, a + 3, a, a + 3, a + 2});
  }
  glGenVertexArrays(1, &imp.vao);
  glBindVertexArray(imp.vao);
  glGenBuffers(1, &imp.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, imp.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vec2)), verts.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vec2), nullptr);
  glGenBuffers(1, &imp.instance_vbo);
  attrib_instance(imp.instance_vbo, 1);
  glGenBuffers(1, &imp.ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, imp.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(uint32_t)), idx.data(), GL_STATIC_DRAW);
  imp.index_count = static_cast<GLsizei>(idx.size());
  glBindVertexArray(0);
  imp.baked = true;
  check_gl("impostor bake");
}

const ImpostorAtlas& Renderer::impostor_atlas(size_t species) {
  auto& m = *impl_;
  TREESWAY_CHECK(species < m.species.size(), "species " + std::to_string(species));
  if (!m.species[species].impostor.baked) m.bake_impostor(m.species[species]);
  return m.species[species].impostor.atlas;
}

ImpostorAtlas bake_impostor_atlas(const Tree& tree, const Mesh& bark, const Mesh& leaf_model, const SpeciesLook& look,
                                  const RendererOptions& options) {
  RendererOptions o = options;
  o.width = o.height = 16;
  o.msaa_samples = 1;
  o.shadow_map_size = 0;
  Renderer r(o);
  return r.impostor_atlas(r.add_species(tree, bark, leaf_model, look));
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
