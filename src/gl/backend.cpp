#include "gl/backend.h"

#include <algorithm>
#include <cstddef>

#include "core/bvh.h"
#include "core/error.h"
#include "gl/gpu_scene.h"
#include "gl/kernel.h"
#include "gl/shaders/layout.h"

namespace caustics::gl {
namespace {

std::string mib(uint64_t bytes) {
  return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

// The pass boundaries a frame stamps (GL_TIMESTAMP): begin, animated, prepared, traced,
// sorted, built, ray trees done, rendered.
constexpr int kStamps = 8;

}  // namespace

Availability probe() {
  Availability a;
  std::string reason;
  std::unique_ptr<HeadlessContext> context = HeadlessContext::try_create({}, &reason);
  if (!context) {
    a.reason = reason;
    return a;
  }
  a.available = true;
  a.software = context->is_software();
  a.device = context->info().summary();
  return a;
}

// ---- Limits ------------------------------------------------------------------------------------

namespace {
// The deferred gather's points for an image of `pixels`: its planes (GATHER_SLOTS, or more
// for DEFERRED_PLANES), then the overflow.
uint64_t gather_point_bytes(uint64_t pixels, uint32_t planes = GATHER_SLOTS) {
  return (planes + GATHER_OVERFLOW_PLANES) * pixels * sizeof(GatherPoint);
}
}  // namespace

uint64_t Renderer::memory_bytes(uint32_t photons, uint64_t cells, uint32_t width, uint32_t height) {
  // The image (rgba32f) and the deferred gather's points, counts, and four lists of pixels
  // (shared gathers narrow and wide, pixels to trace again, pixels past the planes). The points
  // as the chained kernel keeps them; the planes kernel's take more (up to
  // FrameOptions::gather_planes planes), where the storage block allows.
  const uint64_t pixels = uint64_t(width) * height;
  return uint64_t(photons) * sizeof(Photon) + pixels * (16 + 5 * sizeof(uint32_t)) +
         gather_point_bytes(pixels) + MapBuilder::memory_bytes(photons, cells);
}

void Renderer::check_limits(const DeviceInfo& device, uint32_t photons, uint64_t cells,
                            uint32_t width, uint32_t height, uint32_t gather) {
  const uint64_t map_bytes = uint64_t(photons) * sizeof(Photon);
  if (map_bytes > uint64_t(device.max_storage_block_size)) {
    throw InputError("the photon map of " + std::to_string(photons) + " photons needs " +
                     mib(map_bytes) + " in one storage buffer, more than " +
                     "GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + mib(device.max_storage_block_size) +
                     ") of " + device.renderer);
  }
  if (group_count(photons, PHOTON_GROUP_SIZE) > uint64_t(device.max_group_count[0])) {
    throw InputError(std::to_string(photons) + " photons need " +
                     std::to_string(group_count(photons, PHOTON_GROUP_SIZE)) +
                     " work groups, more than GL_MAX_COMPUTE_WORK_GROUP_COUNT (" +
                     std::to_string(device.max_group_count[0]) + ") of " + device.renderer);
  }
  if (width > device.max_texture_size || height > device.max_texture_size) {
    throw InputError("an image of " + std::to_string(width) + " x " + std::to_string(height) +
                     " exceeds GL_MAX_TEXTURE_SIZE (" + std::to_string(device.max_texture_size) +
                     ") of " + device.renderer);
  }
  const bool builds = gather == GATHER_VOXEL || gather == GATHER_LEXICOGRAPHIC;
  if (builds) MapBuilder::check_limits(device, photons, cells);
  const uint64_t bytes = memory_bytes(photons, builds ? cells : 0, width, height);
  if (device.dedicated_memory_kb > 0 && bytes > uint64_t(device.dedicated_memory_kb) * 1024) {
    throw InputError("the frame needs " + mib(bytes) + " of GPU memory, more than the " +
                     mib(uint64_t(device.dedicated_memory_kb) * 1024) + " of " + device.renderer);
  }
}

// ---- The renderer
// ----------------------------------------------------------------------------------

struct Renderer::Gpu {
  GpuScene scene;
  Buffer photons;                       // pass 1's map, in emission order
  Buffer stats;                         // FrameStats
  Texture image;                        // rgba32f, W x H
  std::unique_ptr<MapBuilder> builder;  // voxel and lexicographic gathers
  ComputeKernel trace;
  ComputeKernel trace_counting;  // with the histogram fused (compiled on first use)
  ComputeKernel grid;            // lays a GRID_PHOTONS frame's grid (compiled on first use)
  // Pass 4 with each gather made in its ray tree (--inline-gather, or a device whose storage
  // blocks cannot hold the deferred gather's points), compiled on first use: the largest
  // program, which the default frame does not run.
  ComputeKernel render;
  ComputeKernel render_plain;  // --gather none: without gather code (compiled on first use)
  // The deferred gather (made on first use): the ray trees that record their diffuse points,
  // the gathers one pixel per invocation, those a work group shares; and their buffers.
  // DEFERRED_GATHER's ray trees chain a pixel's later points, DEFERRED_PLANES' keep them all
  // in planes and DEFERRED_TAIL's trace the pixels with more again (render.comp).
  ComputeKernel render_deferred, render_planes, render_tail, gather, gather_narrow, gather_wide,
      render_retrace;
  uint32_t render_planes_count = 0;  // the planes render_planes was compiled for
  Buffer gather_points;   // GatherPoint, (planes + GATHER_OVERFLOW_PLANES) x W x H
  Buffer gather_counts;   // uint per pixel
  Buffer shared_gathers;  // SharedGathersHeader, then its four lists of a place per pixel
  // DEFERRED_PLANES frames' headers, copied after their tails, and the fences that say when a
  // copy can be read without waiting: a ring indexed by frame number, as the stamps.
  Buffer plane_headers;
  GLsync plane_fences[Renderer::kTimedFrames] = {};
  uint32_t planes_wanted = GATHER_SLOTS + GATHER_OVERFLOW_PLANES;  // the most points seen
  // Pass-boundary stamps of the last kTimedFrames frames, a ring indexed by frame number, so
  // that a frame's times can be read once the GPU is done with it, without waiting.
  Query stamps[Renderer::kTimedFrames][kStamps];
  // The rasterised mode (made on first use).
  Program raster_trace;
  DispatchBlock raster_params;  // raster_trace's
  Program raster_render;
  VertexArray vertex_array;   // empty: the triangle's corners come from gl_VertexID
  Framebuffer photon_target;  // no attachments, PX x PY: the fragments write the map
  Framebuffer image_target;   // the image texture

  // Animated geometry (scenes with water): the vertices moved, the BVH refitted on the GPU.
  ComputeKernel water, refit;
  Buffer waters, waves, refit_order;
  std::vector<WaterSurface> water_surfaces;
  std::vector<uint32_t> refit_levels;  // BvhLevels::level_offsets
  float animated_time = 0.0f;          // where the vertices in scene's buffers stand

  explicit Gpu(const Scene& s) : scene(s) {
    if (s.waters.empty()) return;
    water = ComputeKernel("gl/shaders/water.comp");
    refit = ComputeKernel("gl/shaders/refit.comp");
    waters = Buffer::from_vector(s.waters);
    waves = Buffer::from_vector(s.waves);
    water_surfaces = s.waters;
    BvhLevels levels = bvh_levels(s.nodes);
    refit_order = Buffer::from_vector(levels.nodes);
    refit_levels = levels.level_offsets;
  }
  ~Gpu() {
    for (GLsync fence : plane_fences)
      if (fence) glDeleteSync(fence);
  }
};

// Moves the water to the frame's time and refits the BVH to it: one dispatch per surface, then
// one per level of the refit order, each after the last's writes.
void Renderer::animate(const FrameParams& frame) {
  Gpu& gpu = *gpu_;
  if (gpu.water_surfaces.empty() || frame.time == gpu.animated_time) return;
  gpu.waters.bind_storage(BINDING_WATERS);
  gpu.waves.bind_storage(BINDING_WAVES);
  gpu.refit_order.bind_storage(BINDING_REFIT_ORDER);
  for (uint32_t i = 0; i < gpu.water_surfaces.size(); ++i) {
    const WaterSurface& w = gpu.water_surfaces[i];
    DispatchParams params{};
    params.count = (w.cells_x + 1u) * (w.cells_z + 1u);
    params.first = i;
    gpu.water.dispatch(params, group_count(params.count, 256));
  }
  for (size_t level = 0; level + 1 < gpu.refit_levels.size(); ++level) {
    shader_write_barrier();
    DispatchParams params{};
    params.first = gpu.refit_levels[level];
    params.count = gpu.refit_levels[level + 1] - params.first;
    gpu.refit.dispatch(params, group_count(params.count, 256));
  }
  shader_write_barrier();
  gpu.animated_time = frame.time;
}

int64_t flat_primitive_count(const Scene& scene) {
  for (const Shape& shape : scene.shapes) {
    if (shape.type == SHAPE_MESH) return -1;
  }
  const size_t bounded = scene.prims.size() - scene.unbounded_count;
  return bounded <= MAX_FLAT_PRIMITIVES ? int64_t(bounded) : -1;
}

uint32_t trace_stack_size(uint32_t max_depth) {
  for (uint32_t size : {6u, 9u}) {
    if (max_depth + 1 <= size) return size;
  }
  return MAX_TRACE_DEPTH + 1;
}

Renderer::Sizes Renderer::sizes_of(const Scene& scene, const RenderSettings& settings) {
  Sizes s;
  s.photons = emitted_photon_count(scene);
  // The paper's photon rectangle: the light's grid; several lights' photons in rows of 4096.
  const uint32_t width = scene.lights.size() == 1 ? scene.lights[0].grid_x : 4096u;
  s.raster_width = std::max(1u, std::min(s.photons, width));
  s.shapes = scene.shapes.size();
  s.materials = scene.materials.size();
  s.blobs = scene.blobs.size();
  s.vertices = scene.vertices.size();
  s.prims = scene.prims.size();
  s.nodes = scene.nodes.size();
  for (const Shape& shape : scene.shapes) s.shape_types |= 1u << shape.type;
  for (const Material& material : scene.materials) s.material_types |= 1u << material.type;
  s.flat_prims = flat_primitive_count(scene);
  s.trace_stack = trace_stack_size(settings.max_depth);
  s.lights = scene.lights.size();
  s.grid_mode = settings.grid;
  s.cells = caustics::voxel_capacity(scene, settings);
  if (settings.grid == GRID_BOUNDS) {
    const VoxelGrid grid = make_voxel_grid(scene, min_cell(settings), settings.max_voxels);
    s.grid_origin = grid.origin;
    s.eps = grid.cell;
    s.grid_dims = grid.dims;
  }
  return s;
}

Renderer::Renderer(const Scene& scene, const RenderSettings& settings)
    : device_(query_device_info()) {
  grid_ = initial_grid(scene, settings);
  frame_ = make_frame_params(scene, settings, grid_);
  sizes_ = sizes_of(scene, settings);
  bounds_lo_ = scene.bounds_min;
  bounds_hi_ = scene.bounds_max;
  const uint32_t photons = frame_.emitted_photons;
  check_limits(device_, photons, settings.gather == GATHER_VOXEL ? sizes_.cells : 1, settings.image_width,
               settings.image_height, settings.gather);
  frame_.photon_count = photons;  // brute force gathers the whole map; the builds overwrite it
  // The scene's arrays each live in one storage block: a mesh too big for the device's.
  auto check_array = [&](const char* what, uint64_t bytes, uint64_t count) {
    if (bytes > uint64_t(device_.max_storage_block_size))
      throw InputError("scene '" + scene.name + "': its " + std::to_string(count) + " " + what +
                       " take " + mib(bytes) + ", more than GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" +
                       mib(uint64_t(device_.max_storage_block_size)) + ") of " + device_.renderer);
  };
  check_array("vertices", scene.vertices.size() * sizeof(Vertex), scene.vertices.size());
  check_array("primitives (triangles and shapes)", scene.prims.size() * sizeof(Primitive),
              scene.prims.size());
  check_array("BVH nodes", scene.nodes.size() * sizeof(BvhNode), scene.nodes.size());
  raster_width_ = sizes_.raster_width;
  raster_height_ = std::max(1u, (photons + raster_width_ - 1) / raster_width_);

  gpu_ = std::make_unique<Gpu>(scene);
  gpu_->photons = Buffer(size_t(photons) * sizeof(Photon));
  gpu_->stats = Buffer(sizeof(FrameStats));
  prepare_builder(settings.gather);
  allocate_image(settings.image_width, settings.image_height);
  GLuint id = 0;
  for (auto& frame_stamps : gpu_->stamps) {
    for (Query& q : frame_stamps) {
      glCreateQueries(GL_TIMESTAMP, 1, &id);
      q = Query(id);
    }
  }
  gpu_->trace = ComputeKernel("gl/shaders/trace.comp", scene_defines());
  throw_gl_errors("creating the GL renderer");
}

Defines Renderer::scene_defines(Defines defines) const {
  defines.push_back({"SCENE_SHAPE_TYPES", std::to_string(sizes_.shape_types) + "u"});
  defines.push_back({"SCENE_MATERIAL_TYPES", std::to_string(sizes_.material_types) + "u"});
  defines.push_back({"TRACE_STACK_SIZE", std::to_string(sizes_.trace_stack)});
  if (sizes_.flat_prims >= 0)
    defines.push_back({"SCENE_FLAT_PRIMITIVES", std::to_string(sizes_.flat_prims) + "u"});
  return defines;
}

void Renderer::allocate_image(uint32_t width, uint32_t height) {
  GLuint id = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &id);
  gpu_->image = Texture(id);
  glTextureStorage2D(id, 1, GL_RGBA32F, GLsizei(width), GLsizei(height));
  // The rasterised pass 4 draws into the image: point its framebuffer at the new one.
  if (gpu_->image_target)
    glNamedFramebufferTexture(gpu_->image_target.id(), GL_COLOR_ATTACHMENT0, id, 0);
}

bool Renderer::accepts(const Scene& scene, const RenderSettings& settings) const {
  try {
    return sizes_of(scene, settings) == sizes_;
  } catch (const InputError&) {
    return false;  // a grid over the limit: the constructor says why
  }
}

void Renderer::update(const Scene& scene, const RenderSettings& settings) {
  if (!accepts(scene, settings)) {
    throw InputError("the photon grid, voxel grid or scene arrays changed: make a new renderer");
  }
  if (sizes_.grid_mode != GRID_BOUNDS) grid_ = initial_grid(scene, settings);  // eps may change
  bounds_lo_ = scene.bounds_min;
  bounds_hi_ = scene.bounds_max;
  FrameParams frame = make_frame_params(scene, settings, grid_);  // checks depth and size
  frame.photon_count = frame.emitted_photons;
  if (frame.image_size != frame_.image_size) {
    const uint32_t w = frame.image_size.x;
    const uint32_t h = frame.image_size.y;
    check_limits(device_, frame.emitted_photons, 1, w, h, GATHER_NONE);
    if (gpu_->image_target && std::max(w, h) > uint32_t(device_.max_framebuffer_size)) {
      throw SettingError("raster", "an image of " + std::to_string(w) + " x " + std::to_string(h) +
                       " exceeds GL_MAX_FRAMEBUFFER_WIDTH/HEIGHT (" +
                       std::to_string(device_.max_framebuffer_size) + ") of " + device_.renderer);
    }
    allocate_image(w, h);
  }
  // New vertices from the scene: its water stands where the scene's vertices have it, time 0.
  if (gpu_->scene.update(scene)) gpu_->animated_time = 0.0f;
  frame_ = frame;
  // No throw_gl_errors() here: glGetError can make a driver wait, and this runs every frame of
  // the viewer, which checks once at its end. The next render_frame() checks too.
}

// The builder a gather needs: the lexicographic map needs no voxel arrays (a one-voxel grid),
// the voxel map the scene's.
void Renderer::prepare_builder(uint32_t gather) {
  const bool voxel = gather == GATHER_VOXEL;
  if (!voxel && gather != GATHER_LEXICOGRAPHIC) return;
  const uint64_t cells = voxel ? sizes_.cells : 1;
  if (gpu_->builder && gpu_->builder->cell_count() >= cells) return;
  const uint32_t photons = frame_.emitted_photons;
  check_limits(device_, photons, cells, frame_.image_size.x, frame_.image_size.y, gather);
  gpu_->builder.reset();
  gpu_->builder = std::make_unique<MapBuilder>(photons, cells);
}

void Renderer::prepare_raster() {
  Gpu& gpu = *gpu_;
  if (gpu.raster_trace) return;
  const uint32_t side =
      std::max({raster_width_, raster_height_, frame_.image_size.x, frame_.image_size.y});
  if (side > uint32_t(device_.max_framebuffer_size)) {
    throw SettingError("raster", "a rectangle of " + std::to_string(side) +
                     " pixels a side exceeds GL_MAX_FRAMEBUFFER_WIDTH/HEIGHT or "
                     "GL_MAX_VIEWPORT_DIMS (" +
                     std::to_string(device_.max_framebuffer_size) + ") of " + device_.renderer);
  }
  gpu.raster_trace =
      compile_graphics("gl/shaders/fullscreen.vert", "gl/shaders/trace.frag", scene_defines());
  gpu.raster_render =
      compile_graphics("gl/shaders/fullscreen.vert", "gl/shaders/render.frag", scene_defines());
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  gpu.vertex_array = VertexArray(id);
  glCreateFramebuffers(1, &id);
  gpu.photon_target = Framebuffer(id);
  glNamedFramebufferParameteri(id, GL_FRAMEBUFFER_DEFAULT_WIDTH, GLint(raster_width_));
  glNamedFramebufferParameteri(id, GL_FRAMEBUFFER_DEFAULT_HEIGHT, GLint(raster_height_));
  glCreateFramebuffers(1, &id);
  gpu.image_target = Framebuffer(id);
  glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, gpu.image.id(), 0);
  if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw RuntimeError("the rgba32f image cannot be a render target here");
  }
  throw_gl_errors("preparing the rasterised mode");
}

void Renderer::prepare_deferred_gather(uint32_t planes) {
  Gpu& gpu = *gpu_;
  // The planes kernel is compiled for its count (a bound known to the compiler: the same
  // kernel with the count read at run time made the pool's ray trees 1.88 ms instead of 1.36 on
  // the H100, the vase's 13.1 instead of 11.8), again where a frame needs more.
  if (planes > GATHER_SLOTS && gpu.render_planes_count != planes) {
    const Define count{"DEFERRED_PLANES", std::to_string(planes) + "u"};
    gpu.render_planes = ComputeKernel("gl/shaders/render.comp", scene_defines({count}));
    gpu.render_planes_count = planes;
  }
  if (planes > GATHER_SLOTS && !gpu.render_tail) {
    gpu.render_tail = ComputeKernel("gl/shaders/render.comp", scene_defines({{"DEFERRED_TAIL"}}));
    gpu.plane_headers = Buffer(kTimedFrames * sizeof(SharedGathersHeader));
  }
  if (planes <= GATHER_SLOTS && !gpu.render_deferred)
    gpu.render_deferred =
        ComputeKernel("gl/shaders/render.comp", scene_defines({{"DEFERRED_GATHER"}}));
  if (!gpu.gather) {
    gpu.gather = ComputeKernel("gl/shaders/gather.comp");
    gpu.gather_narrow = ComputeKernel("gl/shaders/gather_shared.comp");
    gpu.gather_wide = ComputeKernel("gl/shaders/gather_shared.comp", {{"WIDE_GATHER"}});
    gpu.render_retrace = ComputeKernel("gl/shaders/render.comp", scene_defines({{"RETRACE_LIST"}}));
  }
  const size_t pixels = size_t(frame_.image_size.x) * frame_.image_size.y;
  if (gpu.gather_points.size() < gather_point_bytes(pixels, planes))
    gpu.gather_points = Buffer(gather_point_bytes(pixels, planes));
  if (gpu.gather_counts.size() < pixels * sizeof(uint32_t)) {
    gpu.gather_counts = Buffer(pixels * sizeof(uint32_t));
    // The header, then the narrow groups' pixels, the pixels to trace again, the wide groups',
    // the pixels with points past the planes.
    gpu.shared_gathers = Buffer(sizeof(SharedGathersHeader) + 4 * pixels * sizeof(uint32_t));
  }
  throw_gl_errors("preparing the deferred gather");
}

Renderer::~Renderer() = default;

FrameResult Renderer::render_frame(const FrameOptions& options) {
  submit_frame(options);
  const int slot = int((submitted_ - 1) % kTimedFrames);
  unpolled_ = submitted_;  // these times are returned here, not by poll_times()
  FrameResult r;
  static_cast<PassTimes&>(r) =
      read_times(slot, true);  // waiting for the last stamp waits for the frame
  const bool builds = last_gather_ == GATHER_VOXEL || last_gather_ == GATHER_LEXICOGRAPHIC;
  r.emitted = frame_.emitted_photons;
  r.stored = gpu_->stats.read<FrameStats>(1)[0].stored_photons;
  if (last_external_) {
    r.gathered = last_external_->valid_count().read<uint32_t>(1)[0];
  } else if (builds) {
    const BuildCounters counters = gpu_->builder->read_counters();
    r.gathered = counters.valid_photons;
    r.voxels_used = counters.voxels_used;
  } else {
    r.gathered = r.emitted;
  }
  if (last_gather_ == GATHER_VOXEL) {
    r.grid = sizes_.grid_mode == GRID_PHOTONS ? frame_grid() : grid_;
    // Every stored photon has a voxel but those outside the grid: where some are left out, the
    // map says how much of the power they carry.
    if (r.gathered < r.stored) r.outside = photons_outside(read_traced_photons(), r.grid);
  }
  if (options.read_image) r.image = read_image();
  throw_gl_errors("rendering a frame");
  return r;
}

PassTimes Renderer::read_times(int slot, bool wait) const {
  uint64_t t[kStamps];
  for (int i = 0; i < kStamps; ++i) {
    GLuint64 v = 0;
    glGetQueryObjectui64v(gpu_->stamps[slot][i].id(),
                          wait ? GL_QUERY_RESULT : GL_QUERY_RESULT_NO_WAIT, &v);
    t[i] = v;
  }
  auto ms = [&](int a, int b) { return double(t[b] - t[a]) * 1e-6; };
  PassTimes r;
  r.animate_ms = ms(0, 1);
  r.trace_ms = ms(2, 3);
  r.sort_ms = ms(1, 2) + ms(3, 4);  // the reset of the last frame's voxels belongs to the build
  r.build_ms = ms(4, 5);
  r.render_ms = ms(5, 7);
  r.gather_ms = ms(6, 7);  // 0 but for the deferred gather: stamps 6 and 7 are then one apart
  r.total_ms = ms(0, 7);
  return r;
}

std::optional<PassTimes> Renderer::poll_times() {
  std::optional<PassTimes> latest;
  // Frames complete in order: stop at the first whose last stamp is not there yet.
  unpolled_ = std::max(unpolled_, submitted_ > kTimedFrames ? submitted_ - kTimedFrames : 0);
  for (; unpolled_ < submitted_; ++unpolled_) {
    const int slot = int(unpolled_ % kTimedFrames);
    GLuint available = GL_FALSE;
    glGetQueryObjectuiv(gpu_->stamps[slot][kStamps - 1].id(), GL_QUERY_RESULT_AVAILABLE,
                        &available);
    if (!available) break;
    latest = read_times(slot, false);
  }
  return latest;
}

void Renderer::submit_frame(const FrameOptions& options) {
  Gpu& gpu = *gpu_;
  FrameParams frame = frame_;
  if (options.gather) frame.gather = *options.gather;
  ExternalBuilder* external = options.external;
  if (external) check_external_passes(frame.gather, options.raster);
  if (!external) prepare_builder(frame.gather);
  last_gather_ = frame.gather;
  last_external_ = external;
  const uint32_t photons = frame.emitted_photons;
  const bool voxel = frame.gather == GATHER_VOXEL;
  const bool builds = !external && (voxel || frame.gather == GATHER_LEXICOGRAPHIC);
  // A GRID_PHOTONS frame knows its grid only after pass 1, so its keys cannot be made in it.
  const bool photon_grid = voxel && sizes_.grid_mode == GRID_PHOTONS;
  const bool fused = voxel && !photon_grid && options.sort == SortMethod::counting &&
                     options.fuse_histogram && !options.raster;
  if (photon_grid && !gpu.grid) gpu.grid = ComputeKernel("gl/shaders/grid.comp");
  // Everything this frame runs is compiled before its first time stamp.
  if (options.raster) prepare_raster();
  // The deferred gather's points in one storage block: a device whose blocks cannot hold them
  // all (llvmpipe's 128 MiB, beyond 1080p) gathers inside the ray trees.
  const uint64_t pixels = uint64_t(frame.image_size.x) * frame.image_size.y;
  const uint64_t block = uint64_t(device_.max_storage_block_size);
  const bool deferred = !options.raster && options.deferred_gather &&
                        frame.gather != GATHER_NONE && gather_point_bytes(pixels) <= block;
  // The planes of a pixel's points: as many as the most points a pixel had in the frames
  // whose counts are back (DEFERRED_PLANES), or GATHER_SLOTS and the chain (DEFERRED_GATHER)
  // where that is more than the options or the storage block allow.
  uint32_t planes = GATHER_SLOTS;
  if (deferred && options.gather_planes > GATHER_SLOTS) {
    learn_planes();
    const uint32_t wanted = gpu.planes_wanted;
    if (wanted <= options.gather_planes && gather_point_bytes(pixels, wanted) <= block)
      planes = wanted;
  }
  if (deferred) prepare_deferred_gather(planes);
  last_deferred_ = deferred;
  const bool plain = !options.raster && frame.gather == GATHER_NONE;
  if (plain && !gpu.render_plain)
    gpu.render_plain =
        ComputeKernel("gl/shaders/render.comp", scene_defines({{"WITHOUT_CAUSTIC"}}));
  if (!plain && !deferred && !options.raster && !gpu.render)
    gpu.render = ComputeKernel("gl/shaders/render.comp", scene_defines());
  if (fused && !gpu.trace_counting) {
    gpu.trace_counting = ComputeKernel("gl/shaders/trace.comp", scene_defines({{"COUNT_PHOTONS"}}));
  }
  if (builds) {
    gpu.builder->compile(voxel ? MapOrder::voxel : MapOrder::lexicographic, options.sort);
  }
  const int slot = int(submitted_ % kTimedFrames);
  auto stamp = [&](int i) { glQueryCounter(gpu.stamps[slot][i].id(), GL_TIMESTAMP); };

  gpu.scene.set_frame(frame);
  gpu.scene.bind();
  (external ? external->traced_photons() : gpu.photons).bind_storage(BINDING_PHOTONS);
  gpu.stats.bind_storage(BINDING_STATS);
  // An empty box (lo all ones, hi zero), no photon stored yet.
  gpu.stats.fill_u32(0xffffffffu, offsetof(FrameStats, box_lo), sizeof(uvec3));
  gpu.stats.fill_u32(0u, offsetof(FrameStats, stored_photons), sizeof(FrameStats) - sizeof(uvec3));

  stamp(0);
  animate(frame);
  stamp(1);
  if (builds) {
    gpu.builder->begin(voxel ? MapOrder::voxel : MapOrder::lexicographic, options.sort, photons);
  }
  stamp(2);
  if (options.raster) {
    glBindVertexArray(gpu.vertex_array.id());
    glBindFramebuffer(GL_FRAMEBUFFER, gpu.photon_target.id());
    glViewport(0, 0, GLsizei(raster_width_), GLsizei(raster_height_));
    DispatchParams params{};
    params.raster_width = raster_width_;
    gpu.raster_params.write(params);
    glUseProgram(gpu.raster_trace.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
  } else {
    (fused ? gpu.trace_counting : gpu.trace).dispatch(group_count(photons, PHOTON_GROUP_SIZE));
  }
  shader_write_barrier();
  if (photon_grid) {
    gpu.scene.frame_buffer().bind_storage(BINDING_FRAME_WRITE);
    DispatchParams params{};
    params.bounds_lo = bounds_lo_;
    params.max_cells = float(sizes_.cells);
    params.bounds_hi = bounds_hi_;
    gpu.grid.dispatch(params, 1);
    shader_write_barrier();
  }
  stamp(3);
  if (external) {
    glMemoryBarrier(GL_ALL_BARRIER_BITS);  // the other API reads what pass 1 wrote
    // Hands over and back: in the sort time. The other API takes the grid from the host, so a
    // GRID_PHOTONS frame waits here for it.
    external->build(photons, photon_grid ? frame_grid() : grid_);
  } else if (builds) {
    if (!fused) gpu.builder->compute_keys();
    gpu.builder->sort();
  }
  stamp(4);
  if (external) {
    copy_buffer(external->valid_count(), 0, gpu.scene.frame_buffer(),
                offsetof(FrameParams, photon_count), sizeof(uint32_t));
    external->sorted_photons().bind_storage(BINDING_PHOTONS);
    external->voxels().bind_storage(BINDING_VOXELS);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
  } else if (builds) {
    gpu.builder->fill();
    gpu.builder->publish_photon_count(gpu.scene.frame_buffer());
    gpu.builder->bind_for_gather();
  }
  stamp(5);
  if (options.raster) {
    glBindFramebuffer(GL_FRAMEBUFFER, gpu.image_target.id());
    glViewport(0, 0, GLsizei(frame.image_size.x), GLsizei(frame.image_size.y));
    glUseProgram(gpu.raster_render.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glBindVertexArray(0);
  } else {
    const uint32_t tiles_x = group_count(frame.image_size.x, RENDER_TILE);
    const uint32_t tiles_y = group_count(frame.image_size.y, RENDER_TILE);
    glBindImageTexture(BINDING_IMAGE, gpu.image.id(), 0, GL_FALSE, 0,
                       deferred ? GL_READ_WRITE : GL_WRITE_ONLY, GL_RGBA32F);
    if (deferred) {
      gpu.gather_points.bind_storage(BINDING_GATHER_POINTS);
      gpu.gather_counts.bind_storage(BINDING_GATHER_COUNTS);
      gpu.shared_gathers.bind_storage(BINDING_SHARED_GATHERS);
      // Empty lists: no group in x, one in y and z, no pixel wanted; an empty overflow; no
      // pixel to trace again, none with points past the planes.
      SharedGathersHeader empty{};
      empty.groups_y = empty.groups_z = 1u;
      empty.wide_groups_y = empty.wide_groups_z = 1u;
      empty.overflow_capacity =
          std::min(GATHER_OVERFLOW_PLANES * uint32_t(pixels), options.gather_overflow);
      empty.retrace_groups_y = empty.retrace_groups_z = 1u;
      empty.tail_groups_y = empty.tail_groups_z = 1u;
      empty.planes = planes;
      gpu.shared_gathers.upload(&empty, sizeof empty);
      if (planes > GATHER_SLOTS) {
        gpu.render_planes.dispatch(tiles_x, tiles_y);
        shader_write_barrier();
        // The pixels with points past the planes, traced again for those points; their counts
        // kept for the next frames' planes.
        gpu.render_tail.dispatch_indirect(gpu.shared_gathers,
                                          offsetof(SharedGathersHeader, tail_groups_x));
        shader_write_barrier();
        const int ring = int(submitted_ % kTimedFrames);
        if (gpu.plane_fences[ring]) glDeleteSync(gpu.plane_fences[ring]);  // not read in time
        copy_buffer(gpu.shared_gathers, 0, gpu.plane_headers, ring * sizeof(SharedGathersHeader),
                    sizeof(SharedGathersHeader));
        gpu.plane_fences[ring] = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
      } else {
        gpu.render_deferred.dispatch(tiles_x, tiles_y);
      }
      shader_write_barrier();
      stamp(6);
      DispatchParams params{};
      params.shared_visits = options.shared_gather_visits;
      params.wide_visits = options.wide_gather_visits;
      params.count = uint32_t(std::min<uint64_t>(uint64_t(frame.image_size.x) * frame.image_size.y,
                                                 uint64_t(device_.max_group_count[0])));
      if (options.shared_gather_list > 0)
        params.count = std::min(params.count, options.shared_gather_list);
      gpu.gather.dispatch(params, tiles_x, tiles_y);
      shader_write_barrier();
      gpu.gather_narrow.dispatch_indirect(gpu.shared_gathers, 0);
      gpu.gather_wide.dispatch_indirect(gpu.shared_gathers,
                                        offsetof(SharedGathersHeader, wide_groups_x));
      shader_write_barrier();
      // The pixels past the overflow's capacity, traced again with their gathers inline.
      gpu.render_retrace.dispatch_indirect(gpu.shared_gathers,
                                           offsetof(SharedGathersHeader, retrace_groups_x));
    } else {
      (plain ? gpu.render_plain : gpu.render).dispatch(tiles_x, tiles_y);
    }
  }
  shader_write_barrier();
  if (!deferred) stamp(6);
  stamp(7);
  ++submitted_;
}

// ---- Readback
// ---------------------------------------------------------------------------------------

uint32_t Renderer::read_gather_overflow() const {
  if (!gpu_->shared_gathers) return 0;
  return gpu_->shared_gathers.read<SharedGathersHeader>(1)[0].overflow_wanted;
}

std::optional<SharedGatherCounts> Renderer::read_shared_gathers() const {
  if (!last_deferred_) return std::nullopt;
  const SharedGathersHeader h = gpu_->shared_gathers.read<SharedGathersHeader>(1)[0];
  return SharedGatherCounts{h.groups_x, h.wide_groups_x, h.planes, h.planes <= GATHER_SLOTS,
                            h.tailed,   h.retraced};
}

void Renderer::learn_planes() {
  Gpu& gpu = *gpu_;
  for (int ring = 0; ring < kTimedFrames; ++ring) {
    GLsync& fence = gpu.plane_fences[ring];
    if (!fence || glClientWaitSync(fence, 0, 0) == GL_TIMEOUT_EXPIRED) continue;
    glDeleteSync(fence);
    fence = nullptr;
    const SharedGathersHeader h = gpu.plane_headers.read<SharedGathersHeader>(1, ring)[0];
    gpu.planes_wanted = std::max(gpu.planes_wanted, h.tail_points);
  }
}

std::vector<Photon> Renderer::read_traced_photons() const {
  const Buffer& map = last_external_ ? last_external_->traced_photons() : gpu_->photons;
  return map.read<Photon>(frame_.emitted_photons);
}

std::vector<Photon> Renderer::read_gather_map() const {
  if (last_external_) return last_external_->sorted_photons().read<Photon>(frame_.emitted_photons);
  const bool built = last_gather_ == GATHER_VOXEL || last_gather_ == GATHER_LEXICOGRAPHIC;
  const Buffer& map = built ? gpu_->builder->sorted_photons() : gpu_->photons;
  return map.read<Photon>(frame_.emitted_photons);
}

std::vector<VoxelRange> Renderer::read_voxels() const {
  if (last_gather_ != GATHER_VOXEL) return {};
  const size_t cells = size_t(frame_grid().cell_count());
  if (last_external_) return last_external_->voxels().read<VoxelRange>(cells);
  return gpu_->builder->voxels().read<VoxelRange>(cells);
}

VoxelGrid Renderer::frame_grid() const {
  if (sizes_.grid_mode != GRID_PHOTONS) return grid_;  // known before pass 1
  const FrameParams frame = gpu_->scene.frame_buffer().read<FrameParams>(1)[0];
  VoxelGrid grid;
  grid.origin = frame.grid_origin;
  grid.cell = frame.cell;
  grid.dims = frame.grid_dims;
  grid.fit = gpu_->stats.read<FrameStats>(1)[0].grid_fit;
  return grid;
}

GLuint Renderer::image_texture() const {
  return gpu_->image.id();
}

Image Renderer::read_image() const {
  const uint32_t w = frame_.image_size.x;
  const uint32_t h = frame_.image_size.y;
  std::vector<vec4> texels(size_t(w) * h);
  glGetTextureImage(gpu_->image.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(texels.size() * sizeof(vec4)),
                    texels.data());
  Image image(w, h);
  for (size_t i = 0; i < texels.size(); ++i) image.pixels[i] = vec3(texels[i]);
  return image;
}

}  // namespace caustics::gl
