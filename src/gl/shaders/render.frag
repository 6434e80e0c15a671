// Pass 4 as the paper ran it: a W x H rectangle, one fragment per pixel, with the same
// shade_pixel() as render.comp. Row r of the target holds image row r (y = 0 at the top), as
// the compute pass writes it.
#define BVH_STACK_PACKED     // as render.comp
#define METABALL_PLAIN_WALK  // as render.comp
#include "bindings.glsl"
#include "shared/trace.h"

layout(location = 0) out vec4 color;

void main() {
  color = vec4(shade_pixel(SCENE uvec2(gl_FragCoord.xy)), 1.0f);
}
