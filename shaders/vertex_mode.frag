// Vertex mode: the baked per-vertex SH interpolated across the triangle (barycentric) and evaluated
// toward the camera; mirror vertices (sample_kind 1) in the reflected direction. The same
// reconstruction as common/sh_mesh_query.cpp.
layout(std430, binding = 2) readonly buffer Coeffs { float coeffs[]; };  // ((v * SH_COUNT) + k) * 3 + c
layout(std430, binding = 3) readonly buffer Kinds { int kinds[]; };
layout(std430, binding = 4) readonly buffer Errors { float rel_errors[]; };
// Per vertex, the highest band holding a non-zero coefficient (a Lambertian vertex: 0). Bands above
// it are exactly zero at all three corners, so skipping them changes nothing but the time.
layout(std430, binding = 5) readonly buffer Bands { int top_band[]; };
// Albedo textures (sh_ply.h): per face its corners' (u, v) and its texture index (a float holding
// a small integer exactly; -1 none), per vertex the texture-free diffuse radiance D; the radiance is the stored SH plus
// (T(uv) - 1) D, T the texture's linear value at the fragment (albedo.glsl).
layout(std430, binding = 8) readonly buffer FaceTextures { float face_textures[]; };
layout(std430, binding = 9) readonly buffer Diffuse { float diffuse[]; };
uniform int textured;

uniform vec3 eye;
uniform int display;
uniform float error_scale;  // rel_error shown as red at this value

out vec4 color;

vec3 coefficient(int v, int k) {
  int i = (v * SH_COUNT + k) * 3;
  return vec3(coeffs[i], coeffs[i + 1], coeffs[i + 2]);
}

void main() {
  find_face();
  if (display == DISPLAY_ERROR || display == DISPLAY_VALIDITY) {
    float e = dot(bary, vec3(rel_errors[corners.x], rel_errors[corners.y], rel_errors[corners.z]));
    color = vec4(heat(e / error_scale), 1.0);
    return;
  }
  vec3 w = normalize(eye - world_pos);  // toward the camera
  vec3 dir = w;
  float band[SH_ORDER + 1];
  for (int l = 0; l <= SH_ORDER; ++l) band[l] = sh_window[l];
  if (display == DISPLAY_IRRADIANCE) {
    // The cosine lobe about the normal over pi: the radiance of a Lambertian surface of the same exitance.
    dir = face_normal;
    for (int l = 0; l <= SH_ORDER; ++l) band[l] *= SH_COSINE[l] / PI;
  } else if (kinds[corners.x] == 1) {
    dir = reflect(-w, face_normal);  // a mirror stores incident radiance
  }
  float Y[SH_COUNT];
  sh_eval(dir, Y);
  vec3 L = vec3(0.0);
  int lmax = max(top_band[corners.x], max(top_band[corners.y], top_band[corners.z]));
  for (int l = 0; l <= lmax; ++l) {
    vec3 band_sum = vec3(0.0);
    for (int k = l * l; k < (l + 1) * (l + 1); ++k) {
      vec3 c = bary.x * coefficient(corners.x, k) + bary.y * coefficient(corners.y, k) + bary.z * coefficient(corners.z, k);
      band_sum += c * Y[k];
    }
    L += band[l] * band_sum;
  }
  if (textured != 0 && display == DISPLAY_RADIANCE) {
    int tex = int(face_textures[7 * face_id + 6]);
    if (tex >= 0) {
      int b = 7 * face_id;
      vec2 uv = bary.x * vec2(face_textures[b], face_textures[b + 1]) + bary.y * vec2(face_textures[b + 2], face_textures[b + 3]) +
                bary.z * vec2(face_textures[b + 4], face_textures[b + 5]);
      vec3 d = bary.x * vec3(diffuse[3 * corners.x], diffuse[3 * corners.x + 1], diffuse[3 * corners.x + 2]) +
               bary.y * vec3(diffuse[3 * corners.y], diffuse[3 * corners.y + 1], diffuse[3 * corners.y + 2]) +
               bary.z * vec3(diffuse[3 * corners.z], diffuse[3 * corners.z + 1], diffuse[3 * corners.z + 2]);
      L += (albedo_lookup(tex, uv) - 1.0) * d;
    }
  }
  color = vec4(L, 1.0);
}
