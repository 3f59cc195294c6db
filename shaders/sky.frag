// The sky behind the scene, as the bake lit it: its constant radiance, or its equirectangular map
// looked up piecewise-constant as the baker samples it (baker/environment_map.h, docs/LIGHTS.md).
// Linear radiance out; the tone-mapping pass follows.
layout(binding = 0) uniform sampler3D sky_map;  // W x H x 1, row 0 at the zenith
uniform mat4 inv_view_proj;
uniform vec3 eye;
uniform int sky_kind;  // 1: constant, 2: map
uniform vec3 sky_radiance;
uniform float sky_scale, sky_rotate;  // rotation in radians
uniform vec3 sky_up, sky_right, sky_forward;
uniform ivec2 sky_size;
in vec2 uv;
out vec4 color;

void main() {
  vec4 p = inv_view_proj * vec4(2.0 * uv - 1.0, 0.5, 1.0);
  vec3 d = normalize(p.xyz / p.w - eye);
  if (sky_kind == 1) {
    color = vec4(sky_radiance, 1.0);
    return;
  }
  float cos_theta = clamp(dot(d, sky_up), -1.0, 1.0);
  float phi = atan(dot(d, sky_right), dot(d, sky_forward)) - sky_rotate;
  float u = fract(phi / (2.0 * 3.14159265358979));
  int x = min(int(u * float(sky_size.x)), sky_size.x - 1);
  int y = min(int(acos(cos_theta) / 3.14159265358979 * float(sky_size.y)), sky_size.y - 1);
  color = vec4(sky_scale * texelFetch(sky_map, ivec3(x, y, 0), 0).rgb, 1.0);
}
