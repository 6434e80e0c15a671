// The three paths of handover.h, each an OpenClBuilder (internal to src/interop).
#pragma once

#include <memory>
#include <string>

#include "interop/handover.h"

namespace caustics::interop::detail {

// What every path shares: the engine, the renderer's sizes, the sort, and the description.
class BuilderBase : public OpenClBuilder {
 public:
  BuilderBase(cl::Engine engine, const gl::Renderer& renderer, SortMethod sort)
      : engine_(std::move(engine)),
        cells_(renderer.voxel_capacity()),
        capacity_(renderer.photon_capacity()),
        sort_(sort) {}

  const cl::DeviceInfo& device() const override { return engine_.device(); }
  SortMethod sort() const override { return sort_; }
  HandoverSync sync() const override { return HandoverSync::finish; }
  std::string describe() const override {
    std::string s = "opencl ";
    s += name_of(sort_);
    s += " on " + engine_.device().summary() + ", " + name_of(path());
    if (path() == HandoverPath::external_memory) s += std::string(" (") + name_of(sync()) + ")";
    return s;
  }

 protected:
  cl::Engine engine_;
  uint64_t cells_;     // voxels the voxel array holds: any frame's grid fits
  uint32_t capacity_;  // photons pass 1 writes
  SortMethod sort_;
};

// A builder whose four buffers are ordinary GL buffers it owns (the staged and gl_sharing paths;
// the external-memory path puts its buffers on imported memory instead).
class GlBufferBuilder : public BuilderBase {
 public:
  GlBufferBuilder(cl::Engine engine, const gl::Renderer& renderer, SortMethod sort)
      : BuilderBase(std::move(engine), renderer, sort),
        traced_(size_t(capacity_) * sizeof(Photon)),
        sorted_(size_t(capacity_) * sizeof(Photon)),
        voxels_(size_t(cells_) * sizeof(VoxelRange)),
        count_(sizeof(uint32_t)) {
    gl::throw_gl_errors("allocating the handover's GL buffers");
  }

  const gl::Buffer& traced_photons() const override { return traced_; }
  const gl::Buffer& sorted_photons() const override { return sorted_; }
  const gl::Buffer& voxels() const override { return voxels_; }
  const gl::Buffer& valid_count() const override { return count_; }

 protected:
  gl::Buffer traced_, sorted_, voxels_, count_;
};

// Each path: whether it can run with `device` (the one options.device selects) and the current
// GL context, and why not; and its builder, or null with the reason in *why where it cannot
// run (the probe's reason: the builder makes the same checks once, not twice).
PathSupport probe_gl_sharing(const cl::DeviceInfo& device);
PathSupport probe_external_memory(const cl::DeviceInfo& device);

std::unique_ptr<OpenClBuilder> make_gl_sharing(const gl::Renderer& renderer,
                                               const BuilderOptions& options,
                                               const cl::DeviceInfo& device, std::string* why);
std::unique_ptr<OpenClBuilder> make_external_memory(const gl::Renderer& renderer,
                                                    const BuilderOptions& options,
                                                    const cl::DeviceInfo& device, std::string* why);
std::unique_ptr<OpenClBuilder> make_staged(const gl::Renderer& renderer,
                                           const BuilderOptions& options);

}  // namespace caustics::interop::detail
