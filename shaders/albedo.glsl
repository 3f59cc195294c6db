// Albedo textures (baker/texture.h's convention, the baker's own lookup): every texture's 8-bit
// sRGB texels packed in one buffer (R | G << 8 | B << 16, rows from the top), a table of
// (first texel, width, height, wrap_u + 4 wrap_v) per texture, and the bilinear lookup written out
// over four texels, so that the viewer reads exactly what the baker read: texel centres at
// (i + 1/2) / W, v up, sRGB undone per texel before the blend, wrap modes 0 repeat, 1 clamp,
// 2 mirror.
layout(std430, binding = 6) readonly buffer AlbedoTexels { uint albedo_texels[]; };
layout(std430, binding = 7) readonly buffer AlbedoTable { ivec4 albedo_table[]; };

float srgb_decode(float c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }

// Texel index of integer coordinate x (held in a float) for n texels under a wrap mode.
// The final clamp only guards the float round-off of far coordinates (|x| beyond 2^24), where
// x - n floor(x / n) can come out as n or below 0; the baker's double arithmetic is exact there.
int albedo_wrap(float x, int n, int mode) {
  float fn = float(n);
  float m = x;
  if (mode == 2) {
    m = x - 2.0 * fn * floor(x / (2.0 * fn));
    m = m < fn ? m : 2.0 * fn - 1.0 - m;
  } else if (mode == 0) {
    m = x - fn * floor(x / fn);
  }
  return clamp(int(m), 0, n - 1);
}

vec3 albedo_texel(ivec4 t, int i, int j) {
  uint p = albedo_texels[t.x + j * t.y + i];
  return vec3(srgb_decode(float(p & 255u) / 255.0), srgb_decode(float((p >> 8) & 255u) / 255.0), srgb_decode(float((p >> 16) & 255u) / 255.0));
}

// The linear RGB albedo texture `tex` holds at (u, v).
vec3 albedo_lookup(int tex, vec2 uv) {
  ivec4 t = albedo_table[tex];
  float x = uv.x * float(t.y) - 0.5, y = (1.0 - uv.y) * float(t.z) - 0.5;
  float fx = floor(x), fy = floor(y), ax = x - fx, ay = y - fy;
  int wu = t.w & 3, wv = t.w >> 2;
  int i0 = albedo_wrap(fx, t.y, wu), i1 = albedo_wrap(fx + 1.0, t.y, wu);
  int j0 = albedo_wrap(fy, t.z, wv), j1 = albedo_wrap(fy + 1.0, t.z, wv);
  return mix(mix(albedo_texel(t, i0, j0), albedo_texel(t, i1, j0), ax), mix(albedo_texel(t, i0, j1), albedo_texel(t, i1, j1), ax), ay);
}
