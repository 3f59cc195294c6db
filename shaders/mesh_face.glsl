// The fragment's face, for shaders drawn through mesh.vert: gl_PrimitiveID is the face's index in
// the faces buffer (one indexed draw of all of them), its corners and geometric normal come from
// the buffers, and the barycentrics of the (perspective-correctly interpolated) world position
// are solved for in the face's plane: the same values the per-corner outputs of a non-indexed draw
// gave, to float round-off.
layout(std430, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, binding = 1) readonly buffer Faces { int faces[]; };

in vec3 world_pos;
vec3 bary;
ivec3 corners;
vec3 face_normal;  // unit, counter-clockwise front
int face_id;

vec3 mesh_position(int v) { return vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); }

void find_face() {
  face_id = gl_PrimitiveID;
  corners = ivec3(faces[3 * face_id], faces[3 * face_id + 1], faces[3 * face_id + 2]);
  vec3 p0 = mesh_position(corners.x), e1 = mesh_position(corners.y) - p0, e2 = mesh_position(corners.z) - p0;
  face_normal = normalize(cross(e1, e2));
  vec3 d = world_pos - p0;
  float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2), d20 = dot(d, e1), d21 = dot(d, e2);
  float den = d00 * d11 - d01 * d01;
  vec2 b = den > 0.0 ? vec2(d11 * d20 - d01 * d21, d00 * d21 - d01 * d20) / den : vec2(0.0);
  bary = max(vec3(1.0 - b.x - b.y, b.x, b.y), vec3(0.0));
  bary /= bary.x + bary.y + bary.z;
}
