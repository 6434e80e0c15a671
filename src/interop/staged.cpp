// The staged path: the last resort, which every pair of drivers runs (PoCL with Mesa in CI). The
// traced map is read back from GL (a synchronising read: it waits for pass 1), sorted by the
// OpenCL engine from host memory, and the sorted map, the voxel array and the valid count are
// uploaded to GL buffers for pass 4. For 1M photons that moves the 32 MB map down, then up and
// down again on the OpenCL side, and 32 + 128 MB (the voxel array) up to GL.
#include "core/error.h"
#include "interop/builders.h"

namespace caustics::interop::detail {
namespace {

class StagedBuilder final : public GlBufferBuilder {
 public:
  using GlBufferBuilder::GlBufferBuilder;

  HandoverPath path() const override { return HandoverPath::staged; }

  void build(uint32_t photons, const VoxelGrid& grid) override {
    if (photons > capacity_)
      throw RuntimeError("the staged handover holds " + std::to_string(capacity_) +
                         " photons, not " + std::to_string(photons));
    const std::vector<Photon> map = traced_.read<Photon>(photons);
    cl::SortResult r = engine_.sort_and_build(map, grid, sort_);
    if (!r.photons.empty()) sorted_.upload(r.photons.data(), r.photons.size() * sizeof(Photon));
    voxels_.upload(r.voxels.data(), r.voxels.size() * sizeof(VoxelRange));
    count_.upload(&r.valid_count, sizeof(uint32_t));
    times_ = r.times;
  }

  cl::StageTimes last_times() override { return times_; }

 private:
  cl::StageTimes times_;
};

}  // namespace

std::unique_ptr<OpenClBuilder> make_staged(const gl::Renderer& renderer,
                                           const BuilderOptions& options) {
  cl::EngineOptions engine_options;
  engine_options.device = options.device;
  return std::make_unique<StagedBuilder>(cl::Engine(engine_options), renderer, options.sort);
}

}  // namespace caustics::interop::detail
