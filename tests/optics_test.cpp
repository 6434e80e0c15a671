// Unit tests of the shared optics, kernels, voxel keys and sampling (src/shared/).
#include <gtest/gtest.h>

#include <cmath>

#include "shared/intersect.h"
#include "shared/kernels.h"
#include "shared/optics.h"
#include "shared/sampling.h"
#include "shared/voxel.h"

using namespace caustics;

TEST(Optics, ReflectionKeepsTangentFlipsNormal) {
  vec3 d = normalize(vec3(1.0f, -1.0f, 0.0f));
  vec3 r = reflect_dir(d, vec3(0.0f, 1.0f, 0.0f));
  EXPECT_NEAR(r.x, d.x, 1e-6f);
  EXPECT_NEAR(r.y, -d.y, 1e-6f);
  EXPECT_NEAR(r.z, 0.0f, 1e-6f);
}

TEST(Optics, RefractionObeysSnell) {
  const float n1 = 1.0f, n2 = 1.5f;
  for (float deg = 0.0f; deg < 89.0f; deg += 7.0f) {
    float a = deg * PI / 180.0f;
    vec3 d(std::sin(a), -std::cos(a), 0.0f);
    vec3 t;
    ASSERT_TRUE(refract_dir(d, vec3(0.0f, 1.0f, 0.0f), n1 / n2, t));
    EXPECT_NEAR(length(t), 1.0f, 1e-5f);
    EXPECT_LT(t.y, 0.0f);                          // goes through
    EXPECT_NEAR(n1 * std::sin(a), n2 * t.x, 1e-5f);  // n1 sin(i) = n2 sin(t)
  }
}

TEST(Optics, TotalInternalReflectionBeyondCriticalAngle) {
  const float ior = 1.5f;
  float critical = std::asin(1.0f / ior);
  vec3 t;
  vec3 n(0.0f, -1.0f, 0.0f);  // inside the glass, leaving upwards: normal faces the ray
  float below = critical - 0.01f, above = critical + 0.01f;
  EXPECT_TRUE(refract_dir(vec3(std::sin(below), std::cos(below), 0.0f), n, ior, t));
  EXPECT_FALSE(refract_dir(vec3(std::sin(above), std::cos(above), 0.0f), n, ior, t));
  EXPECT_FLOAT_EQ(fresnel_dielectric(std::cos(above), ior), 1.0f);
  EXPECT_LT(fresnel_dielectric(std::cos(below), ior), 1.0f);
}

TEST(Optics, FresnelKnownValues) {
  // Normal incidence: ((n1 - n2) / (n1 + n2))^2 = 0.04 for glass of 1.5, from either side.
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f / 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-6f);
  // Brewster's angle: the p-polarised part vanishes, so F = rs^2 / 2.
  float brewster = std::atan(1.5f);
  float ci = std::cos(brewster), ct = std::cos(PI / 2 - brewster);
  float rs = (ci - 1.5f * ct) / (ci + 1.5f * ct);
  EXPECT_NEAR(fresnel_dielectric(ci, 1.0f / 1.5f), 0.5f * rs * rs, 1e-5f);
  // Grazing incidence reflects everything.
  EXPECT_NEAR(fresnel_dielectric(0.0f, 1.0f / 1.5f), 1.0f, 1e-6f);
  // Monotonic in the angle from outside.
  float last = 0.0f;
  for (float c = 1.0f; c >= 0.0f; c -= 0.05f) {
    float f = fresnel_dielectric(c, 1.0f / 1.5f);
    EXPECT_GE(f, last - 1e-6f);
    last = f;
  }
}

TEST(Optics, GlassInterfaceSides) {
  vec3 out(0.0f, 1.0f, 0.0f);
  Interface enter = glass_interface(vec3(0.0f, -1.0f, 0.0f), out, out, 1.5f);
  EXPECT_TRUE(enter.entering);
  EXPECT_FLOAT_EQ(enter.eta, 1.0f / 1.5f);
  EXPECT_FLOAT_EQ(enter.normal.y, 1.0f);
  Interface leave = glass_interface(vec3(0.0f, 1.0f, 0.0f), out, out, 1.5f);
  EXPECT_FALSE(leave.entering);
  EXPECT_FLOAT_EQ(leave.eta, 1.5f);
  EXPECT_FLOAT_EQ(leave.normal.y, -1.0f);
}

TEST(Optics, BeerLambert) {
  vec3 t = beer_lambert(vec3(0.0f, 1.0f, 2.0f), 0.5f);
  EXPECT_FLOAT_EQ(t.x, 1.0f);
  EXPECT_NEAR(t.y, std::exp(-0.5f), 1e-6f);
  EXPECT_NEAR(t.z, std::exp(-1.0f), 1e-6f);
}

// Each kernel, normalised, integrates to 1 over its disc (numerical quadrature in r).
TEST(Kernels, IntegrateToOneOverTheDisc) {
  for (uint kernel : {KERNEL_LINEAR, KERNEL_SMOOTHSTEP}) {
    for (float eps : {0.01f, 0.04f, 1.0f}) {
      double sum = 0.0;
      const int steps = 100000;
      for (int i = 0; i < steps; ++i) {
        double r = (i + 0.5) / steps * eps;
        sum += kernel_profile(kernel, float(r), eps) * 2.0 * M_PI * r * (eps / steps);
      }
      EXPECT_NEAR(sum * kernel_normalization(kernel, eps), 1.0, 1e-4) << kernel << " " << eps;
    }
  }
}

TEST(Kernels, ProfilesMatchThePaper) {
  EXPECT_FLOAT_EQ(kernel_profile(KERNEL_LINEAR, 0.0f, 0.04f), 1.0f);
  EXPECT_FLOAT_EQ(kernel_profile(KERNEL_LINEAR, 0.01f, 0.04f), 0.75f);  // 1 - r/eps
  EXPECT_FLOAT_EQ(kernel_profile(KERNEL_LINEAR, 0.04f, 0.04f), 0.0f);
  EXPECT_FLOAT_EQ(kernel_profile(KERNEL_LINEAR, 0.05f, 0.04f), 0.0f);
  // 1 - (3t^2 - 2t^3) at t = 0.5 is 0.5.
  EXPECT_NEAR(kernel_profile(KERNEL_SMOOTHSTEP, 0.02f, 0.04f), 0.5f, 1e-6f);
  EXPECT_NEAR(kernel_profile(KERNEL_SMOOTHSTEP, 0.01f, 0.04f), 1.0f - (3 * 0.0625f - 2 * 0.015625f), 1e-6f);
}

TEST(Intersect, APrismIsItsFiveFacesHalfSpaces) {
  // Base centre (0, 1, 0), half width 1, height 2, half length 1.5: apex at (0, 3, 0).
  const vec4 p0(0.0f, 1.0f, 0.0f, 1.5f), p1(1.0f, 2.0f, 0.0f, 0.0f);
  float t;
  vec3 n;
  // Straight down onto the apex's left of centre: the left slanted face, outward normal up-left.
  ASSERT_TRUE(intersect_prism(p0, p1, make_ray(vec3(-0.5f, 10.0f, 0.0f), vec3(0, -1, 0), 0.0f, 1e30f), t, n));
  EXPECT_NEAR(t, 10.0f - 2.0f, 1e-5f);  // the face is at y = 1 + 2 (1 - 0.5) = 2
  EXPECT_NEAR(n.x, -2.0f / std::sqrt(5.0f), 1e-5f);
  EXPECT_NEAR(n.y, 1.0f / std::sqrt(5.0f), 1e-5f);
  // Up from below: the base.
  ASSERT_TRUE(intersect_prism(p0, p1, make_ray(vec3(0.3f, -1.0f, 0.2f), vec3(0, 1, 0), 0.0f, 1e30f), t, n));
  EXPECT_NEAR(t, 2.0f, 1e-5f);
  EXPECT_EQ(n, vec3(0.0f, -1.0f, 0.0f));
  // Along z into the end cap, and from inside out through the other.
  ASSERT_TRUE(intersect_prism(p0, p1, make_ray(vec3(0.0f, 1.5f, -5.0f), vec3(0, 0, 1), 0.0f, 1e30f), t, n));
  EXPECT_NEAR(t, 3.5f, 1e-5f);
  EXPECT_EQ(n, vec3(0.0f, 0.0f, -1.0f));
  ASSERT_TRUE(intersect_prism(p0, p1, make_ray(vec3(0.0f, 1.5f, 0.0f), vec3(0, 0, 1), 0.0f, 1e30f), t, n));
  EXPECT_NEAR(t, 1.5f, 1e-5f);
  EXPECT_EQ(n, vec3(0.0f, 0.0f, 1.0f));
  // Misses: beside the apex, beyond the caps, parallel to the base below it.
  EXPECT_FALSE(intersect_prism(p0, p1, make_ray(vec3(-0.9f, 10.0f, 0.0f), vec3(0.1f, -0.995f, 0.0f), 0.0f, 1.0f), t, n));
  EXPECT_FALSE(intersect_prism(p0, p1, make_ray(vec3(0.0f, 10.0f, 2.0f), vec3(0, -1, 0), 0.0f, 1e30f), t, n));
  EXPECT_FALSE(intersect_prism(p0, p1, make_ray(vec3(-5.0f, 0.5f, 0.0f), vec3(1, 0, 0), 0.0f, 1e30f), t, n));
}

TEST(Voxel, KeysFollowFormulaFour) {
  vec3 origin(-5.0f, 0.0f, -5.0f);
  const float eps = 0.5f;
  uvec3 dims(20u, 20u, 20u);
  ivec3 v = voxel_coords(vec3(-4.9f, 0.1f, 4.9f), origin, eps);
  EXPECT_EQ(v, ivec3(0, 0, 19));
  v = voxel_coords(vec3(0.26f, 3.7f, -5.0f), origin, eps);
  EXPECT_EQ(v, ivec3(10, 7, 0));
  EXPECT_EQ(photon_voxel_key(vec3(0.26f, 3.7f, -5.0f), PHOTON_VALID, origin, eps, dims, false),
            (10u * 20u + 7u) * 20u + 0u);
  // Outside the grid, or invalid: the sentinel that sorts last.
  EXPECT_EQ(photon_voxel_key(vec3(5.1f, 1.0f, 0.0f), PHOTON_VALID, origin, eps, dims, false),
            VOXEL_KEY_INVALID);
  EXPECT_EQ(photon_voxel_key(vec3(0.0f, -0.01f, 0.0f), PHOTON_VALID, origin, eps, dims, false),
            VOXEL_KEY_INVALID);
  EXPECT_EQ(photon_voxel_key(vec3(0.0f, 1.0f, 0.0f), 0u, origin, eps, dims, false), VOXEL_KEY_INVALID);
  // z varies fastest: neighbours along z have consecutive keys.
  uint a = voxel_index(uvec3(3u, 4u, 5u), dims), b = voxel_index(uvec3(3u, 4u, 6u), dims);
  EXPECT_EQ(b, a + 1u);
}

TEST(Voxel, HashedKeysKeepColumnsConsecutiveAndReachAnyDistance) {
  const vec3 origin(-5.0f, 0.0f, -5.0f);
  const float eps = 0.5f;
  const uint table = 4096u;
  const uvec3 dims(table, 1u, 1u);
  // A photon a thousand units out (an open floor) has a slot like any other.
  for (vec3 p : {vec3(0.26f, 3.7f, -5.0f), vec3(1000.0f, 0.0f, -2000.0f), vec3(-7.0f, -3.0f, 0.0f)}) {
    const uint key = photon_voxel_key(p, PHOTON_VALID, origin, eps, dims, true);
    EXPECT_LT(key, table);
    EXPECT_EQ(key, hashed_voxel_key(hashed_voxel_coords(p, origin, eps), table));
  }
  // The cells (x, y, z..z+2) are three consecutive slots modulo the table, wherever the column
  // starts: the gather's runs.
  uint wrapped = 0;
  for (int x = -40; x < 40; ++x) {
    for (int y = -40; y < 40; ++y) {
      const uint k0 = hashed_voxel_key(ivec3(x, y, 7), table);
      EXPECT_EQ(hashed_voxel_key(ivec3(x, y, 8), table), (k0 + 1u) % table);
      EXPECT_EQ(hashed_voxel_key(ivec3(x, y, 9), table), (k0 + 2u) % table);
      wrapped += k0 + 2u >= table;
    }
  }
  // 6400 columns spread over the table: a few start in its last two slots.
  EXPECT_GT(wrapped, 0u);
  EXPECT_EQ(photon_voxel_key(vec3(0.0f), 0u, origin, eps, dims, true), VOXEL_KEY_INVALID);
}

TEST(Voxel, RunBoundaries) {
  const uint keys[] = {2, 2, 5, 7, 7, 7, VOXEL_KEY_INVALID};
  const uint n = 7;
  bool first[n], last[n];
  for (uint i = 0; i < n; ++i) {
    first[i] = voxel_run_first(i, keys[i], i ? keys[i - 1] : 0u);
    last[i] = voxel_run_last(i, n, keys[i], i + 1 < n ? keys[i + 1] : 0u);
  }
  const bool want_first[] = {true, false, true, true, false, false, false};
  const bool want_last[] = {false, true, true, false, false, true, false};
  for (uint i = 0; i < n; ++i) {
    EXPECT_EQ(first[i], want_first[i]) << i;
    EXPECT_EQ(last[i], want_last[i]) << i;
  }
}

TEST(Sampling, HashIsUniformEnough) {
  int buckets[10] = {};
  for (uint i = 0; i < 100000; ++i) buckets[int(u01(hash_u32(i)) * 10.0f)]++;
  for (int b : buckets) EXPECT_NEAR(b, 10000, 500);
}

TEST(Sampling, SphereMapIsUnitAndEqualArea) {
  // Equal area: z is uniform in [-1, 1], so a regular grid gives the same count per z band.
  int upper = 0;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) {
      vec3 d = sphere_direction((i + 0.5f) / 64, (j + 0.5f) / 64);
      EXPECT_NEAR(length(d), 1.0f, 1e-5f);
      upper += d.z > 0.0f;
    }
  EXPECT_EQ(upper, 64 * 32);
}
