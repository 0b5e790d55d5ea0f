// GL error checks and shader programs (render/shader_program.h).
#include "render/shader_program.h"

#include <cstdio>

#include "render/shaders.h"
#include "treesway/core/error.h"

namespace treesway::render {

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", e);
    throw RuntimeError(std::string("OpenGL error ") + buf + " in " + where);
  }
}

namespace {

gl::Shader compile(GLenum type, const std::string& src, const char* name) {
  gl::Shader s(glCreateShader(type));
  const char* p = src.c_str();
  glShaderSource(s.get(), 1, &p, nullptr);
  glCompileShader(s.get());
  GLint ok = 0;
  glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
    throw RuntimeError(std::string("shader ") + name + " does not compile: " + log);
  }
  return s;
}

}  // namespace

ShaderProgram::ShaderProgram(const std::string& vs, const std::string& fs, const char* name) {
  const std::string head = "#version 330 core\n";
  gl::Program id = gl::Program::generate();
  {
    // The shaders only need to live until the link: a program keeps what it linked.
    const gl::Shader v = compile(GL_VERTEX_SHADER, head + glsl::kFrames + glsl::kLighting + vs, name);
    const gl::Shader f = compile(GL_FRAGMENT_SHADER, head + glsl::kDither + glsl::kLighting + fs, name);
    glAttachShader(id.get(), v.get());
    glAttachShader(id.get(), f.get());
    glLinkProgram(id.get());
  }
  GLint ok = 0;
  glGetProgramiv(id.get(), GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(id.get(), sizeof log, nullptr, log);
    throw RuntimeError(std::string("shader program ") + name + " does not link: " + log);
  }
  id_ = std::move(id);
}

GLint ShaderProgram::loc(const char* name) {
  auto it = loc_.find(name);
  if (it != loc_.end()) return it->second;
  const GLint l = glGetUniformLocation(id_.get(), name);
  loc_.emplace(name, l);
  return l;
}

}  // namespace treesway::render
