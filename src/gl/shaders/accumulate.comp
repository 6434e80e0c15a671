// The viewer's running sum of frames (view/display.h's FrameAccumulator): sum = keep * sum +
// image. keep = 1 adds a progressive pass, 0 starts again, and a value between keeps a moving
// scene's short temporal average; the display divides by the sum's weight.
#include "dispatch.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba32f, binding = 0) uniform readonly image2D image;
layout(rgba32f, binding = 1) uniform image2D sum;

void main() {
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, imageSize(image)))) return;
  vec4 before = dispatch.keep > 0.0f ? imageLoad(sum, pixel) * dispatch.keep : vec4(0.0f);
  imageStore(sum, pixel, vec4(before.rgb + imageLoad(image, pixel).rgb, 1.0f));
}
