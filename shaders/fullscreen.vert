// One triangle covering the viewport; uv runs 0..1 with (0, 0) at the bottom left.
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  uv = p;
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
