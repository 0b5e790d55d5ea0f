// The headless context really renders: an OpenGL 3.3+ core context, a framebuffer cleared to
// a colour reads back that colour, and a triangle drawn with a minimal shader covers the
// pixels inside it and no others.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "treesway/render/egl_context.h"

namespace {

treesway::render::EglContext& context() {
  static treesway::render::EglContext ctx;
  return ctx;
}

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    ADD_FAILURE() << "shader: " << log;
  }
  return s;
}

// A 64 x 64 RGBA8 framebuffer of its own (the context is surfaceless).
struct Target {
  static constexpr int kSize = 64;
  GLuint fbo = 0, rbo = 0;
  Target() {
    glGenRenderbuffers(1, &rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kSize, kSize);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo);
    glViewport(0, 0, kSize, kSize);
  }
  ~Target() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &rbo);
  }
  std::array<uint8_t, 4> pixel(int x, int y) const {  // x, y from the bottom left, as GL counts
    std::array<uint8_t, 4> p{};
    glReadPixels(x, y, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, p.data());
    return p;
  }
};

TEST(GlContext, IsCoreProfile33OrNewer) {
  context();
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 33) << context().description();
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT) << "not a core profile: " << context().description();
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST(GlContext, ClearColourReadsBack) {
  context();
  Target t;
  ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  glClearColor(0.2f, 0.4f, 0.6f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  for (auto [x, y] : {std::pair{0, 0}, std::pair{63, 63}, std::pair{31, 17}}) {
    const auto p = t.pixel(x, y);
    EXPECT_EQ(p[0], 51);
    EXPECT_EQ(p[1], 102);
    EXPECT_EQ(p[2], 153);
    EXPECT_EQ(p[3], 255);
  }
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST(GlContext, DrawnTriangleCoversItsPixelsOnly) {
  context();
  Target t;
  glClearColor(0.0f, 0.0f, 1.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  const GLuint vs = compile(GL_VERTEX_SHADER, R"(#version 330 core
layout(location = 0) in vec2 p;
void main() { gl_Position = vec4(p, 0.0, 1.0); })");
  const GLuint fs = compile(GL_FRAGMENT_SHADER, R"(#version 330 core
out vec4 colour;
void main() { colour = vec4(1.0, 0.0, 0.0, 1.0); })");
  const GLuint prog = glCreateProgram();
  glAttachShader(prog, vs);
  glAttachShader(prog, fs);
  glLinkProgram(prog);
  GLint linked = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &linked);
  ASSERT_TRUE(linked);
  // The lower-left half of the viewport: (-1,-1), (1,-1), (-1,1).
  const float verts[] = {-1.0f, -1.0f, 1.0f, -1.0f, -1.0f, 1.0f};
  GLuint vao = 0, vbo = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof verts, verts, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glUseProgram(prog);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glFinish();

  const std::array<uint8_t, 4> red{255, 0, 0, 255}, blue{0, 0, 255, 255};
  EXPECT_EQ(t.pixel(2, 2), red) << "inside, near the right angle";
  EXPECT_EQ(t.pixel(40, 10), red) << "inside, below the hypotenuse";
  EXPECT_EQ(t.pixel(61, 61), blue) << "outside, the far corner";
  EXPECT_EQ(t.pixel(10, 40), red) << "inside, left of the hypotenuse";
  EXPECT_EQ(t.pixel(45, 45), blue) << "outside, above the hypotenuse";
  // Every row: pixels left of the hypotenuse x + y < 63 red, right of it blue.
  std::vector<uint8_t> all(size_t(Target::kSize) * Target::kSize * 4);
  glReadPixels(0, 0, Target::kSize, Target::kSize, GL_RGBA, GL_UNSIGNED_BYTE, all.data());
  int wrong = 0;
  for (int y = 0; y < Target::kSize; ++y)
    for (int x = 0; x < Target::kSize; ++x) {
      if (x + y == 63) continue;  // on the edge: the rasterizer's tie rule decides
      const uint8_t* p = &all[(size_t(y) * Target::kSize + size_t(x)) * 4];
      const bool is_red = p[0] == 255 && p[2] == 0;
      wrong += is_red != (x + y < 63) ? 1 : 0;
    }
  EXPECT_EQ(wrong, 0);

  glDeleteBuffers(1, &vbo);
  glDeleteVertexArrays(1, &vao);
  glDeleteProgram(prog);
  glDeleteShader(vs);
  glDeleteShader(fs);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

}  // namespace
