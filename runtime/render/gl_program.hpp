// Compiling and linking GLES 3.0 programs from the embedded shaders, with errors that name
// the shader and carry the driver's log. Requires a current context.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include <GLES3/gl3.h>

#include <berann/core/result.hpp>

namespace berann {

// An owned GL program name; deletes on destruction.
class GlProgram {
 public:
  GlProgram() = default;
  explicit GlProgram(GLuint id) : id_(id) {}
  ~GlProgram();
  GlProgram(GlProgram&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  GlProgram& operator=(GlProgram&& o) noexcept;
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;
  GLuint id() const { return id_; }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

// vertex_name/fragment_name are the shader file names (for messages and the embedded table).
// `defines` ("#define NAME 1\n" lines) go after each stage's #version line: the variants of one
// source (shader_defines).
Result<GlProgram> build_program(std::string_view vertex_name, std::string_view fragment_name,
                                std::string_view defines = {});
// "#define NAME 1\n" for each name whose bit is set in `mask` (bit k: names[k]).
std::string shader_defines(unsigned mask, std::span<const char* const> names);
// Source of an embedded shader by file name, or an empty view.
std::string_view embedded_shader(std::string_view name);
// Test seam: while one is alive, compiling the named shader on this thread uses `text`
// instead of the embedded source (a shader that fails to compile, on a working driver).
class ShaderSourceOverride {
 public:
  ShaderSourceOverride(std::string name, std::string text);
  ~ShaderSourceOverride();
  ShaderSourceOverride(const ShaderSourceOverride&) = delete;
  ShaderSourceOverride& operator=(const ShaderSourceOverride&) = delete;
  const std::string name, text;
  const ShaderSourceOverride* const previous;  // the one it hides, if any
};
// A new 2D texture bound to GL_TEXTURE_2D, sampled texel for texel: nearest filtering, clamped
// at the edges, no storage yet (the caller's glTexImage2D gives it its format and size).
GLuint gen_nearest_texture();
// "GL_INVALID_OPERATION" etc.
std::string gl_error_name(GLenum code);

}  // namespace berann
