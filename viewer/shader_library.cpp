// Shader files and program assembly. See shader_library.h.
#include "shader_library.h"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "error.h"
#include "probe_visibility.h"
#include "sh_glsl.h"
#include "view_settings.h"

namespace shview {

namespace fs = std::filesystem;

std::string find_shader_dir(const std::string& argv0) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("SHVIEW_SHADER_DIR")) candidates.emplace_back(env);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(argv0);
  candidates.push_back(exe.parent_path() / ".." / "share" / "shbake" / "shaders");
  candidates.emplace_back(SHVIEW_SOURCE_SHADER_DIR);
  std::string tried;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c / "mesh.vert")) return c.lexically_normal().string();
    tried += "\n  " + c.lexically_normal().string();
  }
  throw std::runtime_error("cannot find the shaders (mesh.vert); looked in:" + tried + "\n(set SHVIEW_SHADER_DIR)");
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw shbake::InputError(path, "cannot read the shader");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// "#define PREFIX_NAME value" with the name upper-cased: view_settings.h's name tables give the
/// GLSL names of its enumerators, so that each value is written once, in the enum.
void define_named(std::vector<GlslDefine>& out, const std::string& prefix, const char* name, int value) {
  std::string n = prefix;
  for (const char* c = name; *c; ++c) n += static_cast<char>(std::toupper(static_cast<unsigned char>(*c)));
  out.push_back({n, value});
}

std::string constants_glsl(const std::vector<GlslDefine>& program_defines) {
  std::vector<GlslDefine> defines;
  for (Display d : kDisplays) define_named(defines, "DISPLAY_", display_name(d), static_cast<int>(d));
  for (ToneMap t : kToneMaps) define_named(defines, "TONE_", tone_name(t), static_cast<int>(t));
  defines.insert(defines.end(), program_defines.begin(), program_defines.end());
  std::string s;
  for (const GlslDefine& d : defines) s += "#define " + d.name + " " + std::to_string(d.value) + "\n";
  // The visibility test's constants, written once, in common/probe_visibility.h.
  auto real = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", x);
    std::string t = buf;
    return t.find_first_of(".e") == std::string::npos ? t + ".0" : t;
  };
  s += "#define VISIBILITY_NORMAL_BIAS " + real(shbake::kVisibilityNormalBiasVoxels) + "\n";
  s += "#define VISIBILITY_VIEW_BIAS " + real(shbake::kVisibilityViewBiasVoxels) + "\n";
  s += "#define VISIBILITY_FLOOR " + real(shbake::kVisibilityFloor) + "\n";
  return s;
}
}  // namespace

gl::Program load_program(const std::string& dir, const std::string& vertex_file, const std::string& fragment_file, int order,
                         const std::vector<GlslDefine>& defines, const std::vector<std::string>& fragment_includes) {
  const std::vector<gl::ShaderPiece> prelude = {
      {"(prelude)", "#version 450 core\n"},
      {"generated: sh_glsl.cpp, order " + std::to_string(order), generate_sh_glsl(order)},
      {"generated: shader_library.cpp, constants", constants_glsl(defines)},
      {dir + "/common.glsl", read_text(dir + "/common.glsl")},
  };
  auto stage = [&](const std::string& file, const std::vector<std::string>& includes) {
    std::vector<gl::ShaderPiece> pieces = prelude;
    for (const std::string& inc : includes) pieces.push_back({dir + "/" + inc, read_text(dir + "/" + inc)});
    pieces.push_back({dir + "/" + file, read_text(dir + "/" + file)});
    return pieces;
  };
  return gl::Program(vertex_file + " + " + fragment_file, stage(vertex_file, {}), stage(fragment_file, fragment_includes));
}

}  // namespace shview
