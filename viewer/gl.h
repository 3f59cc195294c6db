// OpenGL 4.5 behind one narrow interface: RAII programs, buffers, 3D textures, render targets and draws (only gl.cpp includes the loader).
//
// Everything the renderers need from OpenGL goes through this header, so that the GL loader
// (libepoxy) and its enormous namespace stay inside gl.cpp. Geometry is fetched in the vertex
// shaders from storage buffers (vertex pulling; indexed draws take the faces' buffer as their element
// array), so there are no vertex formats to describe.
// Objects are move-only; they must be destroyed while the context that made them is current.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shview::gl {

/// A GL failure: a shader that does not compile (the log names the file), an incomplete
/// framebuffer, a limit exceeded.
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContextInfo {
  std::string vendor, renderer, version;
  int max_texture_3d = 0;
  int64_t max_storage_block_bytes = 0;  // GL_MAX_SHADER_STORAGE_BLOCK_SIZE (at least 2^27)
};
/// Loads nothing (epoxy resolves lazily); returns what the current context is. Throws GlError when
/// the context is older than 4.5.
ContextInfo context_info();

/// One named piece of GLSL: the program is built from pieces so that a compile error can name the
/// file it came from.
struct ShaderPiece {
  std::string name;  // file name (or "generated: ...") shown in compile errors
  std::string text;
};

/// Move-only owner of a GL object name, deleted through the given deleter.
class Handle {
 public:
  using Deleter = void (*)(uint32_t);
  Handle() = default;
  Handle(uint32_t id, Deleter del) : id_(id), del_(del) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)), del_(o.del_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
      del_ = o.del_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  uint32_t id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ && del_) del_(id_);
    id_ = 0;
  }

 private:
  uint32_t id_ = 0;
  Deleter del_ = nullptr;
};

/// A linked vertex + fragment program. The first piece of each stage must start with #version.
class Program {
 public:
  Program() = default;
  /// Throws GlError with the compile or link log, the source pieces named.
  Program(const std::string& name, const std::vector<ShaderPiece>& vertex, const std::vector<ShaderPiece>& fragment);
  void use() const;
  // Uniform setters (the program must be in use); unknown names are ignored, as GL does.
  void set(const char* name, int v) const;
  void set(const char* name, float v) const;
  void set_vec2(const char* name, const float* v) const;
  void set_vec3(const char* name, const float* v) const;
  void set_ivec2(const char* name, const int* v) const;
  void set_ivec3(const char* name, const int* v) const;
  void set_mat4(const char* name, const float* column_major) const;
  void set_floats(const char* name, const float* v, int count) const;

 private:
  Handle program_;
};

/// An immutable shader storage buffer (std430 arrays in the shaders).
class StorageBuffer {
 public:
  StorageBuffer() = default;
  StorageBuffer(const void* data, size_t bytes);
  void bind(int binding) const;
  uint32_t id() const { return buffer_.id(); }

 private:
  Handle buffer_;
};

/// A float 3D texture read with texelFetch (no filtering: the shaders weight the texels themselves).
class Texture3D {
 public:
  Texture3D() = default;
  /// channels 1, 3 or 4; data holds width * height * depth * channels floats, x fastest.
  Texture3D(int width, int height, int depth, int channels, const float* data);
  void bind(int unit) const;

 private:
  Handle texture_;
};

/// An offscreen colour + depth target. Float targets hold linear radiance (RGBA32F) and, beside
/// it, a face-id layer (R32UI) sharing the same depth: the visibility buffer of a deferred frame
/// (renderer.h). Byte targets hold the tone-mapped sRGB picture (RGBA8).
class RenderTarget {
 public:
  enum class Format { Float, Byte };
  /// How its colour texture is sampled: Nearest (texelFetch at the same pixel), or Linear
  /// (bilinear, for a low-resolution frame stretched over the window: dynamic_resolution.h).
  enum class Filter { Nearest, Linear };
  RenderTarget() = default;
  RenderTarget(int width, int height, Format format, Filter filter = Filter::Nearest);
  /// Draws into its colour from now on, with the viewport set to its size.
  void bind() const;
  void bind_color_texture(int unit) const;
  /// Float targets: draws into the face-id layer (cleared to 0, "no face", here) and the shared
  /// depth from now on; a fragment shader's one uint output lands there.
  void bind_face_ids() const;
  /// The face-id layer as a usampler2D, read with texelFetch.
  void bind_face_id_texture(int unit) const;
  int width() const { return width_; }
  int height() const { return height_; }
  /// RGBA rows, top row first (GL's bottom-up rows flipped).
  std::vector<float> read_float() const;
  std::vector<uint8_t> read_bytes() const;

 private:
  int width_ = 0, height_ = 0;
  Format format_ = Format::Float;
  Handle fbo_, color_, depth_, id_fbo_, ids_;
};

/// Draws into the window's back buffer from now on.
void bind_window_framebuffer(int width, int height);
/// The framebuffer being drawn into and its viewport, to come back to after drawing elsewhere.
struct BoundFramebuffer {
  uint32_t id = 0;
  int viewport[4] = {0, 0, 0, 0};
};
BoundFramebuffer bound_framebuffer();
void bind_framebuffer(const BoundFramebuffer& f);
void clear(float r, float g, float b, float a);
enum class Cull { None, Back };
/// Off: no depth test, depth left as it is (full-screen passes). Test: the nearest fragment wins.
/// Covered: a full-screen pass (depth 0, infinitely far) runs only where an earlier pass left a
/// surface, writing no depth: the rasteriser's early depth test drops the empty pixels before the
/// fragment shader runs (llvmpipe runs a discarded fragment's shader to its end).
enum class Depth { Off, Test, Covered };
/// Depth mode, face culling, and alpha blending for overlays.
void set_state(Depth depth, Cull cull, bool blend = false);
/// glDrawArraysInstanced(GL_TRIANGLES, 0, vertex_count, instances) with an empty vertex array.
void draw_triangles(int vertex_count, int instances = 1);
/// glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT) with `indices` (a buffer of
/// non-negative int32 triples, such as the faces' storage buffer) as the element array.
void draw_indexed_triangles(const StorageBuffer& indices, int index_count);
/// Waits until the GPU (or llvmpipe) has finished every command: for timing.
void finish();

}  // namespace shview::gl
