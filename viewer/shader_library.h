// Finds the GLSL files at run time (installed beside the program, or the source tree) and builds programs with the generated SH code prepended.
#pragma once

#include <string>
#include <vector>

#include "gl.h"

namespace shview {

/// The shader folder: $SHVIEW_SHADER_DIR if set, else <program dir>/../share/shbake/shaders (the
/// install), else the source tree's shaders/ (a build tree). Throws std::runtime_error naming the
/// places it looked when none holds mesh.vert.
std::string find_shader_dir(const std::string& argv0);

/// A constant that C++ and GLSL both use, defined once on the C++ side and handed to the shaders
/// as `#define name value` in the generated prelude.
struct GlslDefine {
  std::string name;
  int value;
};

/// Builds a program from two files of the folder, each stage prefixed with #version 450, the SH
/// code generated for `order` (sh_glsl.h), the values of view_settings.h's Display and ToneMap
/// (DISPLAY_RADIANCE ..., TONE_CLAMP ...), the program's own `defines` and common.glsl. Throws
/// gl::GlError (log naming the file) or shbake::InputError (a file that cannot be read).
/// `fragment_includes` are files of the folder put before the fragment shader's own (albedo.glsl).
gl::Program load_program(const std::string& dir, const std::string& vertex_file, const std::string& fragment_file, int order,
                         const std::vector<GlslDefine>& defines = {}, const std::vector<std::string>& fragment_includes = {});

}  // namespace shview
