#!/usr/bin/env python3
"""Shader variants of pass 4 for the GPU machine, as measured in docs/benchmarks.md ("The GPU
regression found", 2026-12-21): each a copy of one commit's shader sources (src/shared and
src/gl/shaders) with one edit, for a binary to load through CAUSTICS_SHADER_DIR. A variant is
measured without building on the GPU machine:

  tools/pass4-variants.py --base cba000a --out gpu-bin/var base loop noblob
  # then there, with .gl and gpu-bin carried (the binary: tools/gpu-binaries.sh, see below):
  CAUSTICS_SHADER_DIR=gpu-bin/var/loop gpu-bin/NAME/caustics bench --backend gl ...
  CAUSTICS_DUMP_PROGRAMS=DIR ...   # and `strings DIR/*render*.bin | grep 'TEMP lmem'`

tools/gpu-variants.sh runs a list of them in rounds and keeps the bench JSON; --summary JSON.tar
then splits each row's pass 4 into the ray trees and the gathers.

Each variant names the commit whose sources it edits (an edit checks that its text is there).
The binary each was measured with (its host code must match the sources' layouts; a newer one
may pass defines the sources then obey, such as TRACE_STACK_SIZE):
  cba000a/*, 60f69b8/*, ff0e6a2/base and ff0e6a2/ts6: 60f69b8's binary (no TRACE_STACK_SIZE
    from the host: the ray stack has 17 entries unless the variant says);
  ff0e6a2/p32 and ff0e6a2/u32: ff0e6a2's binary;
  956128a/*: 956128a's binary (or a later one whose layouts are the same).
"""
import argparse
import io
import json
import pathlib
import shutil
import subprocess
import tempfile
import sys
import tarfile


def sub(text, old, new):
    if text.count(old) != 1:
        sys.exit(f"pass4-variants: the edit's text is not in the base ({old[:60]!r}...)")
    return text.replace(old, new)


# ---- The edits: each takes {path: text} and changes it in place ---------------------------------

def flat_loop(files):
    """The BVH traversal replaced by a loop over every bounded primitive (bit for bit the same
    image on scenes of a few shapes)."""
    p = "shared/intersect.h"
    s = files[p]
    a = s.index("  uint p = 0u;  // the leaf being tested")
    b = s.index("  return found;\n}\n\n// The box of primitive")
    files[p] = s[:a] + """  uint count = uint(prims_.length());
  for (uint p = FRAME.unbounded_count; p < count; ++p) {
      float t;
      vec3 n;
      vec2 uv;
      if (intersect_primitive(SCENE p, make_ray(ray.origin, ray.dir, ray.tmin, best_t), t, n,
                              uv)) {
        found = true;
        best = p;
        best_t = t;
        best_normal = n;
        best_uv = uv;
        if (any_hit) return true;
      }
  }
""" + s[b:]


def one_shadow_site(files):
    """direct_irradiance with one call of occluded() for both kinds of light."""
    p = "shared/trace.h"
    s = files[p]
    a = s.index("INLINE vec3 direct_irradiance(SCENE_IN vec3 p, vec3 n) {")
    b = s.index("// Outgoing radiance of a diffuse hit")
    files[p] = s[:a] + """INLINE vec3 direct_irradiance(SCENE_IN vec3 p, vec3 n) {
  vec3 irradiance = vec3(0.0f);
  for (uint l = 0u; l < FRAME.light_count; ++l) {
    Light light = LIGHT(l);
    bool rect = light.type == LIGHT_RECT;
    uint s = rect ? max(light.shadow_samples, 1u) : 1u;
    vec3 ln = rect ? normalize(cross(light.edge_u, light.edge_v)) : vec3(0.0f);
    uint h = 0u;
    if (rect)
      h = hash_u32(floatBitsToUint(p.x) ^ hash_u32(floatBitsToUint(p.y) ^
                                                   hash_u32(floatBitsToUint(p.z) ^ FRAME.seed)));
    for (uint k = 0u; k < s * s; ++k) {
      vec3 target = light.position;
      float cos_light = 1.0f;
      if (rect) {
        uint a = k / s;
        uint b = k % s;
        h = hash_u32(h);
        float u = (float(a) + u01(h)) / float(s);
        float v = (float(b) + u01(hash_u32(h + 1u))) / float(s);
        target = light.corner + u * light.edge_u + v * light.edge_v;
      }
      vec3 to = target - p;
      float dist2 = dot(to, to);
      vec3 dir = to * inversesqrt(dist2);
      float cos_surface = dot(n, dir);
      if (rect) cos_light = -dot(ln, dir);
      if (cos_surface <= 0.0f || cos_light <= 0.0f) continue;
      PASS4_COUNT(shadow_rays, 1u);
      if (occluded(SCENE shadow_ray(p, n, target, FRAME.scene_scale))) continue;
      if (rect) {
        irradiance += light.power * (cos_surface * cos_light / (PI * float(s * s) * dist2));
      } else {
        irradiance += light.power * (cos_surface / (4.0f * PI * dist2));
      }
    }
  }
  return irradiance;
}

""" + s[b:]


def no_blob_arrays(files):
    """The metaball walk takes each live blob's interval per segment, without the two arrays."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, """  float blob_t0[MAX_BLOBS_PER_SHAPE];
  float blob_t1[MAX_BLOBS_PER_SHAPE];
  uint live = 0u;""", "  uint live = 0u;")
    s = sub(s, """    blob_t0[i] = 0.0f;
    blob_t1[i] = 0.0f;
    if (!blob_interval(BLOB(shape.first + i), ray, t0, t1)) continue;
    if (t1 <= t_cur || t0 >= t_end) continue;
    blob_t0[i] = t0;
    blob_t1[i] = t1;
    live |= 1u << i;""", """    if (!blob_interval(BLOB(shape.first + i), ray, t0, t1)) continue;
    if (t1 <= t_cur || t0 >= t_end) continue;
    live |= 1u << i;""")
    s = sub(s, """      float t0 = blob_t0[i];
      float t1 = blob_t1[i];
      if (t0 > t_cur) {""", """      Blob blob = BLOB(shape.first + i);
      float t0;
      float t1;
      blob_interval(blob, ray, t0, t1);
      if (t0 > t_cur) {""")
    s = sub(s, """      Blob blob = BLOB(shape.first + i);
      t_next = min(t_next, t1);""", "      t_next = min(t_next, t1);")
    files[p] = s


def packed_ray_stack(files):
    """The ray tree's pending branches in three 16-byte entries each, not a PathVertex of
    seven."""
    p = "shared/trace.h"
    s = files[p]
    a = s.index("  PathVertex stack[TRACE_STACK_SIZE];")
    b = s.index("    Hit hit;\n    PASS4_COUNT(rays, 1u);")
    s = s[:a] + """  vec4 stack_a[TRACE_STACK_SIZE];  // origin, depth (bits)
  vec4 stack_b[TRACE_STACK_SIZE];  // dir, wavelength
  vec3 stack_w[TRACE_STACK_SIZE];  // weight
  stack_a[0] = vec4(primary.origin, uintBitsToFloat(0u));
  stack_b[0] = vec4(primary.dir, 0.0f);
  stack_w[0] = vec3(1.0f);
  int top = 1;
  vec3 radiance = vec3(0.0f);
  while (top > 0) {
    --top;
    PathVertex vertex;
    vertex.ray = make_ray(stack_a[top].xyz, stack_b[top].xyz, 0.0f, T_INFINITY);
    vertex.depth = floatBitsToUint(stack_a[top].w);
    vertex.wavelength = stack_b[top].w;
    vertex.weight = stack_w[top];
""" + s[b:]
    s = sub(s, """        stack[top].ray = spawn_ray(hit.position, hit.normal,
                                   mirror_dir(vertex.ray.dir, hit.normal, hit.shading),
                                   FRAME.scene_scale);
        stack[top].weight = w;
        stack[top].depth = depth;
        stack[top].wavelength = vertex.wavelength;
        top++;""", """        PUSH(spawn_ray(hit.position, hit.normal,
                                   mirror_dir(vertex.ray.dir, hit.normal, hit.shading),
                                   FRAME.scene_scale), w, depth, vertex.wavelength);""")
    s = sub(s, """      stack[top].ray = spawn_ray(hit.position, hit.normal, reflect_dir(vertex.ray.dir, side.normal),
                                    FRAME.scene_scale);
      stack[top].weight = w_reflect;
      stack[top].depth = depth;
      stack[top].wavelength = nm;
      top++;""", """      PUSH(spawn_ray(hit.position, hit.normal, reflect_dir(vertex.ray.dir, side.normal),
                                    FRAME.scene_scale), w_reflect, depth, nm);""")
    s = sub(s, """      stack[top].ray = spawn_ray(hit.position, hit.normal, refracted, FRAME.scene_scale);
      stack[top].weight = w_refract;
      stack[top].depth = depth;
      stack[top].wavelength = nm;
      top++;""", """      PUSH(spawn_ray(hit.position, hit.normal, refracted, FRAME.scene_scale), w_refract, depth, nm);""")
    s = sub(s, "INLINE vec3 trace_radiance(", """#define PUSH(r, w, d, nm) { Ray pushed = r; stack_a[top] = vec4(pushed.origin, uintBitsToFloat(d)); stack_b[top] = vec4(pushed.dir, nm); stack_w[top] = w; top++; }
INLINE vec3 trace_radiance(""")
    files[p] = s


def single_leaf_skip(files):
    """A BVH of one leaf tested without pushing its root (the traversal's code stays)."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, """  if (FRAME.node_count > 0u &&
      node_interval(NODE(0u), ray.origin, inv_dir, ray.tmin, best_t, t_root))
    stack[top++] = 0u;""", """  uint p = 0u;  // the leaf being tested: primitives [p, end)
  uint end = 0u;
  if (FRAME.node_count == 1u) {
    p = NODE(0u).first;
    end = p + NODE(0u).count;
  } else if (FRAME.node_count > 0u &&
      node_interval(NODE(0u), ray.origin, inv_dir, ray.tmin, best_t, t_root))
    stack[top++] = 0u;""")
    s = sub(s, """  uint p = 0u;  // the leaf being tested: primitives [p, end)
  uint end = 0u;
  for (;;) {""", "  for (;;) {")
    files[p] = s


def bvh_stack_size(size):
    def edit(files):
        """BVH_STACK_SIZE in the shaders (the binary's builder keeps its own)."""
        p = "shared/types.h"
        s = files[p]
        for old in ("CONST uint BVH_STACK_SIZE = 64u;", "CONST uint BVH_STACK_SIZE = 32u;"):
            if old in s:
                files[p] = s.replace(old, f"CONST uint BVH_STACK_SIZE = {size}u;")
                return
        sys.exit("pass4-variants: no BVH_STACK_SIZE in the base")
    return edit


def unordered(files):
    """The BVH walk always takes the first child first, the second pushed."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], """        if (hit_near && hit_far) {
          if (t_far < t_near) {
            uint swap = near_child;
            near_child = far_child;
            far_child = swap;
          }
          if (top < BVH_STACK_SIZE) stack[top++] = far_child;""", """        if (hit_near && hit_far) {
          if (top < BVH_STACK_SIZE) stack[top++] = far_child;""")


def no_shadows(files):
    """A diagnosis, not an image: no shadow ray is traced (occluded() is false)."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], "INLINE bool occluded(SCENE_IN Ray ray) {",
                   "INLINE bool occluded(SCENE_IN Ray ray) {\n  return false;")


def shared_bvh_stack(files):
    """One BVH stack of the invocation's (a global array in GLSL), shared by every inlined
    traversal."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, "INLINE_ALWAYS bool trace_primitives(",
            "uint bvh_stack[BVH_STACK_SIZE];  // one per invocation: the traversals never nest\n"
            "INLINE_ALWAYS bool trace_primitives(")
    s = sub(s, "  uint stack[BVH_STACK_SIZE];\n  uint top = 0u;", "  uint top = 0u;")
    a = s.index("INLINE_ALWAYS bool trace_primitives(")
    b = s.index("// The box of primitive")
    files[p] = s[:a] + s[a:b].replace("stack[", "bvh_stack[") + s[b:]


def shared_packed_bvh_stack(files):
    """The shared BVH stack with four entries to a uvec4."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, "INLINE_ALWAYS bool trace_primitives(",
            "uvec4 bvh_stack4[BVH_STACK_SIZE / 4u];\n"
            "#define STACK_GET(i) bvh_stack4[(i) >> 2u][(i) & 3u]\n"
            "INLINE_ALWAYS bool trace_primitives(")
    s = sub(s, "  uint stack[BVH_STACK_SIZE];\n  uint top = 0u;", "  uint top = 0u;")
    s = sub(s, "    stack[top++] = 0u;", "    { STACK_GET(top) = 0u; top++; }")
    s = sub(s, "      uint index = stack[--top];", "      --top;\n      uint index = STACK_GET(top);")
    s = sub(s, "          if (top < BVH_STACK_SIZE) stack[top++] = far_child;",
            "          if (top < BVH_STACK_SIZE) { STACK_GET(top) = far_child; top++; }")
    files[p] = s


def unpacked_shared_bvh_stack(files):
    """ff0e6a2's shared stack, one uint per entry instead of four to a uvec4."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], """uvec4 bvh_stack_[BVH_STACK_SIZE / 4u];
#define BVH_STACK_DECLARE
#define BVH_STACK(i) bvh_stack_[(i) >> 2u][(i) & 3u]""", """uint bvh_stack_[BVH_STACK_SIZE];
#define BVH_STACK_DECLARE
#define BVH_STACK(i) bvh_stack_[i]""")


def ray_stack_6(files):
    """Pass 4's ray stack of 6 entries (depth 5) where the binary does not say."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], '#include "bindings.glsl"',
                   '#define TRACE_STACK_SIZE 6\n#include "bindings.glsl"')


def file_of(path, commit):
    """The base's sources with one file (under src/) as it was at `commit`, for a binary whose
    layouts that file reads the same way."""
    def edit(files):
        files[path] = subprocess.run(["git", "show", f"{commit}:src/{path}"], check=True,
                                     capture_output=True, text=True).stdout
    edit.__doc__ = f"{path} of {commit}"
    return edit


def no_peak_bound(files):
    """The metaball walk without its per-ray peak bound (a213d40): every ray that reaches the
    blobs' box walks its segments."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], "  if (ray_peak < 0.999f * threshold) {\n",
                   "  if (false && ray_peak < 0.999f * threshold) {\n")


def no_tree_gather(files):
    """A diagnosis, not an image: the deferred kernel never gathers in its ray trees (a point
    past the overflow's capacity is dropped), so none of the gather's code is compiled into it."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "#define DEFER_GATHER(p, weight) defer_gather(p, weight)\n",
                   "#define DEFER_GATHER(p, weight) (defer_gather(p, weight) || true)\n")


def plain_tree_runs(files):
    """The deferred kernel's in-tree gather (past the overflow's capacity) sums its runs with
    the general loop only, without gather_run's loop for dense runs (55dde37)."""
    p = "shared/gather.h"
    files[p] = sub(files[p], "  if (!column.check && FRAME.gather != GATHER_BRUTE) {\n",
                   "#ifndef DEFERRED_GATHER\n  if (!column.check && FRAME.gather != GATHER_BRUTE) {\n")
    files[p] = sub(files[p], "    return sum;\n  }\n  for (uint i = begin; i < end; ++i) sum += run_photon",
                   "    return sum;\n  }\n#endif\n  for (uint i = begin; i < end; ++i) sum += run_photon")


def polish_not_unrolled(files):
    """The root polish's loop bound made unknown to the compiler (40 plus a frame flag's top
    bit, which is 0), so that it cannot unroll the loop."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], "  for (int it = 0; it < 40; ++it) {\n",
                   "  for (int it = 0; it < 40 + int(FRAME.flags >> 31u); ++it) {\n")


def nv_option(option):
    """NVIDIA's compiler option (#pragma optionNV, which other compilers ignore) for pass 4."""
    def edit(files):
        p = "gl/shaders/render.comp"
        files[p] = sub(files[p], "#define BVH_STACK_PACKED", f"#pragma optionNV({option})\n#define BVH_STACK_PACKED")
    edit.__doc__ = f"#pragma optionNV({option}) in render.comp"
    return edit


def undo(commit, path="shared/intersect.h"):
    """The base's file (under src/) with one earlier commit's change to it reversed (git apply
    -R of that commit's diff; the file's lines it touched must be as that commit left them)."""
    def edit(files):
        diff = subprocess.run(["git", "show", "--format=", commit, "--", f"src/{path}"],
                              check=True, capture_output=True, text=True).stdout
        with tempfile.TemporaryDirectory() as tmp:
            target = pathlib.Path(tmp) / "src" / path
            target.parent.mkdir(parents=True)
            target.write_text(files[path])
            subprocess.run(["git", "apply", "-R", "-"],
                           input=diff, text=True, check=True, cwd=tmp)
            files[path] = target.read_text()
    edit.__doc__ = f"{path} with {commit}'s change undone"
    return edit


def midpoint_polish(files):
    """The root polish starts at the bracket's midpoint, as before df6a23e (its start argument,
    the false-position point, left unused)."""
    p = "shared/intersect.h"
    files[p] = sub(files[p], "  float s = start > lo && start < hi ? start : 0.5f * (lo + hi);\n",
                   "  float s = 0.5f * (lo + hi);\n")


def chain(*edits):
    def edit(files):
        for e in edits:
            e(files)
    return edit


def unpacked_pass4_stack(files):
    """Pass 4's BVH stack with one entry a slot (no BVH_STACK_PACKED in render.comp)."""
    files["gl/shaders/render.comp"] = sub(
        files["gl/shaders/render.comp"],
        "#define BVH_STACK_PACKED  // shared/intersect.h: three traversals share the stack\n", "")


def plain_walk_everywhere(files):
    """METABALL_PLAIN_WALK in every pass-4 kernel (render.comp), not only the deferred one."""
    files["gl/shaders/render.comp"] = sub(
        files["gl/shaders/render.comp"],
        "#ifdef DEFERRED_GATHER\n#define METABALL_PLAIN_WALK  // shared/intersect.h: the walk NVIDIA "
        "compiles well here\n#endif\n",
        "#define METABALL_PLAIN_WALK\n")


def no_tree_gather_at_all(files):
    """A diagnosis, not an image: a point past the overflow list's capacity is dropped, not
    gathered in the ray tree, so the deferred kernel has no gather code."""
    files["gl/shaders/render.comp"] = sub(
        files["gl/shaders/render.comp"],
        "if (place >= shared_header.overflow_capacity) return false;",
        "if (place >= shared_header.overflow_capacity) return true;")


def no_point_records(files):
    """A diagnosis, not an image: the deferred kernel records no point (defer_gather only
    returns true) and writes no count."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "bool defer_gather(vec3 p, vec3 weight) {\n",
                   "bool defer_gather(vec3 p, vec3 weight) {\n  return true;\n")
    files[p] = sub(files[p], "  gather_counts[deferred_pixel] = deferred_points;\n", "")


def whole_point_write(files):
    """The deferred kernel writes each point whole (its next 0 until a later point links it):
    two 16-byte stores, not a field at a time."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "  gather_points[at].position = p;\n  gather_points[at].weight = weight;\n",
                   "  gather_points[at] = GatherPoint(p, 0u, weight, 0u);\n")


def no_point_count(files):
    """A diagnosis, not an image: the deferred kernel writes no count of points per pixel."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "  gather_counts[deferred_pixel] = deferred_points;\n", "")


def slots_only(files):
    """A diagnosis, not an image: points past a pixel's GATHER_SLOTS are dropped, no overflow."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "  } else {\n    if (deferred_retrace) return true;\n",
                   "  } else {\n    return true;\n    if (deferred_retrace) return true;\n")


def third_point_in_place(files):
    """A pixel's third point in its own place of the overflow (plane GATHER_SLOTS, no atomic, no
    capacity), a fourth lists the pixel to be traced again."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], """  } else {
    if (deferred_retrace) return true;
    uint place = atomicAdd(shared_header.overflow_wanted, 1u);
    if (place >= shared_header.overflow_capacity) {
      deferred_retrace = true;""", """  } else if (deferred_points == GATHER_SLOTS) {
    at = GATHER_SLOTS * pixels + deferred_pixel;
    gather_points[deferred_last].next = at;
  } else {
    if (deferred_retrace) return true;
    {
      deferred_retrace = true;""")
    files[p] = sub(files[p], """      return true;
    }
    at = GATHER_SLOTS * pixels + place;
    gather_points[deferred_last].next = at;
  }""", """      return true;
    }
  }""")


def layout_constant(name, old, new):
    """gl/shaders/layout.h's constant `name` set to `new` (from `old`)."""
    def edit(files):
        p = "gl/shaders/layout.h"
        files[p] = sub(files[p], f"CONST uint {name} = {old}u;", f"CONST uint {name} = {new}u;")
    return edit


def shared_group_size(size):
    """gather_shared.comp's work group of `size` invocations a listed pixel, not 256."""
    return layout_constant("SHARED_GATHER_SIZE", 256, size)


def shared_flat(size):
    """gather_shared.comp's invocations stride over the gather's runs laid end to end (lane i
    takes its i-th photon, then i + SIZE, ...), not over each run in turn: a gather of nine
    short runs is one step for the group, not nine. Group of `size`."""
    def edit(files):
        shared_group_size(size)(files)
        p = "gl/shaders/gather_shared.comp"
        files[p] = sub(files[p], """    for (uint r = 0u; r < GATHER_RUNS; ++r) {
      RunColumn column = run_column(runs, r);
      for (uint i = runs.begin[r] + lane; i < runs.end[r]; i += SHARED_GATHER_SIZE)
        sum += run_photon_contribution(i, column, point.position);
    }
""", """    uint first[GATHER_RUNS];  // each run's place in the gather's sequence
    uint visits = 0u;
    for (uint r = 0u; r < GATHER_RUNS; ++r) {
      first[r] = visits;
      visits += runs.end[r] - runs.begin[r];
    }
    for (uint i = lane; i < visits; i += SHARED_GATHER_SIZE) {
      uint photon = 0u;
      uint run = 0u;
      for (uint r = 0u; r < GATHER_RUNS; ++r) {
        if (i >= first[r]) {
          photon = runs.begin[r] + (i - first[r]);
          run = r;
        }
      }
      sum += run_photon_contribution(photon, run_column(runs, run), point.position);
    }
""")
    return edit


def no_tiles(size):
    """gather.comp without its tiled gather (compiled out), gather_shared.comp's group of
    `size`."""
    def edit(files):
        shared_group_size(size)(files)
        p = "gl/shaders/gather.comp"
        files[p] = sub(files[p], "bool tiles = dispatch.tile_visits > 0u &&", "bool tiles = false &&")
    return edit


def narrow_group_size(size):
    """gather_shared.comp's narrow groups of `size` invocations, not 32."""
    return layout_constant("SHARED_GATHER_NARROW", 32, size)


def scatter_valid_only(files):
    """count_scatter.comp writes only the valid photons and their keys: the tail past them
    (invalid photons, each placed by an atomic on one counter) is never read by a gather."""
    p = "gl/shaders/count_scatter.comp"
    files[p] = sub(files[p], """  uint key = photon_sort_key(photon);
""", """  uint key = photon_sort_key(photon);
  if (key == VOXEL_KEY_INVALID) return;
""")


def overflow_chunks(files):
    """render.comp's overflow places taken four at a time by a pixel (one atomic for up to four
    points), not one atomic a point."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "bool deferred_retrace = false;  // the pixel is listed to be traced again\n",
                   "bool deferred_retrace = false;  // the pixel is listed to be traced again\n"
                   "uint deferred_next = 0u;  // the pixel's overflow places [next, end)\n"
                   "uint deferred_end = 0u;\n")
    files[p] = sub(files[p], """    uint place = atomicAdd(shared_header.overflow_wanted, 1u);
    if (place >= shared_header.overflow_capacity) {""", """    if (deferred_next == deferred_end) {
      deferred_next = atomicAdd(shared_header.overflow_wanted, 4u);
      deferred_end = min(deferred_next + 4u, max(shared_header.overflow_capacity, deferred_next));
    }
    uint place = deferred_next;
    if (place >= deferred_end) {""")
    files[p] = sub(files[p], """    at = GATHER_SLOTS * pixels + place;
""", """    deferred_next++;
    at = GATHER_SLOTS * pixels + place;
""")


def overflow_dropped_past_third(files):
    """A diagnosis, not an image: a pixel's third point in its own place (plane GATHER_SLOTS, no
    atomic), its fourth and later dropped."""
    third_point_in_place(files)
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], """  } else {
    if (deferred_retrace) return true;
    {
      deferred_retrace = true;""", """  } else {
    return true;
    if (deferred_retrace) return true;
    {
      deferred_retrace = true;""")


def skip_zero_sums(files):
    """gather.comp leaves a pixel whose gathers found no photon within eps alone: no read and
    write of its image texel."""
    p = "gl/shaders/gather.comp"
    files[p] = sub(files[p], """  ivec2 at = ivec2(pixel);
  imageStore(""", """  if (sum == vec3(0.0f)) return;
  ivec2 at = ivec2(pixel);
  imageStore(""")


def no_retrace(files):
    """A diagnosis, not an image where the overflow fills: a point past the overflow's places is
    dropped, the pixel not listed to be traced again."""
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], """      deferred_retrace = true;
      uint k = atomicAdd(shared_header.retraced, 1u);
      shared_pixels[pixels + k] = deferred_pixel;
      if (k % RETRACE_GROUP == 0u) atomicAdd(shared_header.retrace_groups_x, 1u);
      return true;""", """      deferred_retrace = true;
      return true;""")


def retrace_flagged(files):
    """render.comp marks a pixel with a point past the overflow's places in its count (the top
    bit) instead of listing it; gather.comp lists the marked pixels to be traced again, and
    makes none of their gathers (the retrace overwrites the pixel)."""
    no_retrace(files)
    p = "gl/shaders/render.comp"
    files[p] = sub(files[p], "  gather_counts[deferred_pixel] = deferred_points;\n",
                   "  gather_counts[deferred_pixel] = deferred_points | (deferred_retrace ? 0x80000000u : 0u);\n")
    p = "gl/shaders/gather.comp"
    files[p] = sub(files[p], """  uint n = gather_counts[index];
  if (n == 0u) return;
""", """  uint n = gather_counts[index];
  if ((n & 0x80000000u) != 0u) {
    uint k = atomicAdd(shared_header.retraced, 1u);
    shared_pixels[pixels + k] = index;
    if (k % RETRACE_GROUP == 0u) atomicAdd(shared_header.retrace_groups_x, 1u);
    return;
  }
  if (n == 0u) return;
""")


def lazy_power(files):
    """The dense runs' photons read a field at a time: the position, then the power only where
    the photon is within eps (a third of the visits), 16 bytes of the others, not 32."""
    p = "shared/gather.h"
    files[p] = sub(files[p], """    for (uint i = begin; i < end; ++i) sum += photon_contribution(PHOTON(i), p, kernel, eps);
    return sum;""", """    for (uint i = begin; i < end; ++i) {
      vec3 d = p - PHOTON(i).position;
      float r2 = dot(d, d);
      if (r2 < eps * eps) sum += PHOTON(i).power * kernel_profile(kernel, sqrt(r2), eps);
    }
    return sum;""")
    files[p] = sub(files[p], """INLINE vec3 run_photon_contribution(SCENE_IN uint i, RunColumn column, vec3 p) {
""", """INLINE vec3 run_photon_contribution(SCENE_IN uint i, RunColumn column, vec3 p) {
  if (!column.check && FRAME.gather != GATHER_BRUTE) {
    vec3 d = p - PHOTON(i).position;
    float r2 = dot(d, d);
    if (r2 >= FRAME.eps * FRAME.eps) return vec3(0.0f);
    return PHOTON(i).power * kernel_profile(FRAME.gather_kernel, sqrt(r2), FRAME.eps);
  }
""")


def core_shadow_rays(files):
    """A shadow ray whose segment passes where one blob's kernel alone exceeds 1.01 T crosses
    the surface (the weights are positive, and the field is below T where a ray end lies outside
    the box): occluded() answers without the walk. Tried on the CPU on 2026-12-24 (pass 4 within
    the machine's spread), not yet on the GPU, whose shadow rays walk the segments per blob."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, "  float ray_peak = 0.0f;\n", "  float ray_peak = 0.0f;\n  bool core = false;\n")
    s = sub(s, "    ray_peak += blob.weight * q * q * q;\n",
            "    float kernel = blob.weight * q * q * q;\n    ray_peak += kernel;\n"
            "    core = core || kernel > 1.01f * threshold;\n")
    s = sub(s, """    PASS4_COUNT(metaball_culled, 1u);
    return false;
  }
""", """    PASS4_COUNT(metaball_culled, 1u);
    return false;
  }
  if (any_hit && core && (box_near > ray.tmin || box_far < ray.tmax)) {
    t = 0.5f * (t_cur + t_end);
    return true;
  }
""")
    files[p] = s


def fma_slabs(files):
    """The BVH's slab tests as one fused multiply-add a slab, lo * inv_dir - origin * inv_dir
    with the second product taken once a ray (Aila and Laine 2009), not (lo - origin) *
    inv_dir (passes 1 and 4 alike). A diagnosis of what the slabs cost: the product's rounding
    is relative to origin * inv_dir, not to the box's t, so far from the scene's origin (a light
    10^3 units away) the far end's widening of 4 ulps no longer covers it, and landing it needs
    a wider bound. GLSL only (the CPU build has no FMA: fma() would be a call). For the room
    with the vase, whose rays test 33 boxes each."""
    p = "shared/intersect.h"
    s = files[p]
    s = sub(s, """  vec3 a = (node.lo - origin) * inv_dir;
  vec3 b = (node.hi - origin) * inv_dir;
  vec3 near3 = min(a, b);""", """  vec3 a = fma(node.lo, inv_dir, -origin);  // origin: the ray's origin times inv_dir
  vec3 b = fma(node.hi, inv_dir, -origin);
  vec3 near3 = min(a, b);""")
    s = sub(s, "  vec3 inv_dir = vec3(1.0f) / ray.dir;\n",
            "  vec3 inv_dir = vec3(1.0f) / ray.dir;\n  vec3 origin_inv = ray.origin * inv_dir;\n")
    s = sub(s, "node_interval(NODE(0u), ray.origin, inv_dir,", "node_interval(NODE(0u), origin_inv, inv_dir,")
    s = sub(s, "node_interval(near_node, ray.origin, inv_dir,", "node_interval(near_node, origin_inv, inv_dir,")
    s = sub(s, "node_interval(far_node, ray.origin, inv_dir,", "node_interval(far_node, origin_inv, inv_dir,")
    files[p] = s


def none(files):
    """The base commit's sources as they are."""


# name -> (the commit whose sources it edits, edit)
VARIANTS = {
    # The first diagnosis (runs of 2026-12-21 on H200; metaballs and glass sphere).
    "cba000a/base": none,
    "cba000a/loop": flat_loop,
    "cba000a/shadow1": one_shadow_site,
    "cba000a/noblob": no_blob_arrays,
    "cba000a/packed": packed_ray_stack,
    "cba000a/leaf1": single_leaf_skip,
    "cba000a/combo": chain(no_blob_arrays, packed_ray_stack, single_leaf_skip),
    # The BVH's stacks (room with the vase).
    "60f69b8/base": none,
    "60f69b8/stack32": bvh_stack_size(32),
    "60f69b8/shadow1": one_shadow_site,
    "60f69b8/unordered": unordered,
    "60f69b8/noshadow": no_shadows,
    "60f69b8/g64": shared_bvh_stack,
    "60f69b8/g32": chain(shared_bvh_stack, bvh_stack_size(32)),
    "60f69b8/g24": chain(shared_bvh_stack, bvh_stack_size(24)),
    "60f69b8/g32pack": chain(shared_packed_bvh_stack, bvh_stack_size(32)),
    "60f69b8/g32s1": chain(shared_bvh_stack, bvh_stack_size(32), one_shadow_site),
    "ff0e6a2/base": none,
    "ff0e6a2/ts6": ray_stack_6,
    "ff0e6a2/p32": bvh_stack_size(32),
    "ff0e6a2/u32": chain(unpacked_shared_bvh_stack, bvh_stack_size(32)),
    # The voxel pass's ray trees on the H100, 2026-12-22: 0.5 ms slower than at 2974085 while
    # the `none` kernel and pass 1 are not. The metaball walk of each commit between, and the
    # peak bound alone, with 956128a's binary; and the gather loop of 4ebeab7 (55dde37 undone).
    "956128a/base": none,
    "956128a/i2974085": file_of("shared/intersect.h", "2974085"),
    "956128a/ia213d40": file_of("shared/intersect.h", "a213d40"),
    "956128a/idf6a23e": file_of("shared/intersect.h", "df6a23e"),
    "956128a/i4ebeab7": file_of("shared/intersect.h", "4ebeab7"),
    "956128a/nopeak": no_peak_bound,
    "956128a/g4ebeab7": file_of("shared/gather.h", "4ebeab7"),
    # Every shader source as it was at 2974085 (the three files that changed since): for the
    # newer binary, against 2974085's own (a host-side cause of the voxel pass's regression).
    "956128a/s2974085": chain(file_of("shared/intersect.h", "2974085"),
                              file_of("shared/gather.h", "2974085"),
                              file_of("shared/types.h", "2974085")),
    "956128a/notree": no_tree_gather,
    "956128a/notree-i2974085": chain(no_tree_gather, file_of("shared/intersect.h", "2974085")),
    "956128a/plaintree": plain_tree_runs,
    "956128a/plaintree-i2974085": chain(plain_tree_runs, file_of("shared/intersect.h", "2974085")),
    "956128a/plaintree-ia213d40": chain(plain_tree_runs, file_of("shared/intersect.h", "a213d40")),
    "956128a/plaintree-i4ebeab7": chain(plain_tree_runs, file_of("shared/intersect.h", "4ebeab7")),
    "956128a/plaintree-nopeak": chain(plain_tree_runs, no_peak_bound),
    # Which of the metaball changes after a213d40 makes the voxel pass's ray trees slow.
    "956128a/plaintree-u3000bb4": chain(plain_tree_runs, undo("3000bb4")),
    "956128a/plaintree-udf6a23e": chain(plain_tree_runs, undo("84bc874"), midpoint_polish),
    "956128a/plaintree-u84bc874": chain(plain_tree_runs, undo("84bc874")),
    # All three undone, the single-blob segments (8d0eabc) kept: the shape of the fix.
    "956128a/plaintree-u3": chain(plain_tree_runs, undo("3000bb4"), undo("84bc874"),
                                  midpoint_polish),
    "956128a/u3000bb4": undo("3000bb4"),
    "956128a/udf6a23e": chain(undo("84bc874"), midpoint_polish),
    # The polish's loop kept rolled (a code-size cliff?), and the walks between a213d40 and HEAD.
    "956128a/plaintree-dynpolish": chain(plain_tree_runs, polish_not_unrolled),
    "956128a/dynpolish": polish_not_unrolled,
    "956128a/plaintree-i84bc874": chain(plain_tree_runs, file_of("shared/intersect.h", "84bc874")),
    "956128a/plaintree-i8d0eabc": chain(plain_tree_runs, file_of("shared/intersect.h", "8d0eabc")),
    "956128a/nounroll": nv_option("unroll none"),
    "956128a/inlineall": nv_option("inline all"),
    # 2026-12-22, sixth session: the shared changes of the CPU's work, timed on the GPU's
    # kernels with 82d9592's binary: before them, the segments' kernels from the support
    # interval (bc9623a), and with the BVH walk that keeps the child it read (82d9592: "own").
    "6b01a7d/pre": none,
    "bc9623a/q": none,
    # Pass 4's BVH stack one entry a slot, as pass 1's (which the walk above made twice as fast
    # on the room with the vase while pass 4 gained 3%).
    "82d9592/unpacked": unpacked_pass4_stack,
    # A diagnosis: what pass 4's ray trees cost without their shadow rays.
    "82d9592/noshadow": no_shadows,
    # The shadow rays' walk without the polish (920f2f6), and the deferred kernel's plain walk
    # in the kernel of --gather none too, before and after it.
    "82d9592/plain": plain_walk_everywhere,
    "920f2f6/any": none,
    "920f2f6/anyplain": plain_walk_everywhere,
    # One traversal a ray tree (the shadow rays through the tree's own call).
    "5ad15db/onesite": none,
    "5ad15db/onesiteplain": plain_walk_everywhere,
    # A diagnosis: the deferred kernel without its in-tree gathers (a point past the overflow
    # list's capacity is dropped), which then compiles without any gather code.
    "46ad959/base": none,
    "46ad959/notreegather": no_tree_gather_at_all,
    # Diagnoses of what the deferred ray trees cost beyond the kernel of --gather none: no point
    # recorded at all, and no count per pixel written.
    "d21f6f0/base": none,
    "d21f6f0/norecord": no_point_records,
    "d21f6f0/whole": whole_point_write,
    "d21f6f0/nocount": no_point_count,
    "d21f6f0/slotsonly": slots_only,
    # Not yet timed (no device time was left): the third point without the overflow's atomic.
    "d21f6f0/third": third_point_in_place,
    # gather_shared.comp's group size and how it strides (timed with --tile-gather and
    # --shared-gather swept: 2026-12-22, seventh session).
    "b3cc22a/base": none,
    "b3cc22a/sg64": shared_group_size(64),
    "b3cc22a/sg128": shared_group_size(128),
    "b3cc22a/flat": shared_flat(256),
    "b3cc22a/flat64": shared_flat(64),
    "b3cc22a/flat128": shared_flat(128),
    "b3cc22a/sg32": shared_group_size(32),
    "b3cc22a/notile64": no_tiles(64),
    # The narrow and wide groups (086881b: the session's narrow groups; timed from the same
    # shaders with --wide-gather 4096, the default they were first built with).
    "086881b/base": none,
    "086881b/n64": narrow_group_size(64),
    # Passes 3 and 4's atomics on one counter: the counting sort's invalid photons, the
    # overflow's places.
    "086881b/validonly": scatter_valid_only,
    "086881b/ovfchunk": overflow_chunks,
    "086881b/ovfdrop": overflow_dropped_past_third,
    # The image left alone where a pixel's gathers add nothing.
    "f2ab1b3/base": none,
    "f2ab1b3/zeroskip": skip_zero_sums,
    # The deferred ray trees without the retrace list's atomics.
    "0dddd91/base": none,
    "0dddd91/retraceflag": retrace_flagged,
    "0dddd91/noretrace": no_retrace,
    # The planes kernel's base (2026-12-24), and what to time next on it.
    "97f2c4e/base": none,
    "97f2c4e/core": core_shadow_rays,
    "97f2c4e/fmaslab": fma_slabs,
    # The dense runs' photons' power read only where they count.
    "463b19f/base": none,
    "463b19f/lazypower": lazy_power,
}


def sources(commit):
    data = subprocess.run(["git", "archive", "--format=tar", commit, "src/shared", "src/gl/shaders"],
                          check=True, capture_output=True).stdout
    files = {}
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        for member in tar.getmembers():
            if member.isfile():
                files[member.name[len("src/"):]] = tar.extractfile(member).read().decode()
    return files


def summary(path):
    """The bench JSON of tools/gpu-variants.sh (a tar, or a folder, of VARIANT.rN.json): each
    row's pass 4 split into the ray trees and the gathers (the deferred gather's passes)."""
    files = {}
    p = pathlib.Path(path)
    if p.is_dir():
        for f in sorted(p.glob("*.json")):
            files[f.name] = f.read_text()
    else:
        with tarfile.open(p) as tar:
            for member in tar.getmembers():
                if member.isfile() and member.name.endswith(".json"):
                    files[pathlib.Path(member.name).name] = tar.extractfile(member).read().decode()
    print("variant round photons method: pass 1, pass 4 = ray trees + gathers, frame (ms); "
          "programs compiled (s)")
    for name in sorted(files):
        stem = name[:-len(".json")]
        variant, _, round_ = stem.rpartition(".")
        for row in json.loads(files[name])["rows"]:
            if row.get("skipped"):
                continue
            ms = row["ms"]
            built = row.get("gl_programs", {}).get("build_ms", 0.0) / 1000.0
            print(f"{variant} {round_} {row['photons']} {row['method']}: {ms['trace']:.3f}, "
                  f"{ms['render']:.3f} = {ms['render'] - ms['gather']:.3f} + {ms['gather']:.3f}, "
                  f"{ms['frame']:.3f}; {built:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", help="commit whose sources the variants edit")
    parser.add_argument("--out", help="folder that gets one folder per variant")
    parser.add_argument("--summary", metavar="JSON", help="instead: tabulate tools/gpu-variants.sh's "
                        "json.tar (or a folder of its files)")
    parser.add_argument("names", nargs="*", help="variants (default: all of the base's)")
    args = parser.parse_args()
    if args.summary:
        summary(args.summary)
        return
    if not args.base or not args.out:
        parser.error("--base and --out make variants (or --summary JSON)")
    commit = subprocess.run(["git", "rev-parse", "--short=7", args.base], check=True,
                            capture_output=True, text=True).stdout.strip()
    known = {k.split("/")[1]: v for k, v in VARIANTS.items() if k.split("/")[0] == commit}
    if not known:
        sys.exit(f"pass4-variants: no variants on {commit} (there are: "
                 f"{', '.join(sorted({k.split('/')[0] for k in VARIANTS}))})")
    for name in args.names or sorted(known):
        if name not in known:
            sys.exit(f"pass4-variants: no variant '{name}' on {commit} ({', '.join(sorted(known))})")
        files = sources(commit)
        known[name](files)
        root = pathlib.Path(args.out) / name
        shutil.rmtree(root, ignore_errors=True)
        for path, text in files.items():
            (root / path).parent.mkdir(parents=True, exist_ok=True)
            (root / path).write_text(text)
        print(f"{root}: {commit} {name}")


if __name__ == "__main__":
    main()
