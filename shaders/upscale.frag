// Dynamic resolution's stretch (docs/VIEWER.md): the tone-mapped bytes of a smaller frame, sampled
// bilinearly over the viewport. Tone mapping ran at the small frame's pixels before it, so the
// window's pixels pay for one filtered byte fetch each and no transfer function.
layout(binding = 0) uniform sampler2D image;
in vec2 uv;
out vec4 color;
void main() { color = vec4(texture(image, uv).rgb, 1.0); }
