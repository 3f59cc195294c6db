// The heads-up line: one line of text (frames per second, mode, display, order...) drawn over the picture with a built-in 5x7 bitmap font.
#pragma once

#include <string>

#include "gl.h"

namespace shview {

class Hud {
 public:
  explicit Hud(const std::string& shader_dir);
  /// Draws text at the top left of the bound framebuffer (width x height pixels), on a dark band.
  /// Characters outside the font (lowercase letters, digits, space . + - : / x) show as blanks.
  void draw(const std::string& text, int width, int height) const;

 private:
  gl::Program program_;
  gl::StorageBuffer font_;
};

}  // namespace shview
