#include "render/progressive.h"

#include <cmath>
#include <utility>

#include "core/error.h"
#include "shared/hash.h"

namespace caustics {

float pass_radius(float first, uint32_t k, float alpha) {
  // prod_{i=1..k} (i + a)/(i + 1) = Gamma(k + 1 + a) / (Gamma(1 + a) Gamma(k + 2)): one
  // evaluation, not k multiplications per pass.
  const double a = double(alpha);
  const double log_r2 = std::lgamma(double(k) + 1.0 + a) - std::lgamma(1.0 + a) -
                        std::lgamma(double(k) + 2.0);
  return float(double(first) * std::exp(0.5 * log_r2));
}

vec2 pass_pixel_offset(uint32_t k) {
  // R2: the plastic number's powers; offsets of k * (1/g, 1/g^2) from the centre, wrapped.
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  double x = std::fmod(0.5 + a1 * k, 1.0), y = std::fmod(0.5 + a2 * k, 1.0);
  return vec2(float(x - 0.5), float(y - 0.5));
}

RenderSettings pass_settings(const RenderSettings& first, uint32_t k, float alpha) {
  RenderSettings s = first;
  s.eps = pass_radius(first.eps, k, alpha);
  s.seed = hash2_u32(first.seed, k);
  s.flags |= FRAME_JITTER;
  s.pixel_offset = pass_pixel_offset(k);
  return s;
}

void check_progressive(const RenderSettings& first, float alpha) {
  if (!(alpha > 0.0f && alpha < 1.0f))
    throw SettingError("alpha", "the radius schedule's alpha must be in (0, 1) (got " +
                                    std::to_string(alpha) + "; 2/3 is the usual choice)");
  if (first.gather == GATHER_VOXEL && first.grid == GRID_BOUNDS)
    throw SettingError("grid",
                       "the bounds grid lays cells of side eps over the whole scene, which grow "
                       "without bound as progressive passes shrink the radius: use the hashed "
                       "grid (the default of passes)");
}

PassAccumulator::PassAccumulator(uint32_t width, uint32_t height)
    : width_(width), height_(height) {
  for (auto& s : sums_) s.assign(size_t(width) * height * 3u, 0.0);
}

void PassAccumulator::add(const Image& pass) {
  CAUSTICS_CHECK(pass.width == width_ && pass.height == height_);
  std::vector<double>& sum = sums_[passes_ & 1u];
  for (size_t i = 0; i < pass.pixels.size(); ++i) {
    sum[3 * i + 0] += double(pass.pixels[i].x);
    sum[3 * i + 1] += double(pass.pixels[i].y);
    sum[3 * i + 2] += double(pass.pixels[i].z);
  }
  ++passes_;
}

void PassAccumulator::set_means(const Image& even, const Image& odd, uint32_t passes) {
  *this = PassAccumulator(even.width, even.height);
  passes_ = passes;
  const double n[2] = {double((passes + 1) / 2), double(passes / 2)};
  const Image* means[2] = {&even, &odd};
  for (int half = 0; half < 2; ++half) {
    if (n[half] == 0) continue;
    CAUSTICS_CHECK(means[half]->width == width_ && means[half]->height == height_);
    for (size_t i = 0; i < means[half]->pixels.size(); ++i)
      for (int c = 0; c < 3; ++c) sums_[half][3 * i + c] = double(means[half]->pixels[i][c]) * n[half];
  }
}

Image PassAccumulator::mean() const {
  Image image(width_, height_);
  if (passes_ == 0) return image;
  const double scale = 1.0 / passes_;
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = vec3(float((sums_[0][3 * i] + sums_[1][3 * i]) * scale),
                           float((sums_[0][3 * i + 1] + sums_[1][3 * i + 1]) * scale),
                           float((sums_[0][3 * i + 2] + sums_[1][3 * i + 2]) * scale));
  }
  return image;
}

double PassAccumulator::relative_error() const {
  if (passes_ < 2) return -1.0;
  const double n_even = (passes_ + 1) / 2, n_odd = passes_ / 2;
  double diff2 = 0.0, total = 0.0;
  for (size_t i = 0; i < sums_[0].size(); ++i) {
    const double d = sums_[0][i] / n_even - sums_[1][i] / n_odd;
    diff2 += d * d;
    total += sums_[0][i] + sums_[1][i];
  }
  const double values = double(sums_[0].size());
  const double mean = total / (passes_ * values);
  if (!(mean > 0.0)) return 0.0;
  const double mse = diff2 / values / (passes_ * (1.0 / n_even + 1.0 / n_odd));
  return std::sqrt(mse) / mean;
}

ProgressiveRender::ProgressiveRender(Renderer& renderer, const Scene& scene,
                                     const RenderSettings& first, const PipelineOptions& pipeline,
                                     float alpha)
    : renderer_(renderer),
      scene_(scene),
      first_(first),
      pipeline_(pipeline),
      alpha_(alpha),
      on_device_(renderer.can_accumulate()),
      accumulator_(first.image_width, first.image_height) {
  check_progressive(first, alpha);
}

const FrameResult& ProgressiveRender::next_pass() {
  if (passes_ == 0) start_ = std::chrono::steady_clock::now();
  const uint32_t k = passes_;
  renderer_.update(scene_, pass_settings(first_, k, alpha_), pipeline_);
  last_ = renderer_.render_frame(!on_device_);
  if (on_device_) {
    renderer_.accumulate(k & 1u, k < 2 ? 0.0f : 1.0f);  // passes 0 and 1 start their sums
  } else {
    accumulator_.add(last_.image);
    last_.image = Image();
  }
  ++passes_;
  return last_;
}

const PassAccumulator& ProgressiveRender::accumulator() const {
  if (on_device_ && accumulator_.passes() != passes_) {
    const Image even = renderer_.read_mean(0);
    const Image odd = passes_ > 1 ? renderer_.read_mean(1) : even;
    accumulator_.set_means(even, odd, passes_);
  }
  return accumulator_;
}

void ProgressiveRender::run(const ProgressiveLimits& limits,
                            const std::function<void()>& progress) {
  do {
    next_pass();
    if (progress) progress();
  } while (passes() < limits.passes && (limits.seconds <= 0.0 || seconds() < limits.seconds));
}

double ProgressiveRender::seconds() const {
  if (passes_ == 0) return 0.0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace caustics
