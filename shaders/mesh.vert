// The geometry pass of a deferred frame (renderer.h), drawn indexed (glDrawElements over the
// faces): one invocation per vertex, not per corner, so that the rasteriser's post-transform cache
// shares a vertex among its triangles. It passes nothing on: face_id.frag writes the face's index
// from gl_PrimitiveID, and the shading pass finds the rest (mesh_face.glsl).
layout(std430, binding = 0) readonly buffer Positions { float positions[]; };

uniform mat4 view_proj;

void main() {
  int v = gl_VertexID;  // with glDrawElements, the index itself
  gl_Position = view_proj * vec4(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2], 1.0);
}
