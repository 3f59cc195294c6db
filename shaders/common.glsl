// Helpers shared by the fragment shaders: display modes, the ringing window and false colours.
const float PI = 3.14159265358979;
// Display modes (viewer/view_settings.h, Display).
const int DISPLAY_RADIANCE = 0;
const int DISPLAY_IRRADIANCE = 1;
const int DISPLAY_ERROR = 2;
const int DISPLAY_VALIDITY = 3;

// Per-band window against ringing (viewer/view_settings.cpp computes it; all ones for none).
uniform float sh_window[SH_ORDER + 1];

// Blue (0) - green - red (1 and above) false colour.
vec3 heat(float t) {
  t = clamp(t, 0.0, 1.0);
  return clamp(vec3(2.0 * t - 0.5, 1.5 - abs(4.0 * t - 2.0), 1.5 - 2.0 * t), 0.0, 1.0);
}
