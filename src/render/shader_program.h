// GL error checks and linked shader programs of the renderer (internal header).
#pragma once

#include <string>
#include <unordered_map>

#include "render/gl_handle.h"
#include "treesway/core/math.h"

namespace treesway::render {

/// Throws RuntimeError naming `where` if GL has recorded an error.
void check_gl(const char* where);

/// A linked program (the shared GLSL of render/shaders.h prepended to its vertex and fragment
/// sources) with its uniform locations looked up once by name.
class ShaderProgram {
 public:
  ShaderProgram() = default;
  /// Compiles and links; throws RuntimeError with the driver's log (naming `name`) on failure.
  ShaderProgram(const std::string& vs, const std::string& fs, const char* name);

  void use() const { glUseProgram(id_.get()); }
  GLint loc(const char* name);
  void set(const char* n, int v) { glUniform1i(loc(n), v); }
  void set(const char* n, float v) { glUniform1f(loc(n), v); }
  void set(const char* n, Vec2 v) { glUniform2f(loc(n), v.x, v.y); }
  void set(const char* n, Vec3 v) { glUniform3f(loc(n), v.x, v.y, v.z); }
  void set(const char* n, const Mat4& m) { glUniformMatrix4fv(loc(n), 1, GL_FALSE, &m[0][0]); }

 private:
  gl::Program id_;
  std::unordered_map<std::string, GLint> loc_;
};

}  // namespace treesway::render
