// `caustics bench --backend gl` (being built).
#include <cstdio>

#include "commands.h"

namespace caustics::app {

int bench_gl(const BenchOptions& /*options*/) {
  std::fprintf(stderr, "bench --backend gl: not implemented yet\n");
  return 1;
}

}  // namespace caustics::app
