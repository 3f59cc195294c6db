// Volume mode: the probes' incident-radiance SH interpolated at the fragment (trilinear weights, no
// weight for invalid probes or probes behind the surface's plane, which are on the far side of the
// wall, and, where the bake stored depth moments, each probe weighted by its Chebyshev visibility of
// the fragment, so that no light passes through a wall thinner than a voxel: common/probe_visibility.h)
// and shaded in SH by the material: the cosine lobe for diffuse, the Phong lobe about the
// reflected direction, the reflected direction itself for mirrors; emission on the front side.
struct Material {
  vec4 kd;      // rgb, w: its albedo texture (albedo.glsl), -1 for none
  vec4 ks;      // rgb, unused
  vec4 ke;      // rgb, unused
  vec4 params;  // x: Phong exponent, y: 1 for a perfect mirror
};
layout(std430, binding = 2) readonly buffer Materials { Material materials[]; };
layout(std430, binding = 3) readonly buffer FaceMaterial { int face_material[]; };
// Per material, the zonal factors of its Phong lobe (common/sh cosine_power_lobe_factors times (n+2)/(n+1)).
layout(std430, binding = 4) readonly buffer PhongFactors { float phong_factors[]; };
// Per face, its corners' texture coordinates (u0 v0 u1 v1 u2 v2), where the scene has textures.
layout(std430, binding = 8) readonly buffer FaceUv { float face_uv[]; };

layout(binding = 0) uniform sampler3D probe_coeffs;  // tiled: coefficient k in tile (k % PROBE_TILES_X, k / PROBE_TILES_X)
layout(binding = 1) uniform sampler3D probe_info;    // xyz: offset of a moved probe, w: rel_error, -1 if invalid
layout(binding = 2) uniform sampler3D probe_depth;   // rg: depth moments, texel (tx, ty) of the octahedral map in tile (tx, ty)
uniform int vis_res;                                 // texels per side of the maps; 0: no depth moments

uniform vec3 eye;
uniform int display;
uniform float voxel;
uniform ivec3 grid_min;
uniform ivec3 grid_size;

out vec4 color;

// The textures are read by nearest lookups at texel centres (normalised coordinates), not by
// texelFetch: under llvmpipe, texelFetch finds each fragment's level of detail apart (the per-lane
// loads of the level's strides were among the hottest instructions of Sponza's frame), and the
// lookups cut the instructions of a full-resolution order-8 frame by 15% (docs/bench-viewer.md).
// The textures have one level and nearest filtering (gl::Texture3D), so each lookup returns the
// texel itself. The reciprocal sizes are set once per fragment in main (from textureSize: as
// uniforms they cost 12% more instructions under llvmpipe, measured).
vec3 coeff_texel;  // 1 / the size of probe_coeffs
vec3 tile_step;    // one coefficient tile of probe_coeffs, in texture coordinates
vec3 info_texel;   // 1 / the size of probe_info (the grid)
vec3 depth_texel;  // 1 / the size of probe_depth

// Coefficient k of the probe whose texel in tile 0 has its centre at `texel0` (texture coordinates).
vec3 probe_coefficient(vec3 texel0, int k) {
  return textureLod(probe_coeffs, texel0 + vec3(float(k % PROBE_TILES_X), float(k / PROBE_TILES_X), 0.0) * tile_step, 0.0).rgb;
}

// The octahedral map of directions, [-1, 1]^2 (common/probe_visibility.h octahedral_encode).
vec2 oct_encode(vec3 d) {
  d /= abs(d.x) + abs(d.y) + abs(d.z);
  vec2 p = d.xy;
  if (d.z < 0.0) p = (vec2(1.0) - abs(p.yx)) * vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
  return p;
}

vec2 depth_moments(ivec3 idx, ivec2 t) { return textureLod(probe_depth, (vec3(t.x * grid_size.x + idx.x, t.y * grid_size.y + idx.y, idx.z) + 0.5) * depth_texel, 0.0).rg; }

// Chebyshev's bound that probe idx (at `probe`) sees the point x, cubed (common/probe_visibility.h
// chebyshev_visibility, the moments bilinear over the probe's map as visibility_moments does).
float probe_visibility(ivec3 idx, vec3 probe, vec3 x) {
  vec3 dv = x - probe;
  float r = length(dv);
  if (vis_res == 0 || r <= 0.0) return 1.0;
  vec2 f = clamp((oct_encode(dv / r) + 1.0) * 0.5 * float(vis_res) - 0.5, vec2(0.0), vec2(float(vis_res - 1)));
  ivec2 t0 = min(ivec2(f), ivec2(max(vis_res - 2, 0)));
  ivec2 t1 = min(t0 + 1, ivec2(vis_res - 1));
  vec2 a = f - vec2(t0);
  vec2 m = mix(mix(depth_moments(idx, t0), depth_moments(idx, ivec2(t1.x, t0.y)), a.x),
               mix(depth_moments(idx, ivec2(t0.x, t1.y)), depth_moments(idx, t1), a.x), a.y);
  if (r <= m.x) return 1.0;
  float variance = max(m.y - m.x * m.x, 1e-8 * m.x * m.x + 1e-30);
  float d = r - m.x;
  float w = variance / (variance + d * d);
  return w * w * w;
}

// The fragment's SH weights, per coefficient, set once before the probes are read (globals, not
// parameters: an array parameter would be copied at every call):
//   wn[k] = window_l A_l Y_k(n), so that the irradiance E(n) = sum_k wn[k] C_k;
//   wr[k] = window_l g_l Y_k(r), so that the reflected radiance is ks times sum_k wr[k] C_k, with
//           g_l = 1 for a mirror (L_i(r) itself) and the Phong lobe's zonal factors otherwise.
// Each probe's coefficients then go straight into the two sums, weighted: nothing per coefficient
// is kept across probes (an interpolated field C[k] had cost a read and a write of a vec3 per
// coefficient per probe, which under llvmpipe is memory traffic: docs/bench-viewer.md).
float wn[SH_COUNT];
float wr[SH_COUNT];
vec3 sum_n;  // sum over probes of weight times sum_k wn[k] C_k
vec3 sum_r;  // likewise with wr

// Adds probe idx, weight wt, to the sums; with cosine_only, only to sum_n. It reads the bands
// 0..dense and, above, only the even ones: the fragment's lobes weight no odd band above `dense`,
// exactly (the cosine lobe's A_l is zero for every odd l >= 3, and an odd-integer Phong lobe's
// factor for every odd l above its exponent: common/sh.h clamped_cosine_factors and
// even_bands_above), so no pixel changes. The bands are stepped over, not tested: under llvmpipe
// an `if` or `continue` inside the loop would still run its texel reads for a SIMD group (masked),
// while a loop runs only as long as some fragment of the group needs it.
void add_probe(ivec3 idx, float wt, bool cosine_only, int dense) {
  vec3 pn = vec3(0.0), pr = vec3(0.0);
  vec3 texel0 = (vec3(idx) + 0.5) * coeff_texel;  // its coefficient 0
  for (int l = 0; l <= SH_ORDER; l += (l < dense ? 1 : 2)) {
    for (int k = l * l; k < (l + 1) * (l + 1); ++k) {
      vec3 c = probe_coefficient(texel0, k);
      pn += wn[k] * c;
      if (!cosine_only) pr += wr[k] * c;  // (wr is not set for a cosine lobe)
    }
  }
  sum_n += wt * pn;
  sum_r += wt * pr;
}

// A probe that may light the fragment (there is one at that grid point, in front of the surface's
// plane): its grid index, where it stands (moved off a surface by the bake), and its interpolation
// weight, times its visibility of the fragment once that is tested.
struct Candidate {
  ivec3 idx;
  vec3 at;
  float wt;
};

void main() {
  find_face();
  coeff_texel = 1.0 / vec3(textureSize(probe_coeffs, 0));
  tile_step = vec3(grid_size.xy, 0.0) * coeff_texel;
  info_texel = 1.0 / vec3(grid_size);
  depth_texel = 1.0 / vec3(textureSize(probe_depth, 0));
  vec3 w = normalize(eye - world_pos);
  bool front = dot(face_normal, w) > 0.0;
  vec3 n = front ? face_normal : -face_normal;  // reflectors are two-sided
  int m = face_material[face_id];
  Material mat = materials[m];
  vec3 r = reflect(-w, n);

  // The bands add_probe reads densely: the cosine lobe alone (a Lambertian surface, or the
  // irradiance, error and validity displays) weights no odd band >= 3; a Phong lobe of odd integer
  // exponent n none above n (the material's params.z, 2 for Sponza's n = 1); a mirror every band.
  bool mirror = mat.params.y > 0.5;
  bool cosine_only = display != DISPLAY_RADIANCE || (!mirror && all(equal(mat.ks.rgb, vec3(0.0))));
  int dense = cosine_only ? 2 : mirror ? SH_ORDER : int(mat.params.z);
  {
    // Each lobe's band factors, then its weights in one straight-line pass (sh_eval_scaled, every
    // index a constant): an SH array filled first and weighted in a loop over k had cost a third
    // of the order-8 frame's instructions under llvmpipe (docs/bench-viewer.md).
    float g[SH_ORDER + 1];
    for (int l = 0; l <= SH_ORDER; ++l) g[l] = sh_window[l] * SH_COSINE[l];
    sh_eval_scaled(n, g, wn);
    if (!cosine_only) {
      // Outgoing Phong = Ks (n+2)/(2 pi) integral of L_i cos^n(angle to r) cos(theta_i); cos(theta_i)
      // is taken at the lobe's axis (a zonal lobe then convolves in closed form) and applied below.
      for (int l = 0; l <= SH_ORDER; ++l) g[l] = sh_window[l] * (mirror ? 1.0 : phong_factors[m * (SH_ORDER + 1) + l]);
      sh_eval_scaled(r, g, wr);
    }
  }
  sum_n = vec3(0.0);
  sum_r = vec3(0.0);

  // Interpolate from the eight probes around the fragment.
  vec3 g = world_pos / voxel - vec3(grid_min);
  ivec3 base = ivec3(floor(g));
  vec3 f = g - vec3(base);
  // The point the visibility test is made for: off the surface along its normal and toward the
  // eye (which is always in free space on the visible side), so that neither the surface it lies on
  // nor a wall it touches shadows it wrongly (common/probe_visibility.h).
  vec3 x_vis = world_pos + voxel * (VISIBILITY_NORMAL_BIAS * n + VISIBILITY_VIEW_BIAS * w);
  float weight_sum = 0.0;
  // The eight probes around; where none is usable (a corner beside a solid, where probes are left
  // out, or all of them occluded), the 4x4x4 around with a tent of twice the width; where still
  // none, the eight without the visibility test (the plane test alone).
  //
  // A pass works in stages, each a loop over what the one before kept: the probes there, in front
  // of the surface, with a weight; of those, the ones that see the point; then their coefficients.
  // Under llvmpipe the fragments of a SIMD group run each loop while any of them needs it, and the
  // two sides of every `if`: tests and texel reads inside the 64-probe loop made a group pay for
  // 64 probes' visibility and coefficients whenever one of its fragments fell back (at 1/8 scale
  // they were most of Sponza's shading time: docs/bench-viewer.md). A usable probe's weight is the
  // same either way, and so is the sum up to the order of its terms.
#if WIDE_FALLBACK
  const int most = 64;
#else
  const int most = 8;  // the lean program for moving frames (volume_mode.h): no wide pass
#endif
  Candidate usable[most];
  // (The lean program steps from the eight straight to the eight without the visibility test.)
  for (int pass = 0; pass < 3 && weight_sum <= 0.0; pass += most < 64 ? 2 : 1) {
    bool wide = pass == 1;
    int count = wide ? most : 8;
    int found = 0;
    for (int corner = 0; corner < count; ++corner) {
      ivec3 o = wide ? ivec3(corner & 3, (corner >> 2) & 3, corner >> 4) - ivec3(1) : ivec3(corner & 1, (corner >> 1) & 1, corner >> 2);
      ivec3 idx = base + o;
      if (any(lessThan(idx, ivec3(0))) || any(greaterThanEqual(idx, grid_size))) continue;
      vec4 info = textureLod(probe_info, (vec3(idx) + 0.5) * info_texel, 0.0);
      if (info.w < 0.0) continue;  // no valid probe here
      vec3 probe = voxel * vec3(idx + grid_min) + info.xyz;
      if (dot(probe - world_pos, n) <= 0.0) continue;  // behind the surface: do not reach through walls
      vec3 tw = wide ? max(vec3(0.0), vec3(1.0) - abs(vec3(o) - f) / 2.0) : mix(vec3(1.0) - f, f, vec3(o));
      float wt = tw.x * tw.y * tw.z;
      if (wt <= 0.0) continue;
      usable[found] = Candidate(idx, probe, wt);
      ++found;
    }
    if (pass < 2) {  // the visibility test, keeping the probes that see the point
      int seen = 0;
      for (int i = 0; i < found; ++i) {
        float vis = probe_visibility(usable[i].idx, usable[i].at, x_vis);
        if (vis < VISIBILITY_FLOOR) continue;  // occluded: its light is on the far side of something
        usable[seen] = Candidate(usable[i].idx, usable[i].at, usable[i].wt * vis);
        ++seen;
      }
      found = seen;
    }
    for (int i = 0; i < found; ++i) {
      weight_sum += usable[i].wt;
      add_probe(usable[i].idx, usable[i].wt, cosine_only, dense);
    }
  }
  if (weight_sum <= 0.0) {
    // No probe sees this point: magenta in the validity view, black otherwise.
    color = display == DISPLAY_VALIDITY ? vec4(1.0, 0.0, 1.0, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  vec3 irradiance = sum_n / weight_sum;  // E(n) = sum_k A_l C_k Y_k(n), C interpolated
  if (display == DISPLAY_IRRADIANCE || display == DISPLAY_ERROR || display == DISPLAY_VALIDITY) {
    color = vec4(irradiance / PI, 1.0);
    return;
  }
  vec3 L = front ? mat.ke.rgb : vec3(0.0);
  vec3 reflected = sum_r / weight_sum;
  if (mirror) {
    L += mat.ks.rgb * reflected;
  } else {
    vec3 kd = mat.kd.rgb;
    if (mat.kd.w >= 0.0) {  // Kd times its texture at the fragment
      int b = 6 * face_id;
      vec2 uv = bary.x * vec2(face_uv[b], face_uv[b + 1]) + bary.y * vec2(face_uv[b + 2], face_uv[b + 3]) + bary.z * vec2(face_uv[b + 4], face_uv[b + 5]);
      kd *= albedo_lookup(int(mat.kd.w), uv);
    }
    L += kd / PI * irradiance;
    if (!cosine_only) L += mat.ks.rgb * max(dot(n, r), 0.0) * reflected;
  }
  color = vec4(L, 1.0);
}
