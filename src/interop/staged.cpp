// The staged path: the last resort, which every pair of drivers runs (PoCL with Mesa in CI). The
// traced map is read back from GL (a synchronising read: it waits for pass 1), sorted by the
// OpenCL engine from host memory, and the sorted map, the voxel array and the valid count are
// uploaded to GL buffers for pass 4. For 1M photons that moves the 32 MB map down, then up and
// down again on the OpenCL side, and 32 + 128 MB (the voxel array) up to GL.
#include "core/error.h"
#include "interop/builders.h"

namespace caustics::interop::detail {
namespace {

class StagedBuilder final : public BuilderBase {
 public:
  StagedBuilder(cl::Engine engine, const gl::Renderer& renderer, cl::SortKind sort)
      : BuilderBase(std::move(engine), renderer, sort),
        traced_(size_t(capacity_) * sizeof(Photon)),
        sorted_(size_t(capacity_) * sizeof(Photon)),
        voxels_(size_t(grid_.cell_count()) * sizeof(VoxelRange)),
        count_(sizeof(uint32_t)) {
    gl::throw_gl_errors("allocating the staged handover's GL buffers");
  }

  Path path() const override { return Path::staged; }
  const gl::Buffer& traced_photons() const override { return traced_; }
  const gl::Buffer& sorted_photons() const override { return sorted_; }
  const gl::Buffer& voxels() const override { return voxels_; }
  const gl::Buffer& valid_count() const override { return count_; }

  void build(uint32_t photons) override {
    if (photons > capacity_)
      throw RuntimeError("the staged handover holds " + std::to_string(capacity_) +
                         " photons, not " + std::to_string(photons));
    const std::vector<Photon> map = traced_.read<Photon>(photons);
    cl::SortResult r = engine_.sort_and_build(map, grid_, sort_);
    if (!r.photons.empty()) sorted_.upload(r.photons.data(), r.photons.size() * sizeof(Photon));
    voxels_.upload(r.voxels.data(), r.voxels.size() * sizeof(VoxelRange));
    count_.upload(&r.valid_count, sizeof(uint32_t));
    times_ = r.times;
  }

  cl::StageTimes last_times() override { return times_; }

 private:
  gl::Buffer traced_, sorted_, voxels_, count_;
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
