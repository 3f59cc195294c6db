// A one-line progress bar on stderr: fraction done, paths per second, estimated error and time left.
#pragma once

#include <cstdio>
#include <string>

#include "bake.h"

namespace shbake {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void update(const BakeProgress& p);
  /// Ends the line (call once after the last update).
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
  double last_draw_ = -1.0;
};

}  // namespace shbake
