// Variants of the built-in scenes that several test programs write for themselves.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace shbake::test {

/// A copy of the built-in Cornell box (scenes/cornell-box, under `source_dir`) written into `dir`
/// with glossy white walls (Kd 0.45, Ks 0.25, Ns 20) and a mirror for the green wall (illum 3, Ks
/// 0.8-0.9): the Phong lobes and the mirror paths of every estimator and of the viewer. Another
/// `ns` gives the walls that exponent; the files are named for it (glossy-n20.obj). Returns the
/// OBJ's path.
inline std::string write_glossy_mirror_box(const std::string& source_dir, const std::filesystem::path& dir, int ns = 20) {
  std::ifstream in(source_dir + "/scenes/cornell-box/cornell-box.obj");
  std::string obj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string name = "glossy-n" + std::to_string(ns);
  obj.replace(obj.find("mtllib cornell-box.mtl"), 22, "mtllib " + name + ".mtl");
  std::ofstream(dir / (name + ".obj")) << obj;
  std::ofstream(dir / (name + ".mtl")) << "newmtl white\nKd 0.45 0.45 0.45\nKs 0.25 0.25 0.25\nNs " << ns << "\n"
                                       << "newmtl green\nKd 0 0 0\nKs 0.8 0.9 0.8\nillum 3\n"
                                          "newmtl red\nKd 0.63 0.065 0.05\n"
                                          "newmtl light\nKd 0.78 0.78 0.78\nKe 17 12 4\n";
  return (dir / (name + ".obj")).string();
}

}  // namespace shbake::test
