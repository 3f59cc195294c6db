// The only file of shview that talks to OpenGL through the loader (libepoxy). See gl.h.
#include "gl.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cstring>

namespace shview::gl {

namespace {

void delete_program(uint32_t id) { glDeleteProgram(id); }
void delete_buffer(uint32_t id) { glDeleteBuffers(1, &id); }
void delete_texture(uint32_t id) { glDeleteTextures(1, &id); }
void delete_framebuffer(uint32_t id) { glDeleteFramebuffers(1, &id); }
void delete_renderbuffer(uint32_t id) { glDeleteRenderbuffers(1, &id); }

/// A 2D texture of one level, clamped at its edges, sampled with `filter` (GL_NEAREST or GL_LINEAR).
Handle make_texture_2d(GLenum internal_format, int width, int height, GLint filter) {
  GLuint t = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &t);
  glTextureStorage2D(t, 1, internal_format, width, height);
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, filter);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, filter);
  glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return Handle(t, delete_texture);
}

/// A framebuffer drawing into `color` (colour attachment 0) and the depth renderbuffer `depth`.
/// Throws GlError naming `what` when the GL calls it incomplete.
Handle make_framebuffer(GLuint color, GLuint depth, const std::string& what) {
  GLuint fbo = 0;
  glCreateFramebuffers(1, &fbo);
  Handle h(fbo, delete_framebuffer);
  glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, color, 0);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) throw GlError(what + " is incomplete");
  return h;
}

std::string legend(const std::vector<ShaderPiece>& pieces) {
  std::string s = "  (GLSL source-string numbers: ";
  for (size_t i = 0; i < pieces.size(); ++i) s += (i ? ", " : "") + std::to_string(i) + " = " + pieces[i].name;
  return s + ")";
}

GLuint compile(GLenum stage, const std::string& program_name, const std::vector<ShaderPiece>& pieces) {
  // Every piece after the first starts with "#line 1 <index>" so that the log's "<index>:<line>"
  // points into the right file.
  std::vector<std::string> texts;
  for (size_t i = 0; i < pieces.size(); ++i)
    texts.push_back(i == 0 ? pieces[i].text : "#line 1 " + std::to_string(i) + "\n" + pieces[i].text + "\n");
  std::vector<const char*> ptrs;
  for (const auto& t : texts) ptrs.push_back(t.c_str());
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, static_cast<GLsizei>(ptrs.size()), ptrs.data(), nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::max(len, 1), '\0');
    glGetShaderInfoLog(shader, len, nullptr, log.data());
    glDeleteShader(shader);
    const std::string last = pieces.empty() ? "?" : pieces.back().name;
    throw GlError(last + ": " + (stage == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader of '" + program_name +
                  "' does not compile:\n" + log.c_str() + legend(pieces));
  }
  return shader;
}

}  // namespace

ContextInfo context_info() {
  ContextInfo info;
  info.vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
  info.renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  info.version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &info.max_texture_3d);
  GLint64 block = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &block);
  info.max_storage_block_bytes = block;
  if (epoxy_gl_version() < 45)
    throw GlError("OpenGL 4.5 is needed, the context is " + info.version + " (" + info.renderer + ")");
  return info;
}

Program::Program(const std::string& name, const std::vector<ShaderPiece>& vertex, const std::vector<ShaderPiece>& fragment) {
  const GLuint vs = compile(GL_VERTEX_SHADER, name, vertex);
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, name, fragment);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::max(len, 1), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw GlError("program '" + name + "' does not link:\n" + log.c_str());
  }
  program_ = Handle(p, delete_program);
}

void Program::use() const { glUseProgram(program_.id()); }
void Program::set(const char* n, int v) const { glProgramUniform1i(program_.id(), glGetUniformLocation(program_.id(), n), v); }
void Program::set(const char* n, float v) const { glProgramUniform1f(program_.id(), glGetUniformLocation(program_.id(), n), v); }
void Program::set_vec2(const char* n, const float* v) const {
  glProgramUniform2fv(program_.id(), glGetUniformLocation(program_.id(), n), 1, v);
}
void Program::set_vec3(const char* n, const float* v) const {
  glProgramUniform3fv(program_.id(), glGetUniformLocation(program_.id(), n), 1, v);
}
void Program::set_ivec2(const char* n, const int* v) const {
  glProgramUniform2iv(program_.id(), glGetUniformLocation(program_.id(), n), 1, v);
}
void Program::set_ivec3(const char* n, const int* v) const {
  glProgramUniform3iv(program_.id(), glGetUniformLocation(program_.id(), n), 1, v);
}
void Program::set_mat4(const char* n, const float* m) const {
  glProgramUniformMatrix4fv(program_.id(), glGetUniformLocation(program_.id(), n), 1, GL_FALSE, m);
}
void Program::set_floats(const char* n, const float* v, int count) const {
  glProgramUniform1fv(program_.id(), glGetUniformLocation(program_.id(), n), count, v);
}

StorageBuffer::StorageBuffer(const void* data, size_t bytes) {
  GLuint b = 0;
  glCreateBuffers(1, &b);
  // A zero-sized store is not allowed; keep one word so that binding works for empty arrays.
  const uint32_t dummy = 0;
  glNamedBufferStorage(b, static_cast<GLsizeiptr>(std::max<size_t>(bytes, 4)), bytes ? data : &dummy, 0);
  buffer_ = Handle(b, delete_buffer);
}

void StorageBuffer::bind(int binding) const { glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, buffer_.id()); }

Texture3D::Texture3D(int width, int height, int depth, int channels, const float* data) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_size);
  if (width > max_size || height > max_size || depth > max_size)
    throw GlError("a 3D texture of " + std::to_string(width) + "x" + std::to_string(height) + "x" + std::to_string(depth) +
                  " exceeds this GL's limit of " + std::to_string(max_size));
  const GLenum internal = channels == 1 ? GL_R32F : channels == 2 ? GL_RG32F : channels == 3 ? GL_RGB32F : GL_RGBA32F;
  const GLenum format = channels == 1 ? GL_RED : channels == 2 ? GL_RG : channels == 3 ? GL_RGB : GL_RGBA;
  GLuint t = 0;
  glCreateTextures(GL_TEXTURE_3D, 1, &t);
  glTextureStorage3D(t, 1, internal, width, height, depth);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage3D(t, 0, 0, 0, 0, width, height, depth, format, GL_FLOAT, data);
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  texture_ = Handle(t, delete_texture);
}

void Texture3D::bind(int unit) const { glBindTextureUnit(unit, texture_.id()); }

RenderTarget::RenderTarget(int width, int height, Format format, Filter filter) : width_(width), height_(height), format_(format) {
  GLuint depth = 0;
  glCreateRenderbuffers(1, &depth);
  glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT32F, width, height);
  depth_ = Handle(depth, delete_renderbuffer);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  color_ = make_texture_2d(format == Format::Float ? GL_RGBA32F : GL_RGBA8, width, height, filter == Filter::Linear ? GL_LINEAR : GL_NEAREST);
  fbo_ = make_framebuffer(color_.id(), depth, "the offscreen framebuffer of " + size);
  if (format != Format::Float) return;
  // The face-id layer: its own framebuffer over the same depth, so that the shading pass, drawing
  // into the colour, reads the ids from a texture that is not attached to what it draws into.
  ids_ = make_texture_2d(GL_R32UI, width, height, GL_NEAREST);
  id_fbo_ = make_framebuffer(ids_.id(), depth, "the face-id framebuffer of " + size);
}

void RenderTarget::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
  glViewport(0, 0, width_, height_);
}

void RenderTarget::bind_color_texture(int unit) const { glBindTextureUnit(unit, color_.id()); }

void RenderTarget::bind_face_ids() const {
  if (!id_fbo_) throw GlError("a byte render target has no face-id layer");
  glBindFramebuffer(GL_FRAMEBUFFER, id_fbo_.id());
  glViewport(0, 0, width_, height_);
  const GLuint none = 0;
  glClearNamedFramebufferuiv(id_fbo_.id(), GL_COLOR, 0, &none);
}

void RenderTarget::bind_face_id_texture(int unit) const { glBindTextureUnit(unit, ids_.id()); }

std::vector<float> RenderTarget::read_float() const {
  std::vector<float> raw(size_t(width_) * height_ * 4), out(raw.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(color_.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(raw.size() * sizeof(float)), raw.data());
  const size_t row = size_t(width_) * 4;
  for (int y = 0; y < height_; ++y) std::memcpy(&out[size_t(y) * row], &raw[size_t(height_ - 1 - y) * row], row * sizeof(float));
  return out;
}

std::vector<uint8_t> RenderTarget::read_bytes() const {
  std::vector<uint8_t> raw(size_t(width_) * height_ * 4), out(raw.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(color_.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(raw.size()), raw.data());
  const size_t row = size_t(width_) * 4;
  for (int y = 0; y < height_; ++y) std::memcpy(&out[size_t(y) * row], &raw[size_t(height_ - 1 - y) * row], row);
  return out;
}

void bind_window_framebuffer(int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, width, height);
}

BoundFramebuffer bound_framebuffer() {
  BoundFramebuffer f;
  GLint id = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &id);
  f.id = static_cast<uint32_t>(id);
  glGetIntegerv(GL_VIEWPORT, f.viewport);
  return f;
}

void bind_framebuffer(const BoundFramebuffer& f) {
  glBindFramebuffer(GL_FRAMEBUFFER, f.id);
  glViewport(f.viewport[0], f.viewport[1], f.viewport[2], f.viewport[3]);
}

void clear(float r, float g, float b, float a) {
  glClearColor(r, g, b, a);
  glClearDepth(0.0);  // reversed depth: 0 is infinitely far
  glDepthMask(GL_TRUE);  // glClear obeys the write mask (the colour mask is never turned off)
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void set_state(Depth depth, Cull cull, bool blend) {
  // Reversed depth (1 at the near plane, 0 at infinity) in [0, 1] clip space: with a float depth
  // buffer it keeps ~1e-7 relative precision at every distance, so an emitter 0.5 mm under a
  // ceiling seen from 1 m does not fight with it.
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  if (depth == Depth::Off) {
    glDisable(GL_DEPTH_TEST);
  } else {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(depth == Depth::Covered ? GL_LESS : GL_GREATER);
  }
  glDepthMask(depth == Depth::Test ? GL_TRUE : GL_FALSE);
  if (cull == Cull::Back) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
  } else {
    glDisable(GL_CULL_FACE);
  }
  if (blend) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  } else {
    glDisable(GL_BLEND);
  }
}

void draw_triangles(int vertex_count, int instances) {
  static GLuint vao = 0;  // core profile needs a bound vertex array even with no attributes
  if (!vao) glCreateVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glDrawArraysInstanced(GL_TRIANGLES, 0, vertex_count, instances);
}

void draw_indexed_triangles(const StorageBuffer& indices, int index_count) {
  static GLuint vao = 0;  // its own vertex array: the element buffer is vertex-array state
  if (!vao) glCreateVertexArrays(1, &vao);
  glVertexArrayElementBuffer(vao, indices.id());
  glBindVertexArray(vao);
  glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
}

void finish() { glFinish(); }

}  // namespace shview::gl
