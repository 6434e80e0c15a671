#include "core/bvh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <future>
#include <limits>
#include <thread>

#include "core/error.h"

namespace caustics {

namespace {

constexpr uint kMaxBins = 64u;
constexpr float kTraversalCost = 1.0f;  // a node visit, against 1 per primitive test
constexpr uint kParallelMinimum = 16384u;  // primitives below which a subtree stays on its thread

struct Builder {
  const std::vector<Aabb>& boxes;
  std::vector<vec3> centres;
  std::vector<uint>& order;
  BvhBuildOptions options;
  uint parallel_depth = 0u;
  std::atomic<uint> depth{0u};

  // Appends the subtree over order[begin, end) to `out` in depth-first order. Interior nodes'
  // second-child indices are relative to `out`'s start (the caller that splices a subtree
  // built on another thread shifts them).
  void build(std::vector<BvhNode>& out, uint begin, uint end, uint level);

  // The SAH split of order[begin, end): the partition point, or `begin` where a leaf is cheaper
  // (or the centres coincide and the range is small enough for one).
  uint split(uint begin, uint end, const Aabb& bounds, const Aabb& centre_bounds);
};

uint Builder::split(uint begin, uint end, const Aabb& bounds, const Aabb& centre_bounds) {
  const uint n = end - begin;
  const uint bins = std::clamp(options.bins, 2u, kMaxBins);
  const vec3 extent = centre_bounds.hi - centre_bounds.lo;
  // Binned along the centres' longest axis only (Wald 2007): a third of the work of all three,
  // for trees whose SAH cost differs by a few percent.
  const int a = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  if (!(extent[a] > 0.0f)) {  // every centre in one place: halve by count, or keep a small leaf
    return n <= options.max_leaf_size ? begin : begin + n / 2u;
  }
  std::array<uint, kMaxBins> counts{};
  std::array<Aabb, kMaxBins> bin_boxes{};
  const float scale = float(bins) * (1.0f - 1e-6f) / extent[a];
  const float lo = centre_bounds.lo[a];
  auto bin_of = [&](uint p) { return std::min(bins - 1u, uint((centres[p][a] - lo) * scale)); };
  for (uint i = begin; i < end; ++i) {
    const uint p = order[i];
    const uint b = bin_of(p);
    counts[b]++;
    bin_boxes[b].grow(boxes[p]);
  }
  std::array<float, kMaxBins> right_area{};
  std::array<uint, kMaxBins> right_count{};
  Aabb acc;
  uint count = 0u;
  for (uint b = bins - 1u; b > 0u; --b) {  // right side of a split before bin b
    acc.grow(bin_boxes[b]);
    count += counts[b];
    right_area[b] = acc.half_area();
    right_count[b] = count;
  }
  float best_cost = std::numeric_limits<float>::infinity();
  uint best_bin = 0u;
  acc = Aabb{};
  count = 0u;
  for (uint b = 1u; b < bins; ++b) {
    acc.grow(bin_boxes[b - 1u]);
    count += counts[b - 1u];
    if (count == 0u || right_count[b] == 0u) continue;
    const float cost = float(count) * acc.half_area() + float(right_count[b]) * right_area[b];
    if (cost < best_cost) {
      best_cost = cost;
      best_bin = b;
    }
  }
  const float area = bounds.half_area();
  if (best_bin == 0u) return n <= options.max_leaf_size ? begin : begin + n / 2u;
  const float split_cost = kTraversalCost * area + best_cost;
  const float leaf_cost = float(n) * area;
  if (n <= options.max_leaf_size && leaf_cost <= split_cost) return begin;
  // (Growing the halves' boxes inside the partition, to spare the children their pass over
  // the range, measured slower: 626 ms against 550 for a million triangles.)
  uint* mid = std::partition(order.data() + begin, order.data() + end,
                             [&](uint p) { return bin_of(p) < best_bin; });
  const uint m = uint(mid - order.data());
  return (m == begin || m == end) ? begin + n / 2u : m;
}

void Builder::build(std::vector<BvhNode>& out, uint begin, uint end, uint level) {
  const uint self = uint(out.size());
  out.push_back(BvhNode{});
  Aabb bounds;
  Aabb centre_bounds;
  for (uint i = begin; i < end; ++i) {
    bounds.grow(boxes[order[i]]);
    centre_bounds.grow(centres[order[i]]);
  }
  const uint n = end - begin;
  // The traversal's stack holds one entry per level: a branch at the limit ends in a leaf.
  uint mid = (n <= 1u || level + 2u >= BVH_STACK_SIZE) ? begin
                                                       : split(begin, end, bounds, centre_bounds);
  if (mid == begin) {
    out[self] = BvhNode{bounds.lo, begin, bounds.hi, n};
    uint d = depth.load();
    while (level > d && !depth.compare_exchange_weak(d, level)) {
    }
    return;
  }
  uint second = 0u;
  if (level < parallel_depth && n >= kParallelMinimum) {
    std::vector<BvhNode> right;
    right.reserve(2u * (end - mid) / std::max(1u, options.max_leaf_size) + 1u);
    auto task = std::async(std::launch::async, [&] { build(right, mid, end, level + 1u); });
    build(out, begin, mid, level + 1u);
    task.get();
    second = uint(out.size());
    for (BvhNode node : right) {
      if (node.count == 0u) node.first += second;
      out.push_back(node);
    }
  } else {
    build(out, begin, mid, level + 1u);
    second = uint(out.size());
    build(out, mid, end, level + 1u);
  }
  out[self] = BvhNode{bounds.lo, second, bounds.hi, 0u};
}

}  // namespace

Bvh build_bvh(const std::vector<Aabb>& boxes, const BvhBuildOptions& options) {
  CAUSTICS_CHECK(!boxes.empty());
  CAUSTICS_CHECK(boxes.size() < (size_t(1) << 31));
  Bvh bvh;
  bvh.order.resize(boxes.size());
  for (uint i = 0; i < uint(boxes.size()); ++i) bvh.order[i] = i;
  Builder builder{boxes, {}, bvh.order, options};
  builder.centres.resize(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i) builder.centres[i] = boxes[i].centre();
  uint threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  while ((1u << builder.parallel_depth) < threads) builder.parallel_depth++;
  if (threads > 1u) builder.parallel_depth++;  // twice the tasks: the halves are seldom equal
  bvh.nodes.reserve(2u * boxes.size() / std::max(1u, options.max_leaf_size) + 1u);
  builder.build(bvh.nodes, 0u, uint(boxes.size()), 0u);
  bvh.depth = builder.depth.load();
  return bvh;
}

namespace {

constexpr uint kMaxClipVertices = 3u + 2u * 16u;  // a convex polygon gains a corner per cut

struct Polygon {
  std::array<vec3, kMaxClipVertices> v;
  uint n = 0u;
  Aabb bounds() const {
    Aabb box;
    for (uint i = 0; i < n; ++i) box.grow(v[i]);
    return box;
  }
};

// The part of `p` on the side of the plane x[axis] = at that `keep_below` names
// (Sutherland-Hodgman against one plane).
Polygon clip(const Polygon& p, int axis, float at, bool keep_below) {
  Polygon out;
  for (uint i = 0; i < p.n; ++i) {
    const vec3 a = p.v[i];
    const vec3 b = p.v[(i + 1u) % p.n];
    const float da = keep_below ? at - a[axis] : a[axis] - at;
    const float db = keep_below ? at - b[axis] : b[axis] - at;
    if (da >= 0.0f && out.n < kMaxClipVertices) out.v[out.n++] = a;
    if ((da < 0.0f) != (db < 0.0f) && out.n < kMaxClipVertices) {
      vec3 x = a + (da / (da - db)) * (b - a);
      x[axis] = at;  // on the plane exactly: the halves' boxes meet there
      out.v[out.n++] = x;
    }
  }
  return out;
}

Polygon triangle(vec3 a, vec3 b, vec3 c) {
  Polygon p;
  p.v[0] = a;
  p.v[1] = b;
  p.v[2] = c;
  p.n = 3u;
  return p;
}

void split_polygon(const Polygon& p, const Aabb& region, float max_extent, uint depth,
                   std::vector<TrianglePiece>& out) {
  if (p.n < 3u) return;
  const Aabb box = p.bounds();
  const vec3 d = box.hi - box.lo;
  const int axis = d.x >= d.y && d.x >= d.z ? 0 : (d.y >= d.z ? 1 : 2);
  if (depth == 0u || !(d[axis] > max_extent)) {
    out.push_back(TrianglePiece{box, region});
    return;
  }
  const float at = box.lo[axis] + 0.5f * d[axis];
  Aabb below = region;
  below.hi[axis] = at;
  Aabb above = region;
  above.lo[axis] = at;
  split_polygon(clip(p, axis, at, true), below, max_extent, depth - 1u, out);
  split_polygon(clip(p, axis, at, false), above, max_extent, depth - 1u, out);
}

}  // namespace

void split_triangle(vec3 a, vec3 b, vec3 c, float max_extent, uint max_depth,
                    std::vector<TrianglePiece>& out) {
  constexpr float kUnbounded = std::numeric_limits<float>::infinity();
  Aabb everywhere;
  everywhere.lo = vec3(-kUnbounded);
  everywhere.hi = vec3(kUnbounded);
  const size_t before = out.size();
  split_polygon(triangle(a, b, c), everywhere, max_extent, std::min(max_depth, 16u), out);
  if (out.size() == before) {  // degenerate (no corner off a line): its box as it is
    Aabb box;
    box.grow(a);
    box.grow(b);
    box.grow(c);
    out.push_back(TrianglePiece{box, everywhere});
  }
}

Aabb clipped_triangle_bounds(vec3 a, vec3 b, vec3 c, const Aabb& region) {
  Polygon p = triangle(a, b, c);
  for (int axis = 0; axis < 3 && p.n > 0u; ++axis) {
    if (region.lo[axis] > -std::numeric_limits<float>::infinity())
      p = clip(p, axis, region.lo[axis], false);
    if (region.hi[axis] < std::numeric_limits<float>::infinity() && p.n > 0u)
      p = clip(p, axis, region.hi[axis], true);
  }
  return p.bounds();
}

void refit_bvh(std::vector<BvhNode>& nodes, const std::vector<Aabb>& leaf_prim_boxes) {
  // Depth-first order puts every child after its parent: one backward sweep.
  for (size_t i = nodes.size(); i-- > 0;) {
    BvhNode& node = nodes[i];
    Aabb box;
    if (node.count > 0u) {
      for (uint p = node.first; p < node.first + node.count; ++p) box.grow(leaf_prim_boxes[p]);
    } else {
      const BvhNode& a = nodes[i + 1];
      const BvhNode& b = nodes[node.first];
      box.lo = min(a.lo, b.lo);
      box.hi = max(a.hi, b.hi);
    }
    node.lo = box.lo;
    node.hi = box.hi;
  }
}

BvhLevels bvh_levels(const std::vector<BvhNode>& nodes) {
  BvhLevels levels;
  if (nodes.empty()) return levels;
  std::vector<uint> depth(nodes.size(), 0u);
  uint max_depth = 0u;
  for (size_t i = 0; i < nodes.size(); ++i) {  // parents come first
    if (nodes[i].count > 0u) continue;
    depth[i + 1] = depth[i] + 1u;
    depth[nodes[i].first] = depth[i] + 1u;
    max_depth = std::max(max_depth, depth[i] + 1u);
  }
  levels.level_offsets.push_back(0u);
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].count > 0u) levels.nodes.push_back(uint(i));
  levels.level_offsets.push_back(uint(levels.nodes.size()));
  std::vector<std::vector<uint>> by_depth(max_depth + 1u);
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].count == 0u) by_depth[depth[i]].push_back(uint(i));
  for (uint d = max_depth + 1u; d-- > 0u;) {
    if (by_depth[d].empty()) continue;
    levels.nodes.insert(levels.nodes.end(), by_depth[d].begin(), by_depth[d].end());
    levels.level_offsets.push_back(uint(levels.nodes.size()));
  }
  return levels;
}

}  // namespace caustics
