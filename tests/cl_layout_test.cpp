// shared/types.h compiled as OpenCL C lays every struct out as C++ (and std430) do: the OpenCL
// compiler of the test's device reports each struct's size and its members' offsets.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "cl/clhpp.h"
#include "cl/program.h"
#include "cl_testing.h"
#include "shared/types.h"

namespace caustics {
namespace {

// Every struct of types.h with every member, in declaration order.
#define CAUSTICS_LAYOUT(S, M)                                                                     \
  S(Material) M(Material, color) M(Material, type) M(Material, absorption) M(Material, ior)       \
  M(Material, dispersion) M(Material, outside_ior) M(Material, outside_absorption)                \
  M(Material, pad0)                                                                               \
  S(Shape) M(Shape, type) M(Shape, material) M(Shape, first) M(Shape, count)            \
  M(Shape, p0) M(Shape, p1)                                                                       \
  S(Blob) M(Blob, center) M(Blob, radius) M(Blob, weight) M(Blob, inv_radius2)                   \
  M(Blob, iso_radius) M(Blob, pad1)                                                               \
  S(Light) M(Light, type) M(Light, grid_x) M(Light, grid_y) M(Light, first_photon)                \
  M(Light, position) M(Light, shadow_samples) M(Light, power) M(Light, pad0) M(Light, corner)     \
  M(Light, pad1) M(Light, edge_u) M(Light, pad2) M(Light, edge_v) M(Light, pad3)                  \
  S(Camera) M(Camera, position) M(Camera, tan_half_fov) M(Camera, forward) M(Camera, aspect)      \
  M(Camera, right) M(Camera, pad0) M(Camera, up) M(Camera, pad1)                                  \
  S(FrameParams) M(FrameParams, camera) M(FrameParams, image_size) M(FrameParams, max_depth)      \
  M(FrameParams, gather_kernel) M(FrameParams, gather) M(FrameParams, shape_count)                \
  M(FrameParams, light_count) M(FrameParams, photon_count) M(FrameParams, grid_origin)            \
  M(FrameParams, eps) M(FrameParams, grid_dims) M(FrameParams, flags) M(FrameParams, ambient)     \
  M(FrameParams, seed) M(FrameParams, background) M(FrameParams, emitted_photons)                 \
  M(FrameParams, cell) M(FrameParams, scene_scale) M(FrameParams, pixel_offset_x) M(FrameParams, pixel_offset_y)      \
  M(FrameParams, unbounded_count) M(FrameParams, node_count) M(FrameParams, time)                 \
  M(FrameParams, min_cell)                                                                            \
  S(Primitive) M(Primitive, v0) M(Primitive, v1) M(Primitive, v2) M(Primitive, shape)             \
  S(Vertex) M(Vertex, position) M(Vertex, pad0) M(Vertex, normal) M(Vertex, pad1)                 \
  S(BvhNode) M(BvhNode, lo) M(BvhNode, first) M(BvhNode, hi) M(BvhNode, count)                    \
  S(Photon) M(Photon, position) M(Photon, flags) M(Photon, power) M(Photon, wavelength)           \
  S(VoxelRange) M(VoxelRange, begin) M(VoxelRange, end)                                           \
  S(Ray) M(Ray, origin) M(Ray, tmin) M(Ray, dir) M(Ray, tmax)                                     \
  S(Hit) M(Hit, position) M(Hit, t) M(Hit, normal) M(Hit, material) M(Hit, shading) M(Hit, shape)

std::vector<uint> cpp_layout() {
  std::vector<uint> v;
#define SIZE(S) v.push_back(uint(sizeof(S)));
#define OFFSET(S, m) v.push_back(uint(offsetof(S, m)));
  CAUSTICS_LAYOUT(SIZE, OFFSET)
#undef SIZE
#undef OFFSET
  return v;
}

// A kernel that writes the same list as the device's compiler lays it out.
std::string layout_kernel() {
  std::string k = "kernel void layout_report(global uint* out) {\n  uint k = 0u;\n";
#define SIZE(S) k += "  out[k++] = (uint)sizeof(" #S ");\n";
#define OFFSET(S, m) \
  k += "  { " #S " s; out[k++] = (uint)((private char*)&s." #m " - (private char*)&s); }\n";
  CAUSTICS_LAYOUT(SIZE, OFFSET)
#undef SIZE
#undef OFFSET
  return k + "}\n";
}

}  // namespace

namespace ocl = ::cl;  // the bindings (caustics::cl is the engine)

TEST(ClLayout, SharedStructsHaveTheCppLayout) {
  CAUSTICS_CL_SKIP_WITHOUT_PLATFORM();
  cl::Engine* engine = cl::testing::shared_engine();
  ASSERT_NE(engine, nullptr);
  const cl::NativeHandles h = engine->native();
  const std::vector<uint> want = cpp_layout();
  try {
    // What the kernels see: common.cl's includes (the prelude's OpenCL branch, types.h).
    const std::string source = cl::program_source("cl/kernels/common.cl") + layout_kernel();
    ocl::Context context(h.context, true);
    ocl::Program program(context, source);
    try {
      program.build({ocl::Device(h.device, true)}, cl::build_options(engine->device()).c_str());
    } catch (const ocl::BuildError&) {
      FAIL() << program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(ocl::Device(h.device, true));
    }
    ocl::Buffer out(context, CL_MEM_WRITE_ONLY, want.size() * sizeof(uint));
    ocl::Kernel kernel(program, "layout_report");
    kernel.setArg(0, out);
    ocl::CommandQueue queue(h.queue, true);
    queue.enqueueNDRangeKernel(kernel, ocl::NullRange, ocl::NDRange(1), ocl::NDRange(1));
    std::vector<uint> got(want.size());
    queue.enqueueReadBuffer(out, CL_TRUE, 0, got.size() * sizeof(uint), got.data());
    EXPECT_EQ(got, want);
  } catch (const ocl::Error& e) {
    FAIL() << e.what() << " " << cl::error_name(e.err());
  }
}

}  // namespace caustics
