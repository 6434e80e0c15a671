// Progressive passes: a still view that gets better every pass until it is clean (issue 13).
//
// The method is probabilistic progressive photon mapping (Knaus and Zwicker 2011). Pass k is an
// ordinary frame of the four passes with
//   - a new photon set: every photon jittered inside its grid cell by a hash of the pass's seed,
//     so the passes together sample the light's aim rectangle ever more finely (the regular
//     grid's moire fringes average out);
//   - the camera ray moved inside its pixel, along the R2 sequence (the first pass at the
//     centre): the mean of the passes is a box-filtered, anti-aliased image;
//   - a gather radius that shrinks as r_{k+1}^2 = r_k^2 (k + alpha) / (k + 1) (k counted from 1,
//     alpha in (0, 1), 2/3 by default): the bias falls with the radius while each pass's noise
//     (variance ~ 1/r_k^2 ~ k^(1-alpha)) grows more slowly than the passes average it away.
//     The mean of k passes has noise variance ~ k^(-alpha) and squared bias ~ k^(2(alpha-1)):
//     both k^(-2/3) at alpha = 2/3, so its RMS error falls as k^(-1/3).
// The image is the mean of the passes. No per-pixel state: the passes need nothing from each
// other, so a pixel whose ray tree meets several diffuse surfaces (through the glass) gathers at
// each as in a single frame, and every backend and gather runs its passes unchanged. SPPM
// (Hachisuka and Jensen 2009) would keep a radius, a count and a flux per visible point, which a
// ray tree of up to 2^depth diffuse points per pixel and a moving camera make awkward; it
// converges to the same limit, faster per pass on a focused caustic
// (tests/progressive_choice_test.cpp; docs/architecture.md, "Progressive passes").
//
// Front ends (render, bench, the viewer, the tests) drive a Renderer through ProgressiveRender;
// the schedule is in these functions only.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "core/frame.h"
#include "core/image.h"
#include "render/renderer.h"

namespace caustics {

constexpr float DEFAULT_PPM_ALPHA = 2.0f / 3.0f;

// Pass k's gather radius (k = 0 is the first pass): first * sqrt(prod_{i=1..k} (i + alpha)/(i + 1)).
float pass_radius(float first, uint32_t k, float alpha);
// Pass k's camera-ray offset inside its pixel, each coordinate in [-0.5, 0.5): the R2 sequence
// (Roberts 2018), (0, 0) at k = 0.
vec2 pass_pixel_offset(uint32_t k);
// Pass k's settings from the first pass's (`first`): the radius, a seed of its own, photon
// jitter, the pixel offset. Everything else as given.
RenderSettings pass_settings(const RenderSettings& first, uint32_t k, float alpha);
// SettingError where progressive passes cannot run with these settings: alpha outside (0, 1),
// or the bounds grid ("grid"), whose cells of side eps over the whole scene would grow as
// 1/r^3 as the radius shrinks (the hashed grid's memory follows the photons).
void check_progressive(const RenderSettings& first, float alpha);

// The running mean of the passes' images, kept as two sums, the even passes' and the odd
// passes', whose difference estimates the mean's error.
class PassAccumulator {
 public:
  PassAccumulator() = default;
  PassAccumulator(uint32_t width, uint32_t height);
  void add(const Image& pass);  // the next pass, of the accumulator's size
  // The sums as a device kept them: the means of the even passes and of the odd passes, and
  // how many passes there were in all.
  void set_means(const Image& even, const Image& odd, uint32_t passes);
  uint32_t passes() const { return passes_; }
  Image mean() const;
  // The estimated RMS error of mean() over its pixels and channels, relative to the image's mean
  // radiance: from the halves' difference, sqrt(mean |E - O|^2 / (k (1/n_e + 1/n_o))) for k
  // passes, n_e even and n_o odd ones (the error of a mean of k independent passes). It sees
  // the noise, not the bias that the shrinking radius leaves. Negative before two passes.
  double relative_error() const;

 private:
  uint32_t width_ = 0, height_ = 0, passes_ = 0;
  std::vector<double> sums_[2];  // rgb per pixel: even passes, odd passes
};

// When a progressive render stops: after `passes` passes, or once `seconds` have passed since
// its first pass began (0: no time limit), whichever comes first; at least one pass.
struct ProgressiveLimits {
  uint32_t passes = 1;
  double seconds = 0.0;
};

// Drives a renderer pass after pass: each pass's settings into update(), the frame into the
// accumulator: on the renderer's device where it can (Renderer::can_accumulate: the GL
// backend's sums stay on the GPU, and are read back only when the image or its error is asked
// for), else on the host from each frame's image. The renderer must accept
// pass_settings(first, k, alpha) for every k (the photons grid, check_progressive).
class ProgressiveRender {
 public:
  ProgressiveRender(Renderer& renderer, const Scene& scene, const RenderSettings& first,
                    const PipelineOptions& pipeline, float alpha = DEFAULT_PPM_ALPHA);
  // Renders the next pass and adds it; returns its frame (the image moved into the mean).
  const FrameResult& next_pass();
  // Passes until `limits` (calling `progress` after each, where given).
  void run(const ProgressiveLimits& limits, const std::function<void()>& progress = {});

  uint32_t passes() const { return passes_; }
  double seconds() const;  // since the first pass began
  const PassAccumulator& accumulator() const;  // reads the device's sums where they are there
  Image image() const { return accumulator().mean(); }
  float radius() const { return pass_radius(first_.eps, passes(), alpha_); }  // the next pass's
  float last_radius() const { return pass_radius(first_.eps, passes() ? passes() - 1 : 0, alpha_); }
  const FrameResult& last() const { return last_; }  // the last pass's counts and times

 private:
  Renderer& renderer_;
  const Scene& scene_;
  RenderSettings first_;
  PipelineOptions pipeline_;
  float alpha_;
  bool on_device_;
  uint32_t passes_ = 0;
  mutable PassAccumulator accumulator_;
  FrameResult last_;
  std::chrono::steady_clock::time_point start_{};
};

}  // namespace caustics
