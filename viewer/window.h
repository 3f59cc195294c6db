// The GLFW window and its OpenGL 4.5 core context, with the keyboard and mouse state the fly camera reads.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

struct GLFWwindow;

namespace shview {

/// Keys shview reacts to (window.cpp maps them to GLFW's codes).
enum class Key {
  W, A, S, D, Q, E, Shift, Escape, Tab, I, P, V, X, N, T, H, F1, F12, LeftBracket, RightBracket, Minus, Equal, Count
};

/// Throws std::runtime_error when no context can be made (no display, no 4.5 core).
class Window {
 public:
  /// visible = false makes a hidden window whose context renders offscreen (screenshots, benchmark).
  Window(int width, int height, const std::string& title, bool visible);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  bool should_close() const;
  void request_close();
  void set_title(const std::string& title);
  void swap_buffers();
  /// Processes events; key presses since the last call are in presses().
  void poll_events();
  void framebuffer_size(int& width, int& height) const;
  double time_seconds() const;

  bool key_down(Key k) const;
  const std::vector<Key>& presses() const { return presses_; }
  /// Cursor movement (pixels) while the left or right mouse button was held, since the last poll.
  void take_mouse_drag(double& dx, double& dy);
  /// Scroll wheel clicks since the last poll.
  double take_scroll();

 private:
  static void on_key(GLFWwindow* w, int key, int scancode, int action, int mods);
  static void on_scroll(GLFWwindow* w, double dx, double dy);
  GLFWwindow* window_ = nullptr;
  std::vector<Key> presses_;
  double last_x_ = 0, last_y_ = 0, drag_x_ = 0, drag_y_ = 0, scroll_ = 0;
  bool have_last_ = false;
};

}  // namespace shview
