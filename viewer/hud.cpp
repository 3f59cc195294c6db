// The heads-up line and its font. See hud.h.
#include "hud.h"

#include <cctype>
#include <cstdint>
#include <vector>

#include "shader_library.h"

namespace shview {

namespace {

// The font's size and the line's length, handed to hud.frag as HUD_GLYPH_COLUMNS, HUD_GLYPH_ROWS and
// HUD_MAX_CHARS.
constexpr int kGlyphColumns = 5, kGlyphRows = 7, kMaxChars = 160;
// The font, drawn for shview: 5 columns by 7 rows per glyph, '#' lit. Index 0 is the blank.
constexpr const char* kGlyphChars = " 0123456789abcdefghijklmnopqrstuvwxyz.+-:/";
constexpr const char* kGlyphs[] = {
    ".....", ".....", ".....", ".....", ".....", ".....", ".....",  // space
    ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.",  // 0
    "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.",  // 1
    ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####",  // 2
    "####.", "....#", "....#", ".###.", "....#", "....#", "####.",  // 3
    "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#.",  // 4
    "#####", "#....", "####.", "....#", "....#", "#...#", ".###.",  // 5
    ".###.", "#....", "#....", "####.", "#...#", "#...#", ".###.",  // 6
    "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#...",  // 7
    ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###.",  // 8
    ".###.", "#...#", "#...#", ".####", "....#", "....#", ".###.",  // 9
    ".....", ".....", ".###.", "....#", ".####", "#...#", ".####",  // a
    "#....", "#....", "####.", "#...#", "#...#", "#...#", "####.",  // b
    ".....", ".....", ".###.", "#....", "#....", "#...#", ".###.",  // c
    "....#", "....#", ".####", "#...#", "#...#", "#...#", ".####",  // d
    ".....", ".....", ".###.", "#...#", "#####", "#....", ".###.",  // e
    "..##.", ".#...", "####.", ".#...", ".#...", ".#...", ".#...",  // f
    ".....", ".####", "#...#", "#...#", ".####", "....#", ".###.",  // g
    "#....", "#....", "####.", "#...#", "#...#", "#...#", "#...#",  // h
    "..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###.",  // i
    "...#.", ".....", "..##.", "...#.", "...#.", "#..#.", ".##..",  // j
    "#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#.",  // k
    ".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",  // l
    ".....", ".....", "##.#.", "#.#.#", "#.#.#", "#.#.#", "#.#.#",  // m
    ".....", ".....", "####.", "#...#", "#...#", "#...#", "#...#",  // n
    ".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###.",  // o
    ".....", "####.", "#...#", "#...#", "####.", "#....", "#....",  // p
    ".....", ".####", "#...#", "#...#", ".####", "....#", "....#",  // q
    ".....", ".....", "#.##.", "##..#", "#....", "#....", "#....",  // r
    ".....", ".....", ".###.", "#....", ".###.", "....#", "####.",  // s
    ".#...", ".#...", "####.", ".#...", ".#...", ".#..#", "..##.",  // t
    ".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#",  // u
    ".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#..",  // v
    ".....", ".....", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#.",  // w
    ".....", ".....", "#...#", ".#.#.", "..#..", ".#.#.", "#...#",  // x
    ".....", "#...#", "#...#", "#...#", ".####", "....#", ".###.",  // y
    ".....", ".....", "#####", "...#.", "..#..", ".#...", "#####",  // z
    ".....", ".....", ".....", ".....", ".....", ".##..", ".##..",  // .
    ".....", "..#..", "..#..", "#####", "..#..", "..#..", ".....",  // +
    ".....", ".....", ".....", "#####", ".....", ".....", ".....",  // -
    ".....", ".##..", ".##..", ".....", ".##..", ".##..", ".....",  // :
    "....#", "...#.", "...#.", "..#..", ".#...", ".#...", "#....",  // /
};
constexpr int kGlyphCount = sizeof(kGlyphs) / sizeof(kGlyphs[0]) / kGlyphRows;
static_assert(kGlyphCount == 42, "one glyph per character of kGlyphChars");

int glyph_index(char ch) {
  const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (int i = 0; kGlyphChars[i]; ++i)
    if (kGlyphChars[i] == c) return i;
  return 0;
}

}  // namespace

Hud::Hud(const std::string& shader_dir) {
  program_ = load_program(shader_dir, "fullscreen.vert", "hud.frag", 0,
                          {{"HUD_GLYPH_COLUMNS", kGlyphColumns}, {"HUD_GLYPH_ROWS", kGlyphRows}, {"HUD_MAX_CHARS", kMaxChars}});
  std::vector<int32_t> rows;
  for (int g = 0; g < kGlyphCount * kGlyphRows; ++g) {
    int bits = 0;
    for (int x = 0; x < kGlyphColumns; ++x)
      if (kGlyphs[g][x] == '#') bits |= 1 << (kGlyphColumns - 1 - x);
    rows.push_back(bits);
  }
  font_ = gl::StorageBuffer(rows.data(), rows.size() * sizeof(int32_t));
}

void Hud::draw(const std::string& text, int width, int height) const {
  std::vector<int> glyphs;
  for (char c : text.substr(0, kMaxChars)) glyphs.push_back(glyph_index(c));
  gl::set_state(gl::Depth::Off, gl::Cull::None, true);
  program_.use();
  const int scale = width >= 1600 ? 3 : width >= 900 ? 2 : 1;
  const int size[2] = {width, height};
  program_.set_ivec2("viewport", size);
  program_.set("scale", scale);
  program_.set("length", static_cast<int>(glyphs.size()));
  std::vector<int> padded(kMaxChars, 0);
  std::copy(glyphs.begin(), glyphs.end(), padded.begin());
  // The text goes in as a uniform array (small, changes every frame).
  std::vector<float> as_float(padded.begin(), padded.end());
  program_.set_floats("text", as_float.data(), kMaxChars);
  font_.bind(0);
  gl::draw_triangles(3);
}

}  // namespace shview
