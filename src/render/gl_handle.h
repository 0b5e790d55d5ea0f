// Move-only owners of OpenGL object names (internal header): each deletes its name when it goes
// out of scope or is overwritten, so no name is deleted by hand and none leaks when a throw
// leaves a half-built object. A context must be current wherever a handle is made, reset or
// destroyed (as for every GL call of the renderer).
#pragma once

#include <epoxy/gl.h>

#include <utility>

namespace treesway::render::gl {

/// Owns one GL name (0: none). `Kind` says how names of that kind are deleted.
template <class Kind>
class Handle {
 public:
  Handle() = default;
  /// Takes ownership of `name` (0: none).
  explicit Handle(GLuint name) noexcept : name_(name) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : name_(std::exchange(o.name_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      name_ = std::exchange(o.name_, 0);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  /// A fresh name of this kind (glGen* / glCreate*).
  static Handle generate() { return Handle(Kind::generate()); }

  GLuint get() const noexcept { return name_; }
  explicit operator bool() const noexcept { return name_ != 0; }
  /// Deletes the name held (if any) and holds `name` instead.
  void reset(GLuint name = 0) noexcept {
    if (name_) Kind::destroy(name_);
    name_ = name;
  }

 private:
  GLuint name_ = 0;
};

struct BufferKind {
  static GLuint generate() { GLuint n = 0; glGenBuffers(1, &n); return n; }
  static void destroy(GLuint n) { glDeleteBuffers(1, &n); }
};
struct TextureKind {
  static GLuint generate() { GLuint n = 0; glGenTextures(1, &n); return n; }
  static void destroy(GLuint n) { glDeleteTextures(1, &n); }
};
struct VertexArrayKind {
  static GLuint generate() { GLuint n = 0; glGenVertexArrays(1, &n); return n; }
  static void destroy(GLuint n) { glDeleteVertexArrays(1, &n); }
};
struct FramebufferKind {
  static GLuint generate() { GLuint n = 0; glGenFramebuffers(1, &n); return n; }
  static void destroy(GLuint n) { glDeleteFramebuffers(1, &n); }
};
struct RenderbufferKind {
  static GLuint generate() { GLuint n = 0; glGenRenderbuffers(1, &n); return n; }
  static void destroy(GLuint n) { glDeleteRenderbuffers(1, &n); }
};
struct ProgramKind {
  static GLuint generate() { return glCreateProgram(); }
  static void destroy(GLuint n) { glDeleteProgram(n); }
};
/// Shaders have a type: make them with `Shader(glCreateShader(type))`.
struct ShaderKind {
  static void destroy(GLuint n) { glDeleteShader(n); }
};

using Buffer = Handle<BufferKind>;
using Texture = Handle<TextureKind>;
using VertexArray = Handle<VertexArrayKind>;
using Framebuffer = Handle<FramebufferKind>;
using Renderbuffer = Handle<RenderbufferKind>;
using Program = Handle<ProgramKind>;
using Shader = Handle<ShaderKind>;

}  // namespace treesway::render::gl
