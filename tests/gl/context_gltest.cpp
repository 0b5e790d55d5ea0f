// The headless context really renders: an OpenGL 3.3+ core context, a framebuffer cleared to
// a colour reads back that colour, and a triangle drawn with a minimal shader covers the
// pixels inside it and no others; gl::Handle deletes the names it owns, and only those.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "render/gl_handle.h"
#include "treesway/render/egl_context.h"

namespace {

namespace gl = treesway::render::gl;

treesway::render::EglContext& context() {
  static treesway::render::EglContext ctx;
  return ctx;
}

gl::Shader compile(GLenum type, const char* src) {
  gl::Shader s(glCreateShader(type));
  glShaderSource(s.get(), 1, &src, nullptr);
  glCompileShader(s.get());
  GLint ok = 0;
  glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
    ADD_FAILURE() << "shader: " << log;
  }
  return s;
}

// A 64 x 64 RGBA8 framebuffer of its own (the context is surfaceless).
struct Target {
  static constexpr int kSize = 64;
  gl::Renderbuffer rbo = gl::Renderbuffer::generate();
  gl::Framebuffer fbo = gl::Framebuffer::generate();
  Target() {
    glBindRenderbuffer(GL_RENDERBUFFER, rbo.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kSize, kSize);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo.get());
    glViewport(0, 0, kSize, kSize);
  }
  ~Target() { glBindFramebuffer(GL_FRAMEBUFFER, 0); }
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
  {  // the GL objects are deleted (gl:: handles) before the last error check
    Target t;
    glClearColor(0.0f, 0.0f, 1.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    const gl::Shader vs = compile(GL_VERTEX_SHADER, R"(#version 330 core
layout(location = 0) in vec2 p;
void main() { gl_Position = vec4(p, 0.0, 1.0); })");
    const gl::Shader fs = compile(GL_FRAGMENT_SHADER, R"(#version 330 core
out vec4 colour;
void main() { colour = vec4(1.0, 0.0, 0.0, 1.0); })");
    const gl::Program prog = gl::Program::generate();
    glAttachShader(prog.get(), vs.get());
    glAttachShader(prog.get(), fs.get());
    glLinkProgram(prog.get());
    GLint linked = 0;
    glGetProgramiv(prog.get(), GL_LINK_STATUS, &linked);
    ASSERT_TRUE(linked);
    // The lower-left half of the viewport: (-1,-1), (1,-1), (-1,1).
    const float verts[] = {-1.0f, -1.0f, 1.0f, -1.0f, -1.0f, 1.0f};
    const gl::VertexArray vao = gl::VertexArray::generate();
    glBindVertexArray(vao.get());
    const gl::Buffer vbo = gl::Buffer::generate();
    glBindBuffer(GL_ARRAY_BUFFER, vbo.get());
    glBufferData(GL_ARRAY_BUFFER, sizeof verts, verts, GL_STATIC_DRAW);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glUseProgram(prog.get());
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
    glUseProgram(0);
    glBindVertexArray(0);
  }
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

// gl::Handle (src/render/gl_handle.h) deletes its name when dropped or overwritten, and a
// move hands the name over without deleting it.
TEST(GlHandle, DeletesOnDropAndOverwriteAndMovesOwnership) {
  context();
  GLuint first = 0, second = 0;
  {
    gl::Buffer a = gl::Buffer::generate();
    first = a.get();
    glBindBuffer(GL_ARRAY_BUFFER, first);  // a name is a buffer object once bound
    ASSERT_TRUE(glIsBuffer(first));
    gl::Buffer b = std::move(a);
    EXPECT_EQ(a.get(), 0u);
    EXPECT_EQ(b.get(), first);
    EXPECT_TRUE(glIsBuffer(first)) << "a move must not delete";
    b = gl::Buffer::generate();  // overwriting deletes the name held
    second = b.get();
    glBindBuffer(GL_ARRAY_BUFFER, second);
    EXPECT_FALSE(glIsBuffer(first));
    EXPECT_TRUE(glIsBuffer(second));
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  }
  EXPECT_FALSE(glIsBuffer(second)) << "dropping the handle must delete its name";
  {
    const gl::Texture t = gl::Texture::generate();
    glBindTexture(GL_TEXTURE_2D, t.get());
    first = t.get();
    EXPECT_TRUE(glIsTexture(first));
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  EXPECT_FALSE(glIsTexture(first));
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

}  // namespace
