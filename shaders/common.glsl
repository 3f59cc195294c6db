// Helpers shared by the fragment shaders: display modes, the ringing window and false colours.
const float PI = 3.14159265358979;
// Display modes: DISPLAY_RADIANCE, DISPLAY_IRRADIANCE, DISPLAY_ERROR and DISPLAY_VALIDITY are
// defined in the prelude from viewer/view_settings.h's Display (shader_library.cpp).

// Per-band window against ringing (viewer/view_settings.cpp computes it; all ones for none).
uniform float sh_window[SH_ORDER + 1];

// Blue (0) - green - red (1 and above) false colour.
vec3 heat(float t) {
  t = clamp(t, 0.0, 1.0);
  return clamp(vec3(2.0 * t - 0.5, 1.5 - abs(4.0 * t - 2.0), 1.5 - 2.0 * t), 0.0, 1.0);
}
