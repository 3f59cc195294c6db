// Triangles pulled from storage buffers: world position, barycentrics, the three corner indices and
// the face's geometric normal (counter-clockwise front) for the fragment shaders of both modes.
layout(std430, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, binding = 1) readonly buffer Faces { int faces[]; };

uniform mat4 view_proj;
// The depth pre-pass and the shading pass link this shader into different programs; invariant
// makes their depths bit-identical, as the shading pass's depth test (EQUAL) needs.
invariant gl_Position;

out vec3 world_pos;
out vec3 bary;
flat out ivec3 corners;
flat out vec3 face_normal;
flat out int face_id;

vec3 vertex_position(int v) { return vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); }

void main() {
  int f = gl_VertexID / 3, j = gl_VertexID % 3;
  corners = ivec3(faces[3 * f], faces[3 * f + 1], faces[3 * f + 2]);
  vec3 p0 = vertex_position(corners.x), p1 = vertex_position(corners.y), p2 = vertex_position(corners.z);
  face_normal = normalize(cross(p1 - p0, p2 - p0));
  vec3 p = j == 0 ? p0 : (j == 1 ? p1 : p2);
  bary = vec3(j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0, j == 2 ? 1.0 : 0.0);
  world_pos = p;
  face_id = f;
  gl_Position = view_proj * vec4(p, 1.0);
}
