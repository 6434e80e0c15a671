// The viewer's display pass: the linear image pass 4 wrote, times the exposure, to 8-bit sRGB
// for the window, through shared/color.h, the curve a screenshot (PNG) is written with, so the
// window shows what a screenshot saves (tests/view_parts_test.cpp compares the two).
#include "dispatch.glsl"
#include "shared/color.h"

layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) uniform readonly image2D hdr;
layout(rgba8, binding = 1) uniform writeonly image2D ldr;

float srgb(float linear) { return srgb_encode(linear, dispatch.exposure); }

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, imageSize(hdr)))) return;
  vec3 c = imageLoad(hdr, pixel).rgb;
  imageStore(ldr, pixel, vec4(srgb(c.r), srgb(c.g), srgb(c.b), 1.0f));
}
