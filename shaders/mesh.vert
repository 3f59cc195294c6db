// Triangles drawn indexed (glDrawElements over the faces): one invocation per vertex, not per
// corner, so that the rasteriser's post-transform cache shares a vertex among its triangles (under
// llvmpipe the geometry, not the pixels, bounds a large scene's low-resolution frames). It passes
// only the world position; the fragment shaders find their face by gl_PrimitiveID (mesh_face.glsl).
layout(std430, binding = 0) readonly buffer Positions { float positions[]; };

uniform mat4 view_proj;
// The depth pre-pass and the shading pass link this shader into different programs; invariant
// makes their depths bit-identical, as the shading pass's depth test (EQUAL) needs.
invariant gl_Position;

out vec3 world_pos;

void main() {
  int v = gl_VertexID;  // with glDrawElements, the index itself
  vec3 p = vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  world_pos = p;
  gl_Position = view_proj * vec4(p, 1.0);
}
