// The scene loader against arbitrary bytes: every input must load or be refused with an
// InputError (the documented one-line error). Anything else, a crash, a sanitizer report, a
// timeout or a memory blowup, is a finding. Run by tests/fuzz/run.sh (README, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/scene.h"

// Geometry is refused beyond 64 MiB (CAUSTICS_MAX_MEMORY, docs/errors.md): an input may ask for
// a lathe or a water surface of any size in a few bytes, and the loader refuses what does not
// fit; here that keeps each input (and the big shipped scenes among the seeds) fast under the
// sanitizers.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("CAUSTICS_MAX_MEMORY", "64M", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    caustics::load_scene_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const caustics::InputError&) {
  }
  return 0;
}
