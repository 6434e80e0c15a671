// Pass 4: ray tracing with the photon gather (shared/trace.h's shade_pixel), one invocation per
// pixel, into an rgba32f image; y = 0 is the top row, as in the CPU's Image.
#include "bindings.glsl"
#include "layout.h"
#include "shared/trace.h"

layout(local_size_x = RENDER_TILE, local_size_y = RENDER_TILE) in;
layout(rgba32f, binding = BINDING_IMAGE) uniform writeonly image2D image;

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= FRAME.image_size.x || pixel.y >= FRAME.image_size.y) return;
  imageStore(image, ivec2(pixel), vec4(shade_pixel(SCENE pixel), 1.0f));
}
