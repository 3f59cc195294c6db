// The heads-up line: glyphs of a 5x7 bitmap font (viewer/hud.cpp) at the top left, on a dark band.
layout(std430, binding = 0) readonly buffer Font { int font_rows[]; };  // glyph * 7 + row: 5 bits, bit 4 leftmost
uniform ivec2 viewport;
uniform int scale;
uniform int length;
uniform float text[160];  // glyph indices
in vec2 uv;
out vec4 color;

void main() {
  ivec2 p = ivec2(gl_FragCoord.x, float(viewport.y) - gl_FragCoord.y) / scale;  // from the top left, in font pixels
  ivec2 origin = ivec2(4, 3);
  ivec2 q = p - origin;
  int columns = 6 * length;
  if (q.x < -2 || q.y < -2 || q.x >= columns + 1 || q.y >= 9) discard;
  color = vec4(0.0, 0.0, 0.0, 0.6);
  if (q.x < 0 || q.y < 0 || q.y >= 7) return;
  int i = q.x / 6, x = q.x % 6;
  if (i >= length || x >= 5) return;
  int glyph = int(text[i] + 0.5);
  int bits = font_rows[glyph * 7 + q.y];
  if (((bits >> (4 - x)) & 1) != 0) color = vec4(1.0, 1.0, 0.85, 1.0);
}
