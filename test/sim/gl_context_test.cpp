#include "palace/sim/gl_context.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

namespace palace::sim {
namespace {

// Draws a triangle over a cleared 64×48 framebuffer object and reads it back.
void RenderAndCheck(GlContext& context) {
  const GlFunctions& gl = context.gl();
  constexpr int kW = 64, kH = 48;
  GLuint fbo = 0, colour = 0, depth = 0;
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.GenRenderbuffers(1, &colour);
  gl.BindRenderbuffer(GL_RENDERBUFFER, colour);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kW, kH);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  gl.GenRenderbuffers(1, &depth);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, kW, kH);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  ASSERT_EQ(gl.CheckFramebufferStatus(GL_FRAMEBUFFER),
            static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));

  const char* vs =
      "#version 330 core\nlayout(location = 0) in vec2 p;\n"
      "void main() { gl_Position = vec4(p, 0.0, 1.0); }\n";
  const char* fs =
      "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0, 0.0, 0.0, 1.0); }\n";
  GLuint program = gl.CreateProgram();
  for (auto [type, source] : {std::pair{GL_VERTEX_SHADER, vs}, std::pair{GL_FRAGMENT_SHADER, fs}}) {
    GLuint shader = gl.CreateShader(static_cast<GLenum>(type));
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = 0;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    ASSERT_EQ(ok, GL_TRUE);
    gl.AttachShader(program, shader);
    gl.DeleteShader(shader);
  }
  gl.LinkProgram(program);
  GLint linked = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
  ASSERT_EQ(linked, GL_TRUE);

  // A triangle over the left half of the image (x from -1 to 0 in clip space).
  const float triangle[] = {-1.0f, -1.0f, 0.0f, -1.0f, -1.0f, 1.0f};
  GLuint vao = 0, vbo = 0;
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(1, &vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  gl.BufferData(GL_ARRAY_BUFFER, sizeof(triangle), triangle, GL_STATIC_DRAW);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl.EnableVertexAttribArray(0);

  gl.Viewport(0, 0, kW, kH);
  gl.ClearColor(0.25f, 0.5f, 0.75f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.UseProgram(program);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.Finish();
  std::vector<unsigned char> pixels(kW * kH * 4);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, kW, kH, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
  auto at = [&](int x, int y, int c) {
    return pixels[static_cast<std::size_t>((y * kW + x) * 4 + c)];
  };
  // Inside the triangle (bottom-left in GL's rows): red.
  EXPECT_EQ(at(4, 4, 0), 255);
  EXPECT_EQ(at(4, 4, 1), 0);
  // The right half: the clear colour.
  EXPECT_NEAR(at(50, 30, 0), 64, 1);
  EXPECT_NEAR(at(50, 30, 1), 128, 1);
  EXPECT_NEAR(at(50, 30, 2), 191, 1);

  gl.DeleteBuffers(1, &vbo);
  gl.DeleteVertexArrays(1, &vao);
  gl.DeleteProgram(program);
  gl.DeleteRenderbuffers(1, &colour);
  gl.DeleteRenderbuffers(1, &depth);
  gl.DeleteFramebuffers(1, &fbo);
}

class GlContextTest : public ::testing::TestWithParam<GlBackend> {};

TEST_P(GlContextTest, RendersIntoAFramebufferWithNoDisplay) {
  auto context = GlContext::Create(GetParam());
  ASSERT_TRUE(context) << context.error().message;
  EXPECT_EQ((*context)->backend(), GetParam());
  EXPECT_FALSE((*context)->renderer().empty());
  EXPECT_FALSE((*context)->version().empty());
  RenderAndCheck(**context);
}

INSTANTIATE_TEST_SUITE_P(Backends, GlContextTest,
                         ::testing::Values(GlBackend::kEgl, GlBackend::kOsmesa),
                         [](const auto& test_info) {
                           return std::string(ToString(test_info.param));
                         });

TEST(GlContext, AutoPicksAWorkingBackend) {
  auto context = GlContext::Create();
  ASSERT_TRUE(context) << context.error().message;
  EXPECT_NE((*context)->backend(), GlBackend::kAuto);
}

TEST(GlContext, BadArgumentsGiveClearErrors) {
  auto tiny = GlContext::Create(GlBackend::kAuto, 0, 10);
  ASSERT_FALSE(tiny);
  EXPECT_NE(tiny.error().message.find("0x10"), std::string::npos);
  auto parsed = ParseGlBackend("vulkan");
  ASSERT_FALSE(parsed);
  EXPECT_NE(parsed.error().message.find("'vulkan'"), std::string::npos);
  ::setenv("PALACE_GL_BACKEND", "directx", 1);
  auto from_env = GlContext::Create();
  ::unsetenv("PALACE_GL_BACKEND");
  ASSERT_FALSE(from_env);
  EXPECT_NE(from_env.error().message.find("PALACE_GL_BACKEND"), std::string::npos);
}

}  // namespace
}  // namespace palace::sim
