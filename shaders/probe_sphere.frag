// A probe sphere shows the incident radiance arriving from the direction of its normal, its
// validity (green valid, yellow moved off a surface, red invalid) or its estimated error.
layout(binding = 0) uniform sampler3D probe_coeffs;

uniform int display;
uniform float error_scale;
uniform ivec3 grid_size;

in vec3 normal;
flat in ivec3 cell;
flat in vec4 info;
out vec4 color;

void main() {
  if (display == DISPLAY_VALIDITY) {
    bool moved = dot(info.xyz, info.xyz) > 0.0;
    color = info.w < 0.0 ? vec4(0.9, 0.1, 0.1, 1.0) : (moved ? vec4(0.9, 0.8, 0.1, 1.0) : vec4(0.1, 0.8, 0.2, 1.0));
    return;
  }
  if (display == DISPLAY_ERROR) {
    color = vec4(heat(info.w / error_scale), 1.0);
    return;
  }
  float Y[SH_COUNT];
  sh_eval(normalize(normal), Y);
  vec3 L = vec3(0.0);
  for (int l = 0; l <= SH_ORDER; ++l)
    for (int k = l * l; k < (l + 1) * (l + 1); ++k) {
      ivec3 t = ivec3((k % PROBE_TILES_X) * grid_size.x + cell.x, (k / PROBE_TILES_X) * grid_size.y + cell.y, cell.z);
      L += sh_window[l] * texelFetch(probe_coeffs, t, 0).rgb * Y[k];
    }
  color = vec4(L, 1.0);
}
