// libFuzzer target for the scene loader: bytes in, an OBJ (and its MTL) on disk, load_obj_scene on them.
//
// The input is split at the first line "#MTL" (if any): what comes before is written as scene.obj,
// what comes after as m.mtl, beside it in a private temporary directory, so the fuzzer can reach the
// material checks through "mtllib m.mtl". The loader must either return a scene or throw InputError;
// any other exception, a crash, a sanitizer report, a leak or a hang (libFuzzer's -timeout) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "error.h"
#include "scene.h"

namespace {

// The private directory, removed when the fuzzer exits (libFuzzer ends its runs through exit(), so
// static destructors run; a crash keeps it, with the input that made it).
struct WorkDir {
  std::string path;
  WorkDir() {
    char templ[] = "/tmp/shbake-fuzz-XXXXXX";
    const char* d = mkdtemp(templ);
    if (!d) std::abort();
    path = d;
  }
  ~WorkDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

const std::string& work_dir() {
  static const WorkDir dir;
  return dir.path;
}

void write(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::string_view obj = input, mtl;
  constexpr std::string_view kMarker = "#MTL\n";
  if (input.substr(0, kMarker.size()) == kMarker) {
    obj = {};
    mtl = input.substr(kMarker.size());
  } else if (const size_t at = input.find("\n#MTL\n"); at != std::string_view::npos) {
    obj = input.substr(0, at + 1);
    mtl = input.substr(at + 1 + kMarker.size());
  }
  const std::string obj_path = work_dir() + "/scene.obj";
  write(obj_path, obj);
  write(work_dir() + "/m.mtl", mtl);
  try {
    const shbake::Scene scene = shbake::load_obj_scene(obj_path);
    // A scene that loads must be usable: indices in range, one material per triangle.
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      for (uint32_t v : scene.triangles[t])
        if (v >= scene.positions.size()) std::abort();
      if (scene.triangle_material[t] >= scene.materials.size()) std::abort();
    }
  } catch (const shbake::InputError&) {
    // Expected for bad input.
  }
  return 0;
}
