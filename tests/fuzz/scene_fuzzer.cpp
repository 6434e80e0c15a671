// The scene loader against arbitrary bytes: every input must load or be refused with an
// InputError (the documented one-line error). Anything else, a crash, a sanitizer report, a
// timeout or a memory blowup, is a finding. Run by tests/fuzz/run.sh (README, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    caustics::load_scene_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const caustics::InputError&) {
  }
  return 0;
}
