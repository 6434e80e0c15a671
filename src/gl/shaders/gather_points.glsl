// The deferred gather's points (layout.h's GatherPoint): render.comp writes them, gather.comp
// and gather_shared.comp read them. Include after bindings.glsl and layout.h; a pass that writes
// defines GATHER_POINTS_ACCESS (empty: read-write, or writeonly) first.
#ifndef CAUSTICS_GL_GATHER_POINTS_GLSL
#define CAUSTICS_GL_GATHER_POINTS_GLSL

#ifndef GATHER_POINTS_ACCESS
#define GATHER_POINTS_ACCESS readonly
#endif
layout(std430, binding = BINDING_GATHER_POINTS) GATHER_POINTS_ACCESS buffer GatherPointBlock {
  GatherPoint gather_points[];
};
// The points each pixel recorded, in its planes and its overflow chain.
layout(std430, binding = BINDING_GATHER_COUNTS) GATHER_POINTS_ACCESS buffer GatherCountBlock {
  uint gather_counts[];
};

// Where pixel `pixel`'s point j + 1 is, after its point j (`point`): plane j + 1 up to
// `planes` (SharedGathersHeader's), then the chain that starts at the last plane's point. Point
// 0 is at `pixel`.
uint next_gather_point(uint j, uint pixel, uint pixels, uint planes, GatherPoint point) {
  return j + 1u < planes ? (j + 1u) * pixels + pixel : point.next;
}

#endif  // CAUSTICS_GL_GATHER_POINTS_GLSL
