// Small spheres at the probes of the grid, one instance per grid cell: the cell's probe position
// (moved probes where they were baked) and a UV sphere of PROBE_SPHERE_RINGS x PROBE_SPHERE_SEGMENTS
// quads built from gl_VertexID (the prelude defines both: viewer/volume_mode.cpp).
layout(binding = 1) uniform sampler3D probe_info;

uniform mat4 view_proj;
uniform float voxel;
uniform float radius;
uniform ivec3 grid_min;
uniform ivec3 grid_size;
uniform int show_invalid;

out vec3 normal;
flat out ivec3 cell;
flat out vec4 info;

vec3 sphere_point(int ring, int segment) {
  float theta = 3.14159265358979 * float(ring) / float(PROBE_SPHERE_RINGS);
  float phi = 6.28318530717959 * float(segment) / float(PROBE_SPHERE_SEGMENTS);
  return vec3(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
}

void main() {
  int i = gl_InstanceID;
  cell = ivec3(i % grid_size.x, (i / grid_size.x) % grid_size.y, i / (grid_size.x * grid_size.y));
  info = texelFetch(probe_info, cell, 0);
  int quad = gl_VertexID / 6, corner = gl_VertexID % 6;
  int ring = quad / PROBE_SPHERE_SEGMENTS, segment = quad % PROBE_SPHERE_SEGMENTS;
  const ivec2 offsets[6] = ivec2[](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));
  normal = sphere_point(ring + offsets[corner].x, segment + offsets[corner].y);
  vec3 centre = voxel * vec3(cell + grid_min) + (info.w >= 0.0 ? info.xyz : vec3(0.0));
  float r = info.w >= 0.0 ? radius : 0.5 * radius;
  gl_Position = (info.w >= 0.0 || show_invalid != 0) ? view_proj * vec4(centre + r * normal, 1.0) : vec4(2.0, 2.0, 2.0, 1.0);
}
