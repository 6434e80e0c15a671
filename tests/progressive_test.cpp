// Progressive passes (render/progressive.h): the schedule's numbers, the accumulator's mean and
// error estimate on images of known noise, and the CPU reference's convergence on a focused
// caustic: the error against a long run falls at the rate the theory gives, the image changes
// less and less per pass, and brightness does not depend on the photon count or the radius.
// (renderer_test.cpp checks that the GL backend's passes are the CPU reference's.)
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "render/progressive.h"
#include "test_scenes.h"

namespace caustics {
namespace {

TEST(ProgressiveSchedule, TheRadiusShrinksByTheProbabilisticRule) {
  const float alpha = 2.0f / 3.0f;
  EXPECT_EQ(pass_radius(0.1f, 0, alpha), 0.1f);
  for (uint32_t k = 1; k < 50; ++k) {
    const double a = pass_radius(1.0f, k - 1, alpha), b = pass_radius(1.0f, k, alpha);
    EXPECT_NEAR(b * b / (a * a), (k + alpha) / (k + 1.0), 1e-6) << k;
  }
  // r_k^2 ~ k^(alpha - 1): r^2 k^(1 - alpha) settles to a constant.
  auto settled = [&](uint32_t k) {
    const double r = pass_radius(1.0f, k, alpha);
    return r * r * std::pow(double(k), 1.0 - alpha);
  };
  EXPECT_NEAR(settled(4000) / settled(1000), 1.0, 2e-3);
}

TEST(ProgressiveSchedule, PixelOffsetsStartAtTheCentreAndCoverThePixelEvenly) {
  EXPECT_EQ(pass_pixel_offset(0), vec2(0.0f));
  int cells[4][4] = {};
  for (uint32_t k = 0; k < 4096; ++k) {
    const vec2 o = pass_pixel_offset(k);
    ASSERT_GE(o.x, -0.5f);
    ASSERT_LT(o.x, 0.5f);
    ASSERT_GE(o.y, -0.5f);
    ASSERT_LT(o.y, 0.5f);
    ++cells[int((o.x + 0.5f) * 4.0f)][int((o.y + 0.5f) * 4.0f)];
  }
  // A low-discrepancy sequence: each sixteenth of the pixel within a few of its 256.
  for (auto& row : cells)
    for (int n : row) EXPECT_NEAR(n, 256, 8);
}

TEST(ProgressiveSchedule, EachPassHasItsOwnPhotonsRadiusAndOffset) {
  RenderSettings first;
  first.eps = 0.2f;
  first.seed = 7;
  const RenderSettings a = pass_settings(first, 0, 0.5f), b = pass_settings(first, 1, 0.5f);
  EXPECT_NE(a.flags & FRAME_JITTER, 0u);
  EXPECT_NE(a.seed, b.seed);
  EXPECT_EQ(a.eps, 0.2f);
  EXPECT_FLOAT_EQ(b.eps, 0.2f * std::sqrt(0.75f));
  EXPECT_EQ(b.pixel_offset, pass_pixel_offset(1));
  EXPECT_EQ(b.image_width, first.image_width);
}

TEST(ProgressiveSchedule, RefusesTheBoundsGridAndAnAlphaOutsideTheUnitInterval) {
  RenderSettings s;
  auto setting = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const SettingError& e) {
      return e.setting();
    }
    return "";
  };
  EXPECT_EQ(setting([&] { check_progressive(s, 0.7f); }), "");
  EXPECT_EQ(setting([&] { check_progressive(s, 1.0f); }), "alpha");
  EXPECT_EQ(setting([&] { check_progressive(s, 0.0f); }), "alpha");
  s.grid = GRID_BOUNDS;
  EXPECT_EQ(setting([&] { check_progressive(s, 0.7f); }), "grid");
  s.gather = GATHER_BRUTE;  // no grid to outgrow
  EXPECT_EQ(setting([&] { check_progressive(s, 0.7f); }), "");
}

TEST(PassAccumulator, TheMeanAndItsErrorOnImagesOfKnownNoise) {
  // Passes of value 2 + noise of sigma 0.2: the mean's error is 0.2 / sqrt(k), 1/(10 sqrt(k)) of
  // the mean.
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.2f);
  PassAccumulator acc(64, 64);
  EXPECT_LT(acc.relative_error(), 0.0);
  for (uint32_t k = 1; k <= 25; ++k) {
    Image pass(64, 64);
    for (vec3& p : pass.pixels) p = vec3(2.0f) + vec3(noise(rng), noise(rng), noise(rng));
    acc.add(pass);
    if (k == 9 || k == 25) {
      EXPECT_NEAR(acc.relative_error(), 0.1 / std::sqrt(double(k)), 0.1 * 0.1 / std::sqrt(k))
          << k;
    }
  }
  EXPECT_EQ(acc.passes(), 25u);
  double sum = 0.0;
  const Image mean = acc.mean();
  for (const vec3& p : mean.pixels) sum += p.x + p.y + p.z;
  EXPECT_NEAR(sum / (3.0 * mean.pixels.size()), 2.0, 0.01);
}

// The focused caustic of a glass sphere over a floor, small: a pass takes a few milliseconds.
struct SphereCaustic : test_scenes::FocusedCaustic {
  std::unique_ptr<Device> device;
  SphereCaustic() : FocusedCaustic(test_scenes::focused_caustic()) {
    DeviceOptions options;
    options.backend = Backend::cpu;
    options.threads = 2;
    device = open_device(options);
  }
  // The mean of `passes` passes from `seed`, and the images after each pass where `each`.
  Image run(uint32_t passes, uint32_t seed, std::vector<Image>* each = nullptr,
            uint gather = GATHER_VOXEL) {
    RenderSettings s = settings;
    s.seed = seed;
    s.gather = gather;
    auto renderer = device->make_renderer(scene, s, {});
    ProgressiveRender p(*renderer, scene, s, {});
    for (uint32_t k = 0; k < passes; ++k) {
      p.next_pass();
      if (each) each->push_back(p.image());
    }
    return p.image();
  }
};


TEST(ProgressiveConvergence, TheErrorFallsAsTheTheoryPredicts) {
  // The caustic term (each image less the same passes without the gather, which takes away the
  // direct light and its edges' anti-aliasing) against a run of 2048 passes from another seed:
  // RMSE(k) ~ k^(-1/3) for alpha = 2/3 (noise and bias both ~ k^(-2/3) in the square). Fitted
  // over k = 8..128, with room for the reference's own error and for a focused caustic's peak,
  // whose bias falls more slowly than a smooth density's.
  SphereCaustic c;
  auto caustic = [&](uint32_t passes, uint32_t seed, std::vector<Image>* each) {
    std::vector<Image> with, without;
    Image image = c.run(passes, seed, &with);
    const Image direct = c.run(passes, seed, &without, GATHER_NONE);
    for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] -= direct.pixels[i];
    if (each) {
      for (size_t k = 0; k < with.size(); ++k) {
        for (size_t i = 0; i < image.pixels.size(); ++i) with[k].pixels[i] -= without[k].pixels[i];
      }
      *each = std::move(with);
    }
    return image;
  };
  const Image reference = caustic(2048, 1000, nullptr);
  std::vector<Image> each;
  caustic(128, 1, &each);
  std::vector<double> logk, loge;
  for (uint32_t k : {8u, 16u, 32u, 64u, 128u}) {
    logk.push_back(std::log(double(k)));
    loge.push_back(std::log(rms_difference(each[k - 1], reference)));
  }
  double mk = 0, me = 0;
  for (size_t i = 0; i < logk.size(); ++i) mk += logk[i] / logk.size(), me += loge[i] / loge.size();
  double num = 0, den = 0;
  for (size_t i = 0; i < logk.size(); ++i)
    num += (logk[i] - mk) * (loge[i] - me), den += (logk[i] - mk) * (logk[i] - mk);
  const double slope = num / den;
  EXPECT_GT(slope, -0.55) << "faster than the theory allows: is the reference the same run?";
  EXPECT_LT(slope, -0.22) << "RMSE(8) " << std::exp(loge[0]) << " RMSE(128) " << std::exp(loge[4]);
  EXPECT_LT(std::exp(loge[4]), 0.55 * std::exp(loge[0]));  // 16^(-1/3) = 0.40
  EXPECT_GT(mean_radiance(reference), 0.0);
}

TEST(ProgressiveConvergence, TheImageChangesLessAndLessPerPass) {
  // The running mean's change per pass, averaged over windows of eight passes so that one noisy
  // pass cannot decide: it falls about as 1/k.
  SphereCaustic c;
  std::vector<Image> each;
  c.run(72, 3, &each);
  auto window = [&](uint32_t from) {
    double sum = 0.0;
    for (uint32_t k = from; k < from + 8; ++k) sum += rms_difference(each[k], each[k - 1]);
    return sum / 8.0;
  };
  const double early = window(1), late = window(64);
  EXPECT_GT(early, 4.0 * late) << early << " vs " << late;
}

TEST(ProgressiveConvergence, BrightnessDoesNotDependOnThePhotonsOrTheRadius) {
  // The same 16 passes with twice the photons a side, and with half the first radius: the mean
  // radiance (the caustic's energy on the floor, and the direct light) stays within 2%.
  SphereCaustic c;
  const double base = mean_radiance(c.run(16, 4));
  SphereCaustic more;
  set_photon_grid(more.scene, 48, 48);
  EXPECT_NEAR(mean_radiance(more.run(16, 4)) / base, 1.0, 0.02);
  SphereCaustic narrow;
  narrow.settings.eps = 0.125f;
  EXPECT_NEAR(mean_radiance(narrow.run(16, 4)) / base, 1.0, 0.02);
}

}  // namespace
}  // namespace caustics
