// The heads-up line: glyphs of a 5x7 bitmap font (viewer/hud.cpp) at the top left, on a dark band.
// The prelude defines the font's HUD_GLYPH_COLUMNS and HUD_GLYPH_ROWS and the HUD_MAX_CHARS of a line.
// font_rows[glyph * HUD_GLYPH_ROWS + row]: HUD_GLYPH_COLUMNS bits, the highest leftmost.
layout(std430, binding = 0) readonly buffer Font { int font_rows[]; };
uniform ivec2 viewport;
uniform int scale;
uniform int length;
uniform float text[HUD_MAX_CHARS];  // glyph indices
in vec2 uv;
out vec4 color;

void main() {
  ivec2 p = ivec2(gl_FragCoord.x, float(viewport.y) - gl_FragCoord.y) / scale;  // from the top left, in font pixels
  ivec2 origin = ivec2(4, 3);
  ivec2 q = p - origin;
  const int advance = HUD_GLYPH_COLUMNS + 1;  // a blank column between glyphs
  int columns = advance * length;
  if (q.x < -2 || q.y < -2 || q.x >= columns + 1 || q.y >= HUD_GLYPH_ROWS + 2) discard;
  color = vec4(0.0, 0.0, 0.0, 0.6);
  if (q.x < 0 || q.y < 0 || q.y >= HUD_GLYPH_ROWS) return;
  int i = q.x / advance, x = q.x % advance;
  if (i >= length || x >= HUD_GLYPH_COLUMNS) return;
  int glyph = int(text[i] + 0.5);
  int bits = font_rows[glyph * HUD_GLYPH_ROWS + q.y];
  if (((bits >> (HUD_GLYPH_COLUMNS - 1 - x)) & 1) != 0) color = vec4(1.0, 1.0, 0.85, 1.0);
}
