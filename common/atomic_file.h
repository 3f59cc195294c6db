// Writes a file through a temporary sibling and a rename, so no reader ever sees a partial file.
#pragma once

#include <fstream>
#include <string>

namespace shbake {

/// Opens `path.tmp-<pid>` for binary writing; commit() flushes, closes and renames it onto path.
/// If commit() is never called (an exception, an interrupted bake), the destructor removes the
/// temporary file and the destination is left as it was.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  /// For a writer that opens files by name (OpenVDB's io::File) instead of writing stream(): closes
  /// stream(), not to be used after, and returns the temporary file's path for that writer to
  /// write. commit() renames the file into place and the destructor removes it, as for a stream.
  const std::string& path_for_writer();
  /// Throws InputError naming the file when writing or renaming failed.
  void commit();

 private:
  std::string path_, temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace shbake
