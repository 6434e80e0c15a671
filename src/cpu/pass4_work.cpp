// Pass 4's work, counted: the shared pass-4 code compiled a second time, with PASS4_COUNT
// (shared/prelude.h) counting each ray, voxel read and photon visit into the thread's counters.
// The copy lives in its own namespace (caustics::counted), so it is a separate set of functions
// from the ones that shade, and the hooks cost those nothing.

// Before any shared header: prelude.h defines it as nothing where it is not defined yet.
#define PASS4_COUNT(counter, n) ::caustics::cpu::count_##counter(n)

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <vector>

#include "cpu/parallel.h"
#include "cpu/pipeline.h"
#include "shared/grid.h"
#include "shared/types.h"

namespace caustics::cpu {
namespace {

// One worker's counts, and the photons visited by each of its gathers.
struct Counting {
  Pass4Work work;
  uint64_t gather_visits = 0;  // the current gather's
  bool in_gather = false;
  std::vector<uint32_t> per_gather;
  uint32_t pixel_gathers = 0;  // the current pixel's, this one included
  uint32_t pixel_gather = 0;   // which of the pixel's gathers the current one is

  void end_gather() {
    if (in_gather) {
      per_gather.push_back(uint32_t(std::min<uint64_t>(gather_visits, UINT32_MAX)));
      if (pixel_gather >= 2) {
        ++work.late_gathers;
        work.late_visited_max = std::max(work.late_visited_max, gather_visits);
      }
    }
    in_gather = false;
    gather_visits = 0;
  }
  void start_pixel() { pixel_gathers = 0; }  // the last pixel's gather ended with it
  void end_pixel() {
    end_gather();
    ++work.pixels_by_points[std::min<size_t>(pixel_gathers, Pass4Work::kPointBins - 1)];
  }
};
thread_local Counting* counting = nullptr;

// The counters that only add up, each a hook of its own name; gathers and visited also mark
// where a gather starts and what it visits.
#define CAUSTICS_SUMMED_COUNTERS(X)                                                       \
  X(rays) X(shadow_rays) X(within) X(voxel_reads) X(search_reads) X(node_tests)          \
  X(primitive_tests) X(metaball_tests) X(metaball_culled) X(metaball_segments)           \
  X(sphere_segments) X(bernstein_steps) X(polish_steps)
#define CAUSTICS_COUNT_HOOK(name) \
  inline void count_##name(uint n) { counting->work.name += n; }
CAUSTICS_SUMMED_COUNTERS(CAUSTICS_COUNT_HOOK)
#undef CAUSTICS_COUNT_HOOK
inline void count_gathers(uint n) {
  counting->end_gather();
  counting->pixel_gather = counting->pixel_gathers++;
  counting->work.gathers += n;
  counting->in_gather = true;
}
inline void count_visited(uint n) {
  counting->work.visited += n;
  counting->gather_visits += n;
}

}  // namespace
}  // namespace caustics::cpu

// shared/types.h and grid.h came in above, in namespace caustics; what trace.h brings in now
// (intersection, optics, kernels, sampling, voxel keys, the passes) goes to caustics::counted.
#undef CAUSTICS_BEGIN
#undef CAUSTICS_END
#define CAUSTICS_BEGIN \
  namespace caustics { \
  namespace counted {
#define CAUSTICS_END \
  }                  \
  }
#include "shared/trace.h"

namespace caustics::cpu {

Pass4Work count_pass4_work(const SceneBuffers& scene, unsigned threads) {
  const uint w = scene.frame.image_size.x, h = scene.frame.image_size.y;
  std::mutex mutex;
  Pass4Work total;
  std::vector<uint32_t> per_gather;
  parallel_for(h, 4, threads, [&](size_t b, size_t e) {
    Counting c;
    counting = &c;
    for (size_t y = b; y < e; ++y)
      for (uint x = 0; x < w; ++x) {
        c.start_pixel();
        counted::shade_pixel(scene, uvec2(x, uint(y)));
        c.end_pixel();
      }
    counting = nullptr;
    std::lock_guard<std::mutex> lock(mutex);
#define CAUSTICS_ADD_COUNT(name) total.name += c.work.name;
    CAUSTICS_SUMMED_COUNTERS(CAUSTICS_ADD_COUNT)
#undef CAUSTICS_ADD_COUNT
    total.gathers += c.work.gathers;
    total.visited += c.work.visited;
    total.late_gathers += c.work.late_gathers;
    total.late_visited_max = std::max(total.late_visited_max, c.work.late_visited_max);
    for (size_t k = 0; k < Pass4Work::kPointBins; ++k)
      total.pixels_by_points[k] += c.work.pixels_by_points[k];
    per_gather.insert(per_gather.end(), c.per_gather.begin(), c.per_gather.end());
  });
  total.pixels = uint64_t(w) * h;
  if (!per_gather.empty()) {
    auto at = [&](double q) {
      const size_t k = std::min(per_gather.size() - 1, size_t(q * double(per_gather.size())));
      std::nth_element(per_gather.begin(), per_gather.begin() + std::ptrdiff_t(k),
                       per_gather.end());
      return double(per_gather[k]);
    };
    total.visited_p50 = at(0.5);
    total.visited_p99 = at(0.99);
    total.visited_max = *std::max_element(per_gather.begin(), per_gather.end());
  }
  return total;
}

}  // namespace caustics::cpu
