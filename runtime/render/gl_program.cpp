#include "render/gl_program.hpp"

#include <utility>
#include <vector>

#include "berann_shaders.hpp"

namespace berann {

GlProgram::~GlProgram() {
  if (id_) glDeleteProgram(id_);
}

GlProgram& GlProgram::operator=(GlProgram&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteProgram(id_);
    id_ = o.id_;
    o.id_ = 0;
  }
  return *this;
}

std::string_view embedded_shader(std::string_view name) {
  for (const auto& s : shaders::kAll)
    if (s.name == name) return s.text;
  return {};
}

std::string gl_error_name(GLenum code) {
  switch (code) {
    case GL_NO_ERROR:
      return "GL_NO_ERROR";
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "GL error " + std::to_string(code);
  }
}

namespace {
thread_local const ShaderSourceOverride* t_override = nullptr;
}  // namespace

ShaderSourceOverride::ShaderSourceOverride(std::string n, std::string t)
    : name(std::move(n)), text(std::move(t)), previous(t_override) {
  t_override = this;
}
ShaderSourceOverride::~ShaderSourceOverride() {
  t_override = previous;
}

namespace {
std::string_view shader_source(std::string_view name) {
  for (const ShaderSourceOverride* o = t_override; o != nullptr; o = o->previous)
    if (o->name == name) return o->text;
  return embedded_shader(name);
}

Result<GLuint> compile(GLenum stage, std::string_view name, std::string_view defines) {
  const std::string_view text = shader_source(name);
  if (text.empty()) return Error{"shader " + std::string(name) + " is not embedded"};
  // The defines after the #version line (which must come first), then the source's line
  // numbers again for the driver's log.
  const std::size_t eol = text.find('\n');
  const std::size_t head = eol == std::string_view::npos ? text.size() : eol + 1;
  const std::string middle = defines.empty() ? std::string() : std::string(defines) + "#line 2\n";
  const char* parts[] = {text.data(), middle.data(), text.data() + head};
  const GLint lengths[] = {static_cast<GLint>(head), static_cast<GLint>(middle.size()),
                           static_cast<GLint>(text.size() - head)};
  GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 3, parts, lengths);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint log_len = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &log_len);
    std::vector<char> log(std::size_t(std::max(log_len, 1)), '\0');
    glGetShaderInfoLog(shader, log_len, nullptr, log.data());
    glDeleteShader(shader);
    return Error{"glCompileShader(" + std::string(name) + "): " + log.data()};
  }
  return shader;
}
}  // namespace

std::string shader_defines(unsigned mask, std::span<const char* const> names) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k)
    if ((mask >> k) & 1u) out += std::string("#define ") + names[k] + " 1\n";
  return out;
}

Result<GlProgram> build_program(std::string_view vertex_name, std::string_view fragment_name,
                                std::string_view defines) {
  auto vs = compile(GL_VERTEX_SHADER, vertex_name, defines);
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, fragment_name, defines);
  if (!fs) {
    glDeleteShader(*vs);
    return fs.error();
  }
  GlProgram program(glCreateProgram());
  glAttachShader(program.id(), *vs);
  glAttachShader(program.id(), *fs);
  glLinkProgram(program.id());
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint log_len = 0;
    glGetProgramiv(program.id(), GL_INFO_LOG_LENGTH, &log_len);
    std::vector<char> log(std::size_t(std::max(log_len, 1)), '\0');
    glGetProgramInfoLog(program.id(), log_len, nullptr, log.data());
    return Error{"glLinkProgram(" + std::string(vertex_name) + " + " + std::string(fragment_name) +
                 "): " + log.data()};
  }
  return program;
}

GLuint gen_nearest_texture() {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

}  // namespace berann
