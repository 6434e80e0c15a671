// Pass 1 (photon emission and tracing) and pass 4 (ray tracing with the photon gather of
// gather.h), written once for the CPU reference and the GPU shaders. Both passes share the scene intersection and
// the optics; neither recurses (GLSL cannot): photons follow one path, camera rays keep an
// explicit stack of pending branches.
#ifndef CAUSTICS_SHARED_TRACE_H
#define CAUSTICS_SHARED_TRACE_H

#include "gather.h"
#include "intersect.h"
#include "optics.h"
#include "sampling.h"
#include "spectrum.h"
#include "types.h"

CAUSTICS_BEGIN

// ---- Pass 1: photons ---------------------------------------------------------------------------

// Light that emits photon `index`, or FRAME.light_count when none does.
INLINE uint photon_light(SCENE_IN uint index) {
  for (uint l = 0u; l < FRAME.light_count; ++l) {
    Light light = LIGHT(l);
    if (index >= light.first_photon && index - light.first_photon < light.grid_x * light.grid_y)
      return l;
  }
  return FRAME.light_count;
}

// Origin, direction and power of photon `index`: node (i, j) of its light's grid, at the
// cell's centre or jittered inside it (FRAME_JITTER). The power of a photon is its share of the
// light's power, so that the photon count does not change the picture's brightness:
//   aimed point light: intensity power/(4 pi) times the solid angle of its cell of the aim
//   rectangle (cell area * cos / distance^2);
//   omni point light: equal-area sphere map, power / N;
//   rect light: cosine-weighted direction from a low-discrepancy sequence, power / N.
INLINE bool emit_photon(SCENE_IN uint index, OUT(Ray) ray, OUT(vec3) power) {
  ray = make_ray(vec3(0.0f), vec3(0.0f, 0.0f, 1.0f), 0.0f, T_INFINITY);
  power = vec3(0.0f);
  uint l = photon_light(SCENE index);
  if (l >= FRAME.light_count) return false;
  Light light = LIGHT(l);
  uint local = index - light.first_photon;
  uint i = local % light.grid_x;
  uint j = local / light.grid_x;
  vec2 jitter = vec2(0.5f);
  if ((FRAME.flags & FRAME_JITTER) != 0u) {
    uint h = hash2_u32(index, FRAME.seed);
    jitter = vec2(u01(h), u01(hash_u32(h)));
  }
  float u = (float(i) + jitter.x) / float(light.grid_x);
  float v = (float(j) + jitter.y) / float(light.grid_y);
  float count = float(light.grid_x) * float(light.grid_y);

  if (light.type == LIGHT_POINT_AIMED) {
    vec3 target = light.corner + u * light.edge_u + v * light.edge_v;
    vec3 to = target - light.position;
    float dist2 = dot(to, to);
    if (dist2 <= 0.0f) return false;
    vec3 dir = to * inversesqrt(dist2);
    vec3 area_normal = cross(light.edge_u, light.edge_v);  // |area_normal| = rectangle area
    float solid_angle = abs(dot(dir, area_normal)) / (count * dist2);
    power = light.power * (solid_angle / (4.0f * PI));
    ray = make_ray(light.position, dir, 0.0f, T_INFINITY);
    return true;
  }
  if (light.type == LIGHT_POINT) {
    power = light.power / count;
    ray = make_ray(light.position, sphere_direction(u, v), 0.0f, T_INFINITY);
    return true;
  }
  if (light.type == LIGHT_RECT) {
    vec3 n = normalize(cross(light.edge_u, light.edge_v));
    // R2 sequence (Roberts 2018) decorrelated from the position grid by the index order.
    uint h = hash2_u32(l, FRAME.seed);
    float a = fract(u01(h) + float(local) * 0.7548776662f);
    float b = fract(u01(hash_u32(h)) + float(local) * 0.5698402910f);
    vec3 origin = light.corner + u * light.edge_u + v * light.edge_v;
    power = light.power / count;
    ray = make_ray(offset_point(origin, n, FRAME.scene_scale), cosine_direction(n, a, b), 0.0f,
                   T_INFINITY);
    return true;
  }
  return false;
}

// Traces photon `index` through mirrors and glass to the first diffuse surface. Stored (valid)
// only after at least one specular bounce, a caustic photon, unless FRAME_STORE_DIRECT; invalid
// when it leaves the scene, is absorbed, or runs out of depth (FRAME.max_depth segments).
INLINE Photon trace_photon(SCENE_IN uint index) {
  Photon photon = {vec3(0.0f), 0u, vec3(0.0f), 0.0f};
  Ray ray;
  vec3 power;
  if (!emit_photon(SCENE index, ray, power)) return photon;
  float wavelength = 0.0f;
  if ((FRAME.flags & FRAME_SPECTRAL) != 0u) {
    // Wavelengths along the photon index by the golden ratio (a Weyl sequence, exact in 32-bit
    // fixed point), turned by the seed: the grid's neighbours take wavelengths far apart, so a
    // gather sees the whole spectrum and a pass covers it evenly, with no bands of one colour.
    uint u = index * 2654435769u + hash_u32(FRAME.seed ^ 0x5bd1e995u);
    wavelength = spectrum_wavelength(u01(u));
    power *= spectral_rgb_weight(wavelength);
  }
  uint bounces = 0u;
  for (uint depth = 0u; depth < FRAME.max_depth; ++depth) {
    Hit hit;
    if (!intersect_scene(SCENE ray, hit)) return photon;
    Material m = MATERIAL(hit.material);
    if (m.type == MATERIAL_DIFFUSE) {
      if (bounces > 0u || (FRAME.flags & FRAME_STORE_DIRECT) != 0u) {
        photon.position = hit.position;
        photon.flags = PHOTON_VALID | (min(bounces, 255u) << 8u);
        photon.power = power;
        photon.wavelength = wavelength;
      }
      return photon;
    }
    vec3 dir;
    if (m.type == MATERIAL_MIRROR) {
      power *= m.color;
      dir = mirror_dir(ray.dir, hit.normal, hit.shading);
    } else {
      Interface side = glass_interface(ray.dir, hit.normal, hit.shading,
                                       relative_ior(m, wavelength));
      power *= beer_lambert(side.entering ? m.outside_absorption : m.absorption, hit.t);
      vec3 refracted;
      bool reflects = !refract_dir(ray.dir, side.normal, side.eta, refracted);  // TIR
      if (!reflects) {
        float fresnel = fresnel_dielectric(side.cos_i, side.eta);
        if ((FRAME.flags & FRAME_PHOTON_ROULETTE) != 0u) {
          reflects = u01(hash2_u32(index * 16u + depth, FRAME.seed)) < fresnel;
        } else {
          power *= 1.0f - fresnel;
        }
      }
      dir = reflects ? reflect_dir(ray.dir, side.normal) : refracted;
    }
    if (max(max(power.x, power.y), power.z) <= 0.0f) return photon;
    ray = spawn_ray(hit.position, hit.normal, dir, FRAME.scene_scale);
    bounces++;
  }
  return photon;
}

// ---- Pass 4: direct light ------------------------------------------------------------------

// The shadow rays of a diffuse point p (unit normal n facing the viewer), one at a time
// (next_shadow_ray): its lights in order, a rect light's s x s stratified samples each, and the
// radiance each adds to the pixel where nothing blocks it: `weight` (the path's weight times
// albedo / pi) times the irradiance it brings. Glass and mirrors cast shadows here; the light
// they redirect arrives as the caustic term. On the GPU the ray tree traces them through the
// one call of the traversal it makes for its own rays (trace_radiance): there every call is a
// copy of the traversal and the metaball walk in the kernel, and the shadow rays' own two made
// pass 4 without the gather 0.39 ms slower on the H100 (1.18 against 0.79 ms: docs/
// benchmarks.md, "One traversal a ray tree"). The CPU traces them where their point is met.
struct ShadowRays {
  VEC3(p);
  uint light;  // the next light to take (none left from FRAME.light_count on)
  VEC3(n);
  uint sample_index;  // the next sample of that light ("sample" is reserved in GLSL)
  VEC3(weight);
  uint hash;  // a rect light's jitter, hashed on from sample to sample
};

INLINE ShadowRays shadow_rays_of(vec3 p, vec3 n, vec3 weight) {
  ShadowRays s = {p, 0u, n, 0u, weight, 0u};
  return s;
}
INLINE ShadowRays no_shadow_rays() {
  ShadowRays s = {vec3(0.0f), 0xffffffffu, vec3(0.0f), 0u, vec3(0.0f), 0u};
  return s;
}

// The point's next shadow ray towards a light that faces it, and the radiance it adds where
// nothing blocks it; false where none is left.
INLINE_ALWAYS bool next_shadow_ray(SCENE_IN INOUT(ShadowRays) s, OUT(Ray) ray,
                                   OUT(vec3) adds) {
  ray = make_ray(vec3(0.0f), vec3(0.0f, 0.0f, 1.0f), 0.0f, 0.0f);
  adds = vec3(0.0f);
  while (s.light < FRAME.light_count) {
    Light light = LIGHT(s.light);
    if (light.type == LIGHT_RECT) {
      vec3 ln = normalize(cross(light.edge_u, light.edge_v));
      uint side = max(light.shadow_samples, 1u);
      // Stratified samples, jittered by a hash of the point and the seed (a new pattern each
      // progressive pass): noise instead of banding.
      if (s.sample_index == 0u) {
        s.hash = hash_u32(floatBitsToUint(s.p.x) ^
                          hash_u32(floatBitsToUint(s.p.y) ^
                                   hash_u32(floatBitsToUint(s.p.z) ^ FRAME.seed)));
      }
      while (s.sample_index < side * side) {
        uint a = s.sample_index / side;
        uint b = s.sample_index % side;
        s.sample_index++;
        s.hash = hash_u32(s.hash);
        float u = (float(a) + u01(s.hash)) / float(side);
        float v = (float(b) + u01(hash_u32(s.hash + 1u))) / float(side);
        vec3 target = light.corner + u * light.edge_u + v * light.edge_v;
        vec3 to = target - s.p;
        float dist2 = dot(to, to);
        vec3 dir = to * inversesqrt(dist2);
        float cos_surface = dot(s.n, dir);
        float cos_light = -dot(ln, dir);
        if (cos_surface <= 0.0f || cos_light <= 0.0f) continue;
        PASS4_COUNT(shadow_rays, 1u);
        ray = shadow_ray(s.p, s.n, target, FRAME.scene_scale);
        // Radiance power / (pi A) times the sample's solid angle A cos_light / (s^2 dist2).
        adds = s.weight * light.power *
               (cos_surface * cos_light / (PI * float(side * side) * dist2));
        return true;
      }
    } else if (s.sample_index == 0u) {
      s.sample_index = 1u;
      vec3 to = light.position - s.p;
      float dist2 = dot(to, to);
      float cos_surface = dot(s.n, to * inversesqrt(dist2));
      if (cos_surface > 0.0f) {
        PASS4_COUNT(shadow_rays, 1u);
        ray = shadow_ray(s.p, s.n, light.position, FRAME.scene_scale);
        adds = s.weight * light.power * (cos_surface / (4.0f * PI * dist2));
        return true;
      }
    }
    s.light++;
    s.sample_index = 0u;
  }
  return false;
}

// DEFER_GATHER(p, weight): a pass 4 that gathers in a pass of its own (the GL backend's
// deferred gather, gl/shaders/render.comp) records the diffuse point p, whose caustic
// irradiance adds to the pixel times `weight`, and is true where it did; the ray tree then
// leaves that caustic out. Elsewhere it is false: each gather is made where its point is met.
#ifndef DEFER_GATHER
#define DEFER_GATHER(p, weight) false
#endif

// ---- Pass 4: the ray tree ------------------------------------------------------------------

#ifndef TRACE_STACK_SIZE
#define TRACE_STACK_SIZE 17  // MAX_TRACE_DEPTH + 1: depth-first, one pending branch per level
#endif
CONST float MIN_PATH_WEIGHT = 1e-3f;  // branches weaker than this are not traced

// A pending branch of the ray tree: its ray (from spawn_ray: tmin 0, no tmax), the product of
// the Fresnel, reflectance and absorption factors so far, the segments traced before it, and its
// wavelength in nm once the path has met dispersive glass (0: RGB). The stack keeps it in three
// 16-byte entries, (origin, depth), (dir, wavelength) and the weight: the GPU keeps a
// dynamically indexed array in local memory, one 16-byte slot per element or member: with a
// stack of whole Rays and vertices (seven slots an entry) the glass sphere's pass 4 took 5.62
// ms on the H200, with this 4.21 ms (docs/benchmarks.md, "The GPU regression found").
struct PathStack {
  vec4 origin_depth[TRACE_STACK_SIZE];
  vec4 dir_wavelength[TRACE_STACK_SIZE];
  vec3 weight[TRACE_STACK_SIZE];
};

// A macro, not a function: GLSL passes an inout argument by copy in and out, the whole stack.
#define PUSH_BRANCH(stack_, top_, ray_, weight_, depth_, wavelength_)          \
  {                                                                             \
    Ray pushed_ = ray_;                                                         \
    stack_.origin_depth[top_] = vec4(pushed_.origin, float(depth_));            \
    stack_.dir_wavelength[top_] = vec4(pushed_.dir, wavelength_);               \
    stack_.weight[top_] = weight_;                                              \
    top_++;                                                                     \
  }

// Camera ray through pixel (x, y), y = 0 at the top of the image, `offset` pixels from its
// centre (x to the right, y down).
INLINE Ray camera_ray(Camera camera, uvec2 pixel, uvec2 size, vec2 offset) {
  float sx = (2.0f * (float(pixel.x) + 0.5f + offset.x) / float(size.x) - 1.0f) *
             camera.tan_half_fov * camera.aspect;
  float sy = (1.0f - 2.0f * (float(pixel.y) + 0.5f + offset.y) / float(size.y)) * camera.tan_half_fov;
  return make_ray(camera.position, normalize(camera.forward + sx * camera.right + sy * camera.up), 0.0f,
                  T_INFINITY);
}

INLINE bool path_weight_matters(vec3 w) { return max(max(w.x, w.y), w.z) >= MIN_PATH_WEIGHT; }

// Radiance along a camera ray: reflection and refraction split with Fresnel weights (TIR sends
// everything back), up to FRAME.max_depth segments per path.
// `spectral_u` in [0, 1): where in the spectrum a path that meets dispersive glass takes its
// wavelength.
INLINE vec3 trace_radiance(SCENE_IN Ray primary, float spectral_u) {
  PathStack stack;
  int top = 0;
  PUSH_BRANCH(stack, top, primary, vec3(1.0f), 0u, 0.0f);
  vec3 radiance = vec3(0.0f);
  ShadowRays shadows = no_shadow_rays();  // those of the last diffuse point, still to trace
  for (;;) {
    // The next ray: the last diffuse point's next shadow ray, else the next pending branch.
    Ray ray;
    vec3 shadow_adds = vec3(0.0f);
#ifdef CAUSTICS_CPP
    const bool shadow = false;  // the CPU traces them where their point is met (below)
#else
    bool shadow = next_shadow_ray(SCENE shadows, ray, shadow_adds);
#endif
    vec3 weight = vec3(0.0f);
    uint depth = 0u;
    float wavelength = 0.0f;
    if (!shadow) {
      if (top == 0) break;
      --top;
      ray = make_ray(vec3(stack.origin_depth[top]), vec3(stack.dir_wavelength[top]), 0.0f,
                     T_INFINITY);
      weight = stack.weight[top];
      depth = uint(stack.origin_depth[top].w) + 1u;  // with this ray's segment
      wavelength = stack.dir_wavelength[top].w;
      PASS4_COUNT(rays, 1u);
    }
    // The ray tree's one traversal, for its own rays and the shadow rays alike.
    uint best;
    float t;
    vec3 n;
    vec2 uv;
    bool found = trace_primitives(SCENE ray, shadow, best, t, n, uv);
    if (shadow) {
      if (!found) radiance += shadow_adds;
      continue;
    }
    if (!found) {
      radiance += weight * FRAME.background;
      continue;
    }
    Hit hit = scene_hit(SCENE ray, found, best, t, n, uv);
    Material m = MATERIAL(hit.material);
    if (m.type == MATERIAL_DIFFUSE ||
        !(HAS_MATERIAL_TYPE(MATERIAL_MIRROR) || HAS_MATERIAL_TYPE(MATERIAL_GLASS))) {
      // albedo / pi times the direct and caustic irradiance, plus the scene's ambient term: the
      // caustic here or in a pass of its own (DEFER_GATHER), the direct light by the shadow
      // rays that the next iterations trace.
      vec3 albedo_weight = weight * m.color;
      bool deferred = DEFER_GATHER(hit.position, albedo_weight * (1.0f / PI));
      vec3 caustic = deferred ? vec3(0.0f) : caustic_irradiance(SCENE hit.position);
      radiance += albedo_weight * (caustic / PI + FRAME.ambient);
      vec3 facing = dot(hit.normal, -ray.dir) < 0.0f ? -hit.shading : hit.shading;
      shadows = shadow_rays_of(hit.position, facing, albedo_weight / PI);
#ifdef CAUSTICS_CPP
      // The CPU traces them here, in the same order, through occluded(): a copy of the
      // traversal of its own, specialised for shadow rays and inlined (through the loop's own
      // call they made the CPU reference's pass 4 6-8% slower; occluded() out of line, 4%).
      Ray to_light;
      vec3 adds;
      while (next_shadow_ray(SCENE shadows, to_light, adds)) {
        if (!occluded(SCENE to_light)) radiance += adds;
      }
#endif
      continue;
    }
    if (depth >= FRAME.max_depth || top + 2 > TRACE_STACK_SIZE) continue;
    if (HAS_MATERIAL_TYPE(MATERIAL_MIRROR) && m.type == MATERIAL_MIRROR) {
      vec3 w = weight * m.color;
      if (path_weight_matters(w)) {
        PUSH_BRANCH(stack, top,
                    spawn_ray(hit.position, hit.normal, mirror_dir(ray.dir, hit.normal, hit.shading),
                              FRAME.scene_scale),
                    w, depth, wavelength);
      }
      continue;
    }
    if (!HAS_MATERIAL_TYPE(MATERIAL_GLASS)) continue;
    vec3 w = weight;
    float nm = wavelength;
    if ((FRAME.flags & FRAME_SPECTRAL) != 0u && nm == 0.0f && is_dispersive(m)) {
      // From its first dispersive surface on, the path follows one wavelength, weighted by its
      // colour.
      nm = spectrum_wavelength(spectral_u);
      w *= spectral_rgb_weight(nm);
    }
    Interface side = glass_interface(ray.dir, hit.normal, hit.shading, relative_ior(m, nm));
    w *= beer_lambert(side.entering ? m.outside_absorption : m.absorption, hit.t);
    vec3 refracted;
    bool can_refract = refract_dir(ray.dir, side.normal, side.eta, refracted);
    float fresnel = can_refract ? fresnel_dielectric(side.cos_i, side.eta) : 1.0f;
    vec3 w_reflect = w * fresnel;
    if (path_weight_matters(w_reflect)) {
      PUSH_BRANCH(stack, top,
                  spawn_ray(hit.position, hit.normal, reflect_dir(ray.dir, side.normal),
                            FRAME.scene_scale),
                  w_reflect, depth, nm);
    }
    vec3 w_refract = w * (1.0f - fresnel);
    if (can_refract && path_weight_matters(w_refract)) {
      PUSH_BRANCH(stack, top, spawn_ray(hit.position, hit.normal, refracted, FRAME.scene_scale),
                  w_refract, depth, nm);
    }
  }
  return radiance;
}

// The pixel's place in the spectrum: the golden-ratio sequence over the pixel index, turned by
// the seed (as the photons' wavelengths are over theirs), so that neighbouring pixels seen
// through dispersive glass take wavelengths far apart and each pass covers the spectrum. 0 in
// a scene without dispersive glass, where no path uses it.
INLINE float pixel_spectral_u(SCENE_IN uvec2 pixel) {
  if ((FRAME.flags & FRAME_SPECTRAL) == 0u) return 0.0f;
  return u01((pixel.y * FRAME.image_size.x + pixel.x) * 2654435769u +
             hash_u32(FRAME.seed ^ 0x27d4eb2fu));
}

INLINE vec3 shade_pixel(SCENE_IN uvec2 pixel) {
  return trace_radiance(SCENE camera_ray(FRAME.camera, pixel, FRAME.image_size,
                                         vec2(FRAME.pixel_offset_x, FRAME.pixel_offset_y)),
                        pixel_spectral_u(SCENE pixel));
}

CAUSTICS_END

#endif  // CAUSTICS_SHARED_TRACE_H
