// The per-dispatch parameters (layout.h's DispatchParams) that the host writes before each
// dispatch, for the passes that take any: each reads the fields layout.h notes for it.
#ifndef CAUSTICS_GL_DISPATCH_GLSL
#define CAUSTICS_GL_DISPATCH_GLSL

#include "layout.h"

layout(std140, binding = BINDING_DISPATCH) uniform DispatchBlock { DispatchParams dispatch; };

#endif  // CAUSTICS_GL_DISPATCH_GLSL
