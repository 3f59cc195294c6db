// Exposure, tone mapping and the sRGB transfer function: linear radiance in, display bytes out.
// The window and the PNG screenshots both go through this pass (the EXR keeps the linear values),
// pixel for pixel; a smaller frame of dynamic resolution is then stretched by upscale.frag.
layout(binding = 0) uniform sampler2D radiance;
uniform float exposure;  // a multiplier, 2^stops
uniform int tone;        // TONE_CLAMP, TONE_REINHARD x/(1+x), TONE_ACES filmic (Narkowicz 2015 fit); the prelude defines them
out vec4 color;

vec3 srgb_encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
  vec3 x = exposure * texelFetch(radiance, ivec2(gl_FragCoord.xy), 0).rgb;
  x = max(x, vec3(0.0));  // negative ringing shows black (ACES of a large negative x would be white); common/tone_map.cpp does the same
  if (tone == TONE_REINHARD) x = x / (1.0 + x);
  else if (tone == TONE_ACES) x = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
  color = vec4(srgb_encode(x), 1.0);
}
