// GLFW window, context and input. See window.h. (GLFW only; the GL loader stays in gl.cpp.)
#include "window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace shview {

namespace {

int glfw_key(Key k) {
  switch (k) {
    case Key::W: return GLFW_KEY_W;
    case Key::A: return GLFW_KEY_A;
    case Key::S: return GLFW_KEY_S;
    case Key::D: return GLFW_KEY_D;
    case Key::Q: return GLFW_KEY_Q;
    case Key::E: return GLFW_KEY_E;
    case Key::Shift: return GLFW_KEY_LEFT_SHIFT;
    case Key::Escape: return GLFW_KEY_ESCAPE;
    case Key::Tab: return GLFW_KEY_TAB;
    case Key::I: return GLFW_KEY_I;
    case Key::P: return GLFW_KEY_P;
    case Key::V: return GLFW_KEY_V;
    case Key::X: return GLFW_KEY_X;
    case Key::N: return GLFW_KEY_N;
    case Key::T: return GLFW_KEY_T;
    case Key::H: return GLFW_KEY_H;
    case Key::F1: return GLFW_KEY_F1;
    case Key::F12: return GLFW_KEY_F12;
    case Key::LeftBracket: return GLFW_KEY_LEFT_BRACKET;
    case Key::RightBracket: return GLFW_KEY_RIGHT_BRACKET;
    case Key::Minus: return GLFW_KEY_MINUS;
    case Key::Equal: return GLFW_KEY_EQUAL;
    case Key::Count: break;
  }
  return GLFW_KEY_UNKNOWN;
}

std::string g_glfw_error;
void on_glfw_error(int, const char* description) { g_glfw_error = description; }

}  // namespace

Window::Window(int width, int height, const std::string& title, bool visible) {
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) throw std::runtime_error("cannot initialise GLFW (no display? run under xvfb-run -a): " + g_glfw_error);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_FALSE);  // the tone-mapping pass writes sRGB-encoded bytes itself
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = g_glfw_error;
    glfwTerminate();
    throw std::runtime_error("cannot create an OpenGL 4.5 core window: " + why);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(0);  // frames per second measure the renderer, not the display
  glfwSetWindowUserPointer(window_, this);
  glfwSetKeyCallback(window_, on_key);
  glfwSetScrollCallback(window_, on_scroll);
}

Window::~Window() {
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void Window::on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
  for (int k = 0; k < static_cast<int>(Key::Count); ++k)
    if (glfw_key(static_cast<Key>(k)) == key) self->presses_.push_back(static_cast<Key>(k));
}

void Window::on_scroll(GLFWwindow* w, double, double dy) { static_cast<Window*>(glfwGetWindowUserPointer(w))->scroll_ += dy; }

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::set_title(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }
void Window::swap_buffers() { glfwSwapBuffers(window_); }
double Window::time_seconds() const { return glfwGetTime(); }

void Window::poll_events() {
  presses_.clear();
  glfwPollEvents();
  double x = 0, y = 0;
  glfwGetCursorPos(window_, &x, &y);
  const bool held = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ||
                    glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  if (held && have_last_) {
    drag_x_ += x - last_x_;
    drag_y_ += y - last_y_;
  }
  last_x_ = x;
  last_y_ = y;
  have_last_ = true;
}

void Window::framebuffer_size(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }

bool Window::key_down(Key k) const { return glfwGetKey(window_, glfw_key(k)) == GLFW_PRESS; }

void Window::take_mouse_drag(double& dx, double& dy) {
  dx = drag_x_;
  dy = drag_y_;
  drag_x_ = drag_y_ = 0;
}

double Window::take_scroll() {
  const double s = scroll_;
  scroll_ = 0;
  return s;
}

}  // namespace shview
