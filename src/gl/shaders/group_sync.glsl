// The barrier of a work group whose invocations share memory: Mesa's barrier() alone does not
// make the shared-memory writes before it (atomics included) visible after it, so every pass
// that shares memory synchronises through this.
#ifndef CAUSTICS_GL_GROUP_SYNC_GLSL
#define CAUSTICS_GL_GROUP_SYNC_GLSL

// Shared-memory writes before it are visible to the whole group after it. Every invocation of
// the group must call it, in uniform control flow.
void group_sync() {
  memoryBarrierShared();
  barrier();
}

#endif  // CAUSTICS_GL_GROUP_SYNC_GLSL
