// The bounding volume hierarchy every ray meets the scene through: built here on the CPU with
// the binned surface area heuristic (Wald, "On fast Construction of SAH-based Bounding Volume
// Hierarchies", 2007), in the flat depth-first layout of shared/types.h's BvhNode that the
// shared traversal (shared/intersect.h) reads on every backend; refitted in place where the
// geometry moves but its primitives stay (moved blobs on the CPU, water on the GPU).
#pragma once

#include <cstdint>
#include <vector>

#include "shared/types.h"

namespace caustics {

struct Aabb {
  vec3 lo{1e30f};
  vec3 hi{-1e30f};
  void grow(vec3 p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  void grow(const Aabb& b) {
    lo = min(lo, b.lo);
    hi = max(hi, b.hi);
  }
  vec3 centre() const { return 0.5f * (lo + hi); }
  float half_area() const {  // half the surface area; 0 for an empty box
    vec3 d = max(hi - lo, vec3(0.0f));
    return d.x * d.y + d.y * d.z + d.z * d.x;
  }
};

struct BvhBuildOptions {
  uint max_leaf_size = 4u;  // a leaf is split above this many primitives
  uint bins = 16u;          // SAH candidates per axis
  uint threads = 0u;        // 0: the machine's cores
};

struct Bvh {
  std::vector<BvhNode> nodes;  // depth first; leaves' `first` indexes `order`
  std::vector<uint> order;     // the input primitives in leaf order
  uint depth = 0u;             // the deepest leaf's depth (root: 0)
};

// The hierarchy over primitives with the given boxes (at least one). Its depth stays below
// BVH_STACK_SIZE: a branch that would grow deeper ends in a leaf.
Bvh build_bvh(const std::vector<Aabb>& boxes, const BvhBuildOptions& options = {});

// Early split clipping (Ernst and Greiner, "Early Split Clipping for Bounding Volume
// Hierarchies", 2007): the triangle (a, b, c) cut in halves along its box's longest axis while
// that axis is longer than `max_extent` (at most 2^max_depth pieces). A long thin triangle
// across its box (a fan's sliver, a cylinder's cap) then enters the hierarchy as several small
// boxes, all naming the same triangle, instead of one box that most rays near it would test.
// Each piece has the box of the part of the triangle in its `region`; the regions are cells of
// the cuts (unbounded where no cut bounds them), so they cover all of space whatever the
// triangle does: a refit after its corners move clips it to each region again
// (clipped_triangle_bounds), and every part of it stays in some piece's box.
struct TrianglePiece {
  Aabb box;
  Aabb region;
};
void split_triangle(vec3 a, vec3 b, vec3 c, float max_extent, uint max_depth,
                    std::vector<TrianglePiece>& out);
// The box of the part of triangle (a, b, c) inside `region` (empty where none is).
Aabb clipped_triangle_bounds(vec3 a, vec3 b, vec3 c, const Aabb& region);

// Recomputes every node's box from its leaves' primitive boxes (`boxes`, indexed as the
// primitives of the leaves' ranges), children before parents.
void refit_bvh(std::vector<BvhNode>& nodes, const std::vector<Aabb>& leaf_prim_boxes);

// Nodes by depth for a refit that runs level by level (the GL backend's): the leaves, then the
// interior nodes grouped deepest first; level_offsets[k]..level_offsets[k + 1] is a group
// (group 0: the leaves).
struct BvhLevels {
  std::vector<uint> nodes;
  std::vector<uint> level_offsets;
};
BvhLevels bvh_levels(const std::vector<BvhNode>& nodes);

}  // namespace caustics
