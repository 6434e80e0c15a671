// The viewer's display pass: the linear image pass 4 wrote, times the exposure, to 8-bit sRGB
// for the window. The curve is core/image.cpp's tonemap_srgb8, the one a screenshot (PNG) is
// written with, so the window shows what a screenshot saves (tests/view_display_test.cpp
// compares the two).
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) uniform readonly image2D hdr;
layout(rgba8, binding = 1) uniform writeonly image2D ldr;
uniform float exposure;

float srgb(float linear) {
  float v = linear * exposure;
  if (!(v > 0.0f)) return 0.0f;  // also NaN
  if (v >= 1.0f) return 1.0f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * pow(v, 1.0f / 2.4f) - 0.055f;
}

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, imageSize(hdr)))) return;
  vec3 c = imageLoad(hdr, pixel).rgb;
  imageStore(ldr, pixel, vec4(srgb(c.r), srgb(c.g), srgb(c.b), 1.0f));
}
