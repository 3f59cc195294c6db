// The pixel's face, for the shading passes of a deferred frame (renderer.h). The geometry pass
// (mesh.vert, face_id.frag) left in face_ids each pixel's nearest face, as its index in the faces
// buffer plus one; its corners and geometric normal come from the buffers. The world position is
// where the ray through the pixel's centre meets the face's plane: in exact arithmetic the point
// the rasteriser's perspective-correct interpolation gave at that centre (screenshots differ from
// the interpolated ones by 5e-5 relative at most, docs/bench-viewer.md). Its barycentrics are
// solved for in the face's plane. Pixels no face covers do not reach the shader (the pass's depth
// test, gl::Depth::Covered); one that did would be discarded, leaving the sky drawn before.
layout(std430, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, binding = 1) readonly buffer Faces { int faces[]; };
layout(binding = 7) uniform usampler2D face_ids;

// The camera's rays (frame_view.h): through the pixel at normalised device coordinates (x, y)
// runs ray_forward + x ray_right + y ray_up, from ray_origin (the eye).
uniform vec3 ray_origin;
uniform vec3 ray_forward;
uniform vec3 ray_right;
uniform vec3 ray_up;
uniform vec2 viewport_size;

vec3 world_pos;
vec3 bary;
ivec3 corners;
vec3 face_normal;  // unit, counter-clockwise front
int face_id;

vec3 mesh_position(int v) { return vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); }

void find_face() {
  uint id = texelFetch(face_ids, ivec2(gl_FragCoord.xy), 0).r;
  if (id == 0u) discard;
  face_id = int(id - 1u);
  corners = ivec3(faces[3 * face_id], faces[3 * face_id + 1], faces[3 * face_id + 2]);
  vec3 p0 = mesh_position(corners.x), e1 = mesh_position(corners.y) - p0, e2 = mesh_position(corners.z) - p0;
  vec3 c = cross(e1, e2);
  face_normal = normalize(c);
  vec2 ndc = 2.0 * gl_FragCoord.xy / viewport_size - 1.0;
  vec3 dir = ray_forward + ndc.x * ray_right + ndc.y * ray_up;
  // The ray meets the plane dot(x - p0, c) = 0 at t = dot(p0 - o, c) / dot(dir, c). The
  // rasteriser covered this pixel, so the ray is not parallel to the face; at a grazing angle
  // where it nearly is, the face's centroid stands in (the barycentrics are clamped below anyway).
  float den = dot(dir, c);
  float t = dot(p0 - ray_origin, c) / den;
  world_pos = abs(den) > 0.0 && t > 0.0 ? ray_origin + t * dir : p0 + (e1 + e2) / 3.0;
  vec3 d = world_pos - p0;
  float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2), d20 = dot(d, e1), d21 = dot(d, e2);
  float dd = d00 * d11 - d01 * d01;
  vec2 b = dd > 0.0 ? vec2(d11 * d20 - d01 * d21, d00 * d21 - d01 * d20) / dd : vec2(0.0);
  bary = max(vec3(1.0 - b.x - b.y, b.x, b.y), vec3(0.0));
  bary /= bary.x + bary.y + bary.z;
}
