// The exact metaball intersection against a very fine brute-force march (double precision).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <vector>

#include "core/scene.h"
#include "shared/intersect.h"

using namespace caustics;

namespace {

struct BlobScene {
  std::vector<Blob> blobs;
  Shape shape{};
  SceneBuffers buffers;

  vec3 support_lo{1e30f}, support_hi{-1e30f};  // the supports' box: where the march walks

  BlobScene(std::vector<Blob> b, float threshold) : blobs(std::move(b)) {
    for (Blob& blob : blobs) {
      derive_blob(blob, threshold);
      support_lo = min(support_lo, blob.center - vec3(blob.radius));
      support_hi = max(support_hi, blob.center + vec3(blob.radius));
    }
    vec3 lo;
    vec3 hi;
    metaball_box(blobs.data(), uint(blobs.size()), threshold, lo, hi);  // the intersector's
    shape.type = SHAPE_METABALLS;
    shape.first = 0;
    shape.count = uint(blobs.size());
    shape.p0 = vec4(lo, threshold);
    shape.p1 = vec4(hi, 0.0f);
    buffers.blobs = blobs.data();
  }

  double field(const glm::dvec3& p) const {
    double f = 0.0;
    for (const Blob& b : blobs) {
      glm::dvec3 d = p - glm::dvec3(b.center);
      double q = 1.0 - glm::dot(d, d) / (double(b.radius) * b.radius);
      if (q > 0.0) f += b.weight * q * q * q;
    }
    return f - shape.p0.w;
  }

  // First sign change of the field along the ray, marching in steps of h; also the largest
  // field value met (to tell a grazing near-miss from a real disagreement).
  bool march(const Ray& ray, double h, double& t_hit, double& peak) const {
    glm::dvec3 o(ray.origin), d(ray.dir);
    double t_near = 0, t_far = 0;
    float tn, tf;
    peak = -1e30;
    if (!box_interval(support_lo, support_hi, ray, tn, tf)) return false;
    t_near = std::max<double>(ray.tmin, tn);
    t_far = std::min<double>(ray.tmax, tf);
    double f0 = field(o + t_near * d);
    peak = f0;
    for (double t = t_near + h; t <= t_far + h; t += h) {
      double te = std::min(t, t_far);
      double f1 = field(o + te * d);
      peak = std::max(peak, f1);
      if ((f0 > 0) != (f1 > 0)) {
        double a = te - h, b = te;
        for (int i = 0; i < 60; ++i) {
          double m = 0.5 * (a + b);
          if ((field(o + m * d) > 0) == (f0 > 0)) a = m; else b = m;
        }
        t_hit = 0.5 * (a + b);
        return true;
      }
      f0 = f1;
    }
    return false;
  }
};

std::vector<Blob> cluster() {
  return {{vec3(0.0f, 2.2f, 0.0f), 1.4f, 1.0f, 0, 0, 0},
          {vec3(0.9f, 2.0f, 0.3f), 1.2f, 1.0f, 0, 0, 0},
          {vec3(-0.8f, 2.5f, -0.4f), 1.3f, 1.0f, 0, 0, 0},
          {vec3(0.2f, 3.0f, 0.8f), 1.1f, 1.0f, 0, 0, 0},
          {vec3(-0.3f, 1.6f, 0.9f), 1.2f, 0.8f, 0, 0, 0},
          {vec3(0.5f, 2.6f, -0.9f), 1.15f, 1.2f, 0, 0, 0}};
}

// The cluster and a copy of it moved by (0.7, -0.4, 0.5): shapes of up to 12 blobs, more than
// two groups of the CPU's four SSE lanes.
std::vector<Blob> twelve_blobs() {
  std::vector<Blob> all = cluster();
  for (const Blob& b : cluster())
    all.push_back(Blob{b.center + vec3(0.7f, -0.4f, 0.5f), b.radius, b.weight, 0, 0, 0});
  return all;
}

}  // namespace

TEST(Metaballs, AgreesWithFineMarchOnRandomRays) {
  BlobScene s(cluster(), 0.25f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int hits = 0, disagreements = 0, grazing = 0;
  const int rays = 3000;
  for (int i = 0; i < rays; ++i) {
    // From a sphere of radius 6 around the cluster towards a random point inside its box;
    // a third of the rays start inside the box (as refracted rays do).
    vec3 target(u(rng) * 1.8f, 2.3f + u(rng) * 1.6f, u(rng) * 1.8f);
    vec3 origin = vec3(0.0f, 2.3f, 0.0f) + 6.0f * normalize(vec3(u(rng), u(rng), u(rng)));
    if (i % 3 == 0) origin = vec3(u(rng) * 0.7f, 2.3f + u(rng) * 0.7f, u(rng) * 0.7f);
    Ray ray = make_ray(origin, normalize(target - origin + vec3(0.01f, 0.0f, 0.0f)), 0.0f, 1e30f);
    float t;
    bool hit = intersect_metaballs(s.buffers, s.shape, ray, false, t);
    double t_ref = 0, peak = 0;
    bool ref = s.march(ray, 2e-4, t_ref, peak);
    hits += hit;
    if (hit && ref && std::abs(t - t_ref) < 1e-3) continue;
    if (!hit && !ref) continue;
    // A disagreement only counts where the field clearly crosses the threshold: a ray that
    // touches the surface within float rounding may go either way.
    if (std::abs(peak) < 1e-4 || (hit && ref && std::abs(t - t_ref) < 1e-2)) {
      grazing++;
      continue;
    }
    disagreements++;
    ADD_FAILURE() << "ray " << i << ": exact " << hit << " t=" << t << ", march " << ref
                  << " t=" << t_ref << " peak=" << peak;
    if (disagreements > 5) break;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(hits, rays / 3);  // the test exercises hits, not only misses
  EXPECT_LT(grazing, rays / 100);
}

// The shape's box (metaball_box: the spheres where a blob's kernel reaches T / n) holds every
// point where the field reaches the threshold, and is smaller than the supports' box: points
// drawn in the supports' box, a million of them, and the field in double.
TEST(Metaballs, TheBoxHoldsEveryPointWhereTheFieldReachesTheThreshold) {
  for (float threshold : {0.25f, 0.05f, 0.9f}) {
    SCOPED_TRACE("threshold " + std::to_string(threshold));
    BlobScene s(cluster(), threshold);
    const vec3 lo = vec3(s.shape.p0);
    const vec3 hi = vec3(s.shape.p1);
    EXPECT_TRUE(all(greaterThan(lo, s.support_lo)));
    EXPECT_TRUE(all(lessThan(hi, s.support_hi)));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    int inside = 0;
    // How near the faces a point above the threshold came: of this box, of the supports'.
    double closest = 1e30, closest_support = 1e30;
    for (int i = 0; i < 1000000; ++i) {
      const vec3 p = s.support_lo + vec3(u(rng), u(rng), u(rng)) * (s.support_hi - s.support_lo);
      if (s.field(glm::dvec3(p)) < 0.0) continue;
      ++inside;
      EXPECT_TRUE(all(greaterThanEqual(p, lo)) && all(lessThanEqual(p, hi)))
          << p.x << " " << p.y << " " << p.z;
      const vec3 margin = min(p - lo, hi - p);
      const vec3 support_margin = min(p - s.support_lo, s.support_hi - p);
      closest = std::min<double>(closest, std::min({margin.x, margin.y, margin.z}));
      closest_support = std::min<double>(
          closest_support, std::min({support_margin.x, support_margin.y, support_margin.z}));
    }
    EXPECT_GT(inside, 10000);
    EXPECT_LT(closest, 0.6 * closest_support) << "the surface is much nearer this box's faces";
  }
}

#if BLOB_INTERVALS_SSE
// The CPU's SSE loop over the blobs (blob_intervals_sse) gives the scalar loop's intervals, live
// bits and peak sum bit for bit: shapes of 1 to 9 blobs (partial groups of four), rays from
// outside and inside, walks clipped at either end.
TEST(Metaballs, TheSseBlobLoopIsTheScalarOne) {
  const std::vector<Blob> all = twelve_blobs();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int live_seen = 0;
  for (uint count = 1; count <= 9; ++count) {
    BlobScene s(std::vector<Blob>(all.begin(), all.begin() + count), 0.25f);
    for (int i = 0; i < 2000; ++i) {
      const vec3 origin =
          i % 2 == 0 ? vec3(0.0f, 2.3f, 0.0f) + 6.0f * normalize(vec3(u(rng), u(rng), u(rng)))
                     : vec3(u(rng), 2.3f + u(rng), u(rng));
      const vec3 target(u(rng) * 1.8f, 2.3f + u(rng) * 1.6f, u(rng) * 1.8f);
      const Ray ray = make_ray(origin, normalize(target - origin), 0.0f, 1e30f);
      const float t_cur = 0.5f * u(rng) + 1.0f;
      const float t_end = t_cur + 4.0f + 2.0f * u(rng);
      float t0s[MAX_BLOBS_PER_SHAPE] = {};
      float t1s[MAX_BLOBS_PER_SHAPE] = {};
      uint live = 0;
      float peak = 0.0f;
      blob_intervals_sse(s.buffers, s.shape, ray, t_cur, t_end, t0s, t1s, live, peak);
      uint want_live = 0;
      float want_peak = 0.0f;
      for (uint k = 0; k < count; ++k) {
        float t0, t1;
        if (!blob_interval(s.blobs[k], ray, t0, t1) || t1 <= t_cur || t0 >= t_end) continue;
        const float middle = 0.5f * (t0 + t1);
        const float half_length = 0.5f * (t1 - t0);
        const float offset = clamp(middle, max(t0, t_cur), min(t1, t_end)) - middle;
        const float q =
            max((half_length * half_length - offset * offset) * s.blobs[k].inv_radius2, 0.0f);
        want_peak += s.blobs[k].weight * q * q * q;
        want_live |= 1u << k;
        EXPECT_EQ(t0s[k], t0);
        EXPECT_EQ(t1s[k], t1);
      }
      ASSERT_EQ(live, want_live) << count << " blobs, ray " << i;
      ASSERT_EQ(peak, want_peak) << count << " blobs, ray " << i;
      live_seen += std::popcount(live);
    }
  }
  EXPECT_GT(live_seen, 20000);
}
#endif

// metaball_field (the CPU's SSE form) gives the scalar sum's field and gradient bit for bit, on
// shapes of 1 to 9 blobs, at points inside and around them.
TEST(Metaballs, TheFieldIsTheScalarSum) {
  const std::vector<Blob> all = twelve_blobs();
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int nonzero = 0;
  for (uint count = 1; count <= 9; ++count) {
    BlobScene s(std::vector<Blob>(all.begin(), all.begin() + count), 0.25f);
    for (int i = 0; i < 2000; ++i) {
      const vec3 p(2.5f * u(rng), 2.3f + 2.0f * u(rng), 2.5f * u(rng));
      vec3 gradient;
      const float f = metaball_field(s.buffers, s.shape, p, gradient);
      float want = 0.0f;
      vec3 want_gradient(0.0f);
      for (uint k = 0; k < count; ++k) {
        const Blob& b = s.blobs[k];
        const vec3 d = p - b.center;
        const float q = 1.0f - dot(d, d) * b.inv_radius2;
        if (q <= 0.0f) continue;
        want += b.weight * q * q * q;
        want_gradient += b.weight * 3.0f * q * q * (-2.0f * b.inv_radius2) * d;
      }
      ASSERT_EQ(f, want) << count << " blobs, point " << i;
      ASSERT_EQ(gradient.x, want_gradient.x);
      ASSERT_EQ(gradient.y, want_gradient.y);
      ASSERT_EQ(gradient.z, want_gradient.z);
      nonzero += f > 0.0f;
    }
  }
  EXPECT_GT(nonzero, 3000);
}

TEST(Metaballs, NormalIsTheFieldGradient) {
  BlobScene s(cluster(), 0.25f);
  Ray ray = make_ray(vec3(0.1f, 8.0f, 0.2f), vec3(0.0f, -1.0f, 0.0f), 0.0f, 1e30f);
  float t;
  ASSERT_TRUE(intersect_metaballs(s.buffers, s.shape, ray, false, t));
  glm::dvec3 p = glm::dvec3(ray.origin) + double(t) * glm::dvec3(ray.dir);
  EXPECT_NEAR(s.field(p), 0.0, 1e-5);  // on the surface
  const double h = 1e-5;
  glm::dvec3 g((s.field(p + glm::dvec3(h, 0, 0)) - s.field(p - glm::dvec3(h, 0, 0))) / (2 * h),
               (s.field(p + glm::dvec3(0, h, 0)) - s.field(p - glm::dvec3(0, h, 0))) / (2 * h),
               (s.field(p + glm::dvec3(0, 0, h)) - s.field(p - glm::dvec3(0, 0, h))) / (2 * h));
  glm::dvec3 want = -glm::normalize(g);  // outward: the field decreases outwards
  // The normal is taken where intersect_scene settles the hit point.
  vec3 hit_point = ray.origin + t * ray.dir;
  vec3 n(0.0f);
  project_onto_surface(s.buffers, s.shape, ray, t, hit_point, n);
  EXPECT_NEAR(n.x, want.x, 1e-3);
  EXPECT_NEAR(n.y, want.y, 1e-3);
  EXPECT_NEAR(n.z, want.z, 1e-3);
  EXPECT_GT(n.y, 0.0f);  // a ray from above meets the top
}

// A single blob is a sphere of radius R sqrt(1 - (T/w)^(1/3)): rays just inside its silhouette
// hit, rays just outside miss, at grazing incidence.
TEST(Metaballs, GrazingRaysAtTheSilhouette) {
  BlobScene s({{vec3(0.0f), 1.0f, 1.0f, 0, 0, 0}}, 0.25f);
  float rs = std::sqrt(1.0f - std::cbrt(0.25f));
  for (float offset : {-1e-3f, -1e-4f}) {
    Ray ray = make_ray(vec3(-3.0f, rs + offset, 0.0f), vec3(1.0f, 0.0f, 0.0f), 0.0f, 1e30f);
    float t;
    EXPECT_TRUE(intersect_metaballs(s.buffers, s.shape, ray, false, t)) << offset;
    EXPECT_NEAR(t, 3.0f - std::sqrt(rs * rs - (rs + offset) * (rs + offset)), 2e-3f);
  }
  for (float offset : {1e-4f, 1e-3f}) {
    Ray ray = make_ray(vec3(-3.0f, rs + offset, 0.0f), vec3(1.0f, 0.0f, 0.0f), 0.0f, 1e30f);
    float t;
    EXPECT_FALSE(intersect_metaballs(s.buffers, s.shape, ray, false, t)) << offset;
  }
}

// Two blobs joined by a thin neck: a ray through the neck, perpendicular to the axis, must not
// step over it (a marcher with a coarse step does).
TEST(Metaballs, ThinNeckIsFound) {
  // Centres 1.9 apart, radius 1: at the midpoint each contributes (1 - 0.9025)^3 ≈ 9.27e-4;
  // a threshold just under their sum leaves a neck of a few thousandths.
  float mid_field = 2.0f * std::pow(1.0f - 0.95f * 0.95f, 3.0f);
  BlobScene s({{vec3(-0.95f, 0.0f, 0.0f), 1.0f, 1.0f, 0, 0, 0},
               {vec3(0.95f, 0.0f, 0.0f), 1.0f, 1.0f, 0, 0, 0}},
              mid_field * 0.98f);
  Ray ray = make_ray(vec3(0.0f, 3.0f, 0.0f), vec3(0.0f, -1.0f, 0.0f), 0.0f, 1e30f);
  float t;
  ASSERT_TRUE(intersect_metaballs(s.buffers, s.shape, ray, false, t));
  double t_ref, peak;
  ASSERT_TRUE(s.march(ray, 1e-5, t_ref, peak));
  EXPECT_NEAR(t, t_ref, 1e-4);
  EXPECT_GT(3.0f - t, 0.0f);
  EXPECT_LT(3.0f - t, 0.05f);  // the neck is thin
}

// A segment of the ray where one blob alone contributes is solved as a sphere, its iso_radius
// (derive_blob). A blob weaker than the threshold has none: alone it makes no surface, beside
// another it still bulges their common one. Rays across both, against the march.
TEST(Metaballs, ABlobWeakerThanTheThresholdOnlyAddsToItsNeighbour) {
  BlobScene s({{vec3(0.0f), 1.0f, 1.0f, 0, 0, 0}, {vec3(1.2f, 0.0f, 0.0f), 1.0f, 0.2f, 0, 0, 0}},
              0.25f);
  EXPECT_EQ(s.blobs[1].iso_radius, 0.0f);
  float q = 1.0f - s.blobs[0].iso_radius * s.blobs[0].iso_radius;  // the strong blob's sphere
  EXPECT_NEAR(q * q * q, 0.25f, 1e-6f);
  int hits = 0;
  for (int i = 0; i <= 40; ++i) {
    float x = -1.0f + 3.2f * float(i) / 40.0f;  // the weak blob alone from x = 1.0 on
    for (float z : {0.0f, 0.3f}) {
      Ray ray = make_ray(vec3(x, 3.0f, z), vec3(0.0f, -1.0f, 0.0f), 0.0f, 1e30f);
      float t;
      bool hit = intersect_metaballs(s.buffers, s.shape, ray, false, t);
      double t_ref, peak;
      bool ref = s.march(ray, 1e-4, t_ref, peak);
      if (hit != ref && std::abs(peak) < 1e-4) continue;  // grazing: either answer
      ASSERT_EQ(hit, ref) << "x " << x << " z " << z;
      if (hit) {
        EXPECT_NEAR(t, t_ref, 1e-4) << "x " << x << " z " << z;
      }
      if (x > 1.05f) {
        EXPECT_FALSE(hit) << "x " << x;
      }
      hits += hit;
    }
  }
  EXPECT_GT(hits, 20);
}

// A shadow ray asks only whether the field crosses the threshold within (tmin, tmax)
// (any_hit: no polish, the middle of the first interval whose ends differ in sign): the same
// answer as the closest hit on random segments, short and long, starting outside and inside,
// with its point inside the segment.
TEST(Metaballs, AnyHitAnswersWhereTheClosestHitDoes) {
  BlobScene s(cluster(), 0.25f);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_real_distribution<float> length(0.05f, 9.0f);
  int hits = 0;
  const int rays = 4000;
  for (int i = 0; i < rays; ++i) {
    vec3 target(u(rng) * 1.8f, 2.3f + u(rng) * 1.6f, u(rng) * 1.8f);
    vec3 origin = vec3(0.0f, 2.3f, 0.0f) + 6.0f * normalize(vec3(u(rng), u(rng), u(rng)));
    if (i % 3 == 0) origin = vec3(u(rng) * 0.7f, 2.3f + u(rng) * 0.7f, u(rng) * 0.7f);
    float tmax = i % 2 == 0 ? 1e30f : length(rng);
    Ray ray = make_ray(origin, normalize(target - origin), 1e-4f, tmax);
    float t_closest;
    float t_any;
    bool closest = intersect_metaballs(s.buffers, s.shape, ray, false, t_closest);
    bool any = intersect_metaballs(s.buffers, s.shape, ray, true, t_any);
    ASSERT_EQ(any, closest) << "ray " << i << " t " << t_closest << " tmax " << tmax;
    if (!any) continue;
    hits++;
    EXPECT_GT(t_any, ray.tmin) << i;
    EXPECT_LT(t_any, ray.tmax) << i;
  }
  EXPECT_GT(hits, rays / 4);
  EXPECT_LT(hits, rays);
}

TEST(Metaballs, RayStartingInsideFindsTheExit) {
  BlobScene s({{vec3(0.0f), 1.0f, 1.0f, 0, 0, 0}}, 0.25f);
  float rs = std::sqrt(1.0f - std::cbrt(0.25f));
  Ray ray = make_ray(vec3(0.0f), vec3(0.0f, 0.0f, 1.0f), 0.0f, 1e30f);
  float t;
  ASSERT_TRUE(intersect_metaballs(s.buffers, s.shape, ray, false, t));
  EXPECT_NEAR(t, rs, 1e-5f);
  // The normal is taken where intersect_scene settles the hit point.
  vec3 hit_point = ray.origin + t * ray.dir;
  vec3 n(0.0f);
  project_onto_surface(s.buffers, s.shape, ray, t, hit_point, n);
  EXPECT_NEAR(n.z, 1.0f, 1e-4f);  // outward normal, along the ray
}

TEST(Metaballs, BernsteinRootFinderFindsTheFirstOfSeveral) {
  // (s - 0.2)(s - 0.5)(s - 0.9): roots 0.2, 0.5, 0.9; the first is wanted.
  Poly6 p = {{-0.09f, 0.73f, -1.6f, 1.0f, 0.0f, 0.0f, 0.0f}};
  EXPECT_NEAR(poly6_first_root(p, false), 0.2f, 1e-5f);
  // A double root (touching zero) at 0.6: (s - 0.6)^2 - nothing below it.
  Poly6 q = {{0.36f, -1.2f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f}};
  EXPECT_NEAR(poly6_first_root(q, false), 0.6f, 1e-3f);
  // No root: s^2 + 0.1.
  Poly6 r = {{0.1f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f}};
  EXPECT_LT(poly6_first_root(r, false), 0.0f);
}
