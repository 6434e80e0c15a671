// The three paths of handover.h, each an OpenClBuilder (internal to src/interop).
#pragma once

#include <memory>
#include <string>

#include "interop/handover.h"

namespace caustics::interop::detail {

// What every path shares: the engine, the renderer's sizes, the sort, and the description.
class BuilderBase : public OpenClBuilder {
 public:
  BuilderBase(cl::Engine engine, const gl::Renderer& renderer, cl::SortKind sort)
      : engine_(std::move(engine)),
        grid_(renderer.grid()),
        capacity_(renderer.photon_capacity()),
        sort_(sort) {}

  const cl::DeviceInfo& device() const override { return engine_.device(); }
  cl::SortKind sort() const override { return sort_; }
  Sync sync() const override { return Sync::finish; }
  std::string describe() const override {
    std::string s = "opencl ";
    s += cl::sort_kind_name(sort_);
    s += " on " + engine_.device().summary() + ", " + path_name(path());
    if (path() == Path::external_memory) s += std::string(" (") + sync_name(sync()) + ")";
    return s;
  }

 protected:
  cl::Engine engine_;
  VoxelGrid grid_;
  uint32_t capacity_;  // photons pass 1 writes
  cl::SortKind sort_;
};

// Each path: whether it can run with `device` and the current GL context (and why not), and its
// builder (InputError with the reason where it cannot).
PathSupport probe_gl_sharing(const cl::DeviceInfo& device);
PathSupport probe_external_memory(const cl::DeviceInfo& device);

std::unique_ptr<OpenClBuilder> make_gl_sharing(const gl::Renderer& renderer,
                                               const BuilderOptions& options);
std::unique_ptr<OpenClBuilder> make_external_memory(const gl::Renderer& renderer,
                                                    const BuilderOptions& options);
std::unique_ptr<OpenClBuilder> make_staged(const gl::Renderer& renderer,
                                           const BuilderOptions& options);

}  // namespace caustics::interop::detail
