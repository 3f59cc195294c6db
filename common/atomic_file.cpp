// AtomicFile: temporary file plus rename. See atomic_file.h.
#include "atomic_file.h"

#include <cstdio>
#include <cstring>
#include <cerrno>
#include <unistd.h>

#include "error.h"

namespace shbake {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  temp_path_ = path_ + ".tmp-" + std::to_string(::getpid());
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(path_, std::string("cannot open for writing: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_path_.c_str());
  }
}

const std::string& AtomicFile::path_for_writer() {
  out_.close();
  return temp_path_;
}

void AtomicFile::commit() {
  if (out_.is_open()) {
    out_.flush();
    if (!out_) throw InputError(path_, "write failed (disk full?)");
    out_.close();
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_path_.c_str());
    throw InputError(path_, "cannot rename the finished file into place: " + why);
  }
  committed_ = true;
}

}  // namespace shbake
