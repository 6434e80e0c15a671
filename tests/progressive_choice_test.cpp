// Why the progressive passes are probabilistic PPM (Knaus and Zwicker 2011) and not SPPM
// (Hachisuka and Jensen 2009): the two estimators side by side on the same photons, for the
// caustic irradiance at each pixel's visible point on the floor under a glass sphere (a focused
// caustic, seen directly), against a long PPPM run from other seeds. Both use the uniform
// kernel, SPPM's own. SPPM keeps a radius, a photon count and a flux per pixel; PPPM only the
// running mean. The test prints the RMSE of each after 8, 32 and 128 passes (docs/benchmarks.md
// records them) and checks that both converge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "cpu/pipeline.h"
#include "render/progressive.h"
#include "shared/trace.h"
#include "test_scenes.h"

namespace caustics {
namespace {

struct Experiment {
  Scene scene;
  RenderSettings first;
  uvec2 size;
  Experiment() {
    const test_scenes::FocusedCaustic f = test_scenes::focused_caustic();
    scene = f.scene;
    first = f.settings;
    first.gather = GATHER_BRUTE;
    size = uvec2(first.image_width, first.image_height);
  }

  struct Pass {
    std::vector<vec3> points;  // per pixel; NaN where the pixel does not see the floor
    std::vector<Photon> photons;
  };
  // Pass k's visible points (the camera ray moved inside its pixel) and stored photons.
  Pass pass(uint32_t k, uint32_t seed) const {
    RenderSettings s = pass_settings(first, k, DEFAULT_PPM_ALPHA);
    s.seed = hash2_u32(seed, k);
    const FrameParams frame = make_frame_params(scene, s, initial_grid(scene, s));
    const SceneBuffers buffers = cpu::scene_buffers(scene, frame);
    Pass p;
    for (const Photon& photon : cpu::trace_photons(buffers, 2))
      if (photon.flags & PHOTON_VALID) p.photons.push_back(photon);
    for (uint y = 0; y < size.y; ++y) {
      for (uint x = 0; x < size.x; ++x) {
        const Ray ray = camera_ray(frame.camera, uvec2(x, y), size, s.pixel_offset);
        Hit hit;
        const bool floor = intersect_scene(buffers, ray, hit) && hit.shape == 0u;
        p.points.push_back(floor ? hit.position : vec3(NAN));
      }
    }
    return p;
  }
};

// Photons within r of x: their count and summed power (the mean of the three channels).
void within(const std::vector<Photon>& photons, vec3 x, double r, double& count, double& power) {
  count = 0, power = 0;
  for (const Photon& p : photons) {
    const vec3 d = p.position - x;
    if (double(glm::dot(d, d)) < r * r) {
      count += 1;
      power += (double(p.power.x) + p.power.y + p.power.z) / 3.0;
    }
  }
}

// PPPM's running mean of the irradiance per pixel, after each pass in `at`.
std::vector<std::vector<double>> pppm(const Experiment& e, uint32_t passes, uint32_t seed,
                                      const std::vector<uint32_t>& at) {
  const size_t n = size_t(e.size.x) * e.size.y;
  std::vector<double> sum(n, 0.0);
  std::vector<std::vector<double>> out;
  for (uint32_t k = 0; k < passes; ++k) {
    const Experiment::Pass p = e.pass(k, seed);
    const double r = pass_radius(e.first.eps, k, DEFAULT_PPM_ALPHA);
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(p.points[i].x)) continue;
      double count, power;
      within(p.photons, p.points[i], r, count, power);
      sum[i] += power / (PI * r * r);
    }
    for (uint32_t a : at)
      if (a == k + 1) {
        out.push_back(sum);
        for (double& v : out.back()) v /= double(k + 1);
      }
  }
  return out;
}

// SPPM per pixel: radius R, count N and flux tau, updated each pass from the photons within R of
// that pass's visible point; the estimate is tau / (pi R^2 k).
std::vector<std::vector<double>> sppm(const Experiment& e, uint32_t passes, uint32_t seed,
                                      const std::vector<uint32_t>& at) {
  const size_t n = size_t(e.size.x) * e.size.y;
  std::vector<double> radius(n, e.first.eps), count(n, 0.0), flux(n, 0.0);
  std::vector<std::vector<double>> out;
  for (uint32_t k = 0; k < passes; ++k) {
    const Experiment::Pass p = e.pass(k, seed);
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(p.points[i].x)) continue;
      double m, phi;
      within(p.photons, p.points[i], radius[i], m, phi);
      if (m == 0) continue;
      const double next = count[i] + DEFAULT_PPM_ALPHA * m;
      const double shrink = next / (count[i] + m);
      flux[i] = (flux[i] + phi) * shrink;
      radius[i] *= std::sqrt(shrink);
      count[i] = next;
    }
    for (uint32_t a : at)
      if (a == k + 1) {
        std::vector<double> estimate(n, 0.0);
        for (size_t i = 0; i < n; ++i)
          estimate[i] = flux[i] / (PI * radius[i] * radius[i] * double(k + 1));
        out.push_back(estimate);
      }
  }
  return out;
}

double rms(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / double(a.size()));
}

TEST(ProgressiveChoice, PppmAndSppmOnTheSamePhotons) {
  const Experiment e;
  const std::vector<double> reference = pppm(e, 2048, 1000, {2048}).front();
  // Errors relative to the reference's RMS (the caustic is focused: its mean over the image is
  // small beside its peak).
  const double scale = rms(reference, std::vector<double>(reference.size(), 0.0));
  ASSERT_GT(scale, 0.0);
  const std::vector<uint32_t> at = {8, 32, 128};
  const auto a = pppm(e, 128, 1, at), b = sppm(e, 128, 1, at);
  for (size_t i = 0; i < at.size(); ++i)
    std::printf("after %3u passes: RMSE relative to the reference's RMS, PPPM %.4f, SPPM %.4f\n",
                at[i], rms(a[i], reference) / scale, rms(b[i], reference) / scale);
  // Both converge.
  EXPECT_LT(rms(a[2], reference), 0.6 * rms(a[0], reference));
  EXPECT_LT(rms(b[2], reference), 0.6 * rms(b[0], reference));
}

}  // namespace
}  // namespace caustics
