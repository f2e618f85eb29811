// Batch statistics against values computed by hand, and render_to_error's stopping rule on a
// synthetic renderer whose noise is known.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/particles/convergence.h"

namespace pbvr::core {
namespace {

Image filled(int w, int h, float r, float g, float b) {
  Image image = Image::make(w, h, true);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) image.set_pixel(i, j, {r, g, b, 1.0f});
  }
  return image;
}

// Batches 0.2, 0.4, 0.6 in every channel: mean 0.4, unbiased variance 0.04, so the mean's RMSE
// estimate is sqrt(0.04 / 3).
TEST(BatchStatistics, MeanAndEstimateByHand) {
  BatchStatistics s;
  EXPECT_TRUE(std::isinf(s.estimated_rmse()));
  for (const float v : {0.2f, 0.4f, 0.6f}) ASSERT_TRUE(s.add(filled(3, 2, v, v, v)).ok());
  const Image m = s.mean();
  EXPECT_NEAR(m.pixel(2, 1).g, 0.4f, 1e-7);
  EXPECT_NEAR(m.pixel(2, 1).a, 1.0f, 1e-7);
  EXPECT_NEAR(s.estimated_rmse(), std::sqrt(0.04 / 3.0), 1e-7);
  EXPECT_FALSE(s.add(filled(2, 2, 0, 0, 0)).ok());
}

// A renderer whose repetitions are Gaussian with sigma 0.1 per channel around 0.5: the estimate
// follows sigma / sqrt(R), stops at the first batch count that reaches the target, and the
// mean's true error (against 0.5) is close to the estimate.
TEST(RenderToError, StopsWhereTheNoiseReachesTheTarget) {
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.1f);
  int calls = 0;
  auto render = [&](int first, int count) -> Result<Image> {
    EXPECT_EQ(first, 4 * calls++);
    Image image = Image::make(32, 32, false);
    for (std::size_t k = 0; k < image.rgba.size(); ++k) {
      float sum = 0.0f;
      for (int r = 0; r < count; ++r) sum += 0.5f + noise(rng);
      image.rgba[k] = sum / static_cast<float>(count);
    }
    return image;
  };
  ErrorTarget target;
  target.rmse = 0.01;  // sigma / sqrt(R) = 0.01 at R = 100
  const auto out = render_to_error(render, target);
  ASSERT_TRUE(out.ok()) << out.status().message;
  EXPECT_TRUE(out->reached);
  EXPECT_GE(out->repetitions, 96);
  EXPECT_LE(out->repetitions, 108);
  double sum = 0.0;
  for (std::size_t k = 0; k < out->image.rgba.size(); ++k) {
    if (k % 4 != 3) sum += std::pow(out->image.rgba[k] - 0.5, 2);
  }
  const double true_rmse = std::sqrt(sum / (3.0 * 32 * 32));
  EXPECT_NEAR(out->estimated_rmse / true_rmse, 1.0, 0.1);
  target.max_repetitions = 16;
  calls = 0;
  EXPECT_FALSE(render_to_error(render, target)->reached);
  target.rmse = 0.0;
  EXPECT_EQ(render_to_error(render, target).status().code, Code::invalid_argument);
}

// A biased renderer: repetitions Gaussian (sigma 0.1) around 0.5, except a band of 8 of 64 rows
// whose mean is off by `offset` (an edge the particles blur), against an exact image of 0.5.
// The probe's 1024 pixels, drawn by batch variance, estimate the bias; a bias within the target
// is reached with an estimate close to the true error, a larger one stops early as bias_limited.
struct Biased {
  std::mt19937 rng{11};
  std::normal_distribution<float> noise{0.0f, 0.1f};
  float offset = 0.0f;
  Result<Image> operator()(int, int count) {
    Image image = Image::make(64, 64, false);
    for (int j = 0; j < 64; ++j) {
      for (int i = 0; i < 64; ++i) {
        for (int c = 0; c < 3; ++c) {
          float sum = 0.0f;
          for (int r = 0; r < count; ++r) sum += 0.5f + noise(rng);
          image.rgba[image.index(i, j) * 4 + c] = sum / static_cast<float>(count) + (j >= 28 && j < 36 ? offset : 0.0f);
        }
      }
    }
    return image;
  }
};

double true_rmse(const Image& image) {
  double sum = 0.0;
  for (std::size_t k = 0; k < image.rgba.size(); ++k) {
    if (k % 4 != 3) sum += std::pow(image.rgba[k] - 0.5, 2);
  }
  return std::sqrt(sum / (3.0 * 64 * 64));
}

TEST(RenderToError, TheProbeSeesTheBias) {
  for (const float offset : {0.02f, 0.06f}) {
    Biased render;
    render.offset = offset;
    ExactProbe probe;
    ErrorTarget target;
    target.rmse = 0.015;  // the bias alone: offset sqrt(8 / 64) = 0.0071 and 0.021
    target.probe = &probe;
    int fills = 0;
    target.fill_probe = [&](const BatchStatistics& stats, ExactProbe& p) {
      ++fills;
      p = stats.choose_probe_pixels(1024, 3);
      EXPECT_EQ(p.pixels.size(), 1024u);
      p.values.assign(p.pixels.size(), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
      return Status::success();
    };
    const auto out = render_to_error(std::ref(render), target);
    ASSERT_TRUE(out.ok()) << out.status().message;
    EXPECT_EQ(fills, 1);
    const double bias = offset * std::sqrt(8.0 / 64.0);
    EXPECT_NEAR(out->bias_rmse, bias, 0.2 * bias) << offset;
    if (offset < 0.05f) {
      EXPECT_TRUE(out->reached) << offset;
      EXPECT_NEAR(out->estimated_rmse / true_rmse(out->image), 1.0, 0.15) << offset;
      EXPECT_LE(true_rmse(out->image), 1.1 * target.rmse) << offset;
    } else {
      EXPECT_FALSE(out->reached) << offset;
      EXPECT_TRUE(out->bias_limited) << offset;
      EXPECT_EQ(out->repetitions, 16) << offset;  // gave up after the first min_batches
    }
  }
}

// A bias beyond the target (0.021 against 0.015): the last method stops as soon as that is sure;
// the best effort renders on until the noise is under half the bias, and no further.
TEST(RenderToError, BestEffortStopsWhereRepetitionsStopPaying) {
  for (const auto stop : {ErrorTarget::Stop::out_of_reach, ErrorTarget::Stop::diminishing}) {
    Biased render;
    render.offset = 0.06f;
    ExactProbe probe;
    ErrorTarget target;
    target.rmse = 0.015;
    target.max_repetitions = 1024;
    target.probe = &probe;
    target.stop = stop;
    target.fill_probe = [](const BatchStatistics& stats, ExactProbe& p) {
      p = stats.choose_probe_pixels(1024, 3);
      p.values.assign(p.pixels.size(), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
      return Status::success();
    };
    const auto out = render_to_error(std::ref(render), target);
    ASSERT_TRUE(out.ok()) << out.status().message;
    EXPECT_FALSE(out->reached);
    EXPECT_TRUE(out->bias_limited);
    const double bias = 0.06 * std::sqrt(8.0 / 64.0);
    EXPECT_NEAR(out->rmse_at_cap, std::sqrt(bias * bias + 0.01 / 1024.0), 0.1 * bias);
    if (stop == ErrorTarget::Stop::out_of_reach) {
      EXPECT_EQ(out->repetitions, 16);
    } else {
      // The noise 0.1 / sqrt(R) falls under half the bias (0.0106) from R = 89 on.
      EXPECT_GE(out->repetitions, 72);
      EXPECT_LE(out->repetitions, 128);
      EXPECT_LT(out->noise_rmse, 0.5 * out->bias_rmse);
      EXPECT_NEAR(true_rmse(out->image), std::sqrt(bias * bias + 0.01 / out->repetitions), 0.1 * bias);
    }
  }
}

// The probe estimator is unbiased however the pixels are drawn: on a fixed image with errors in
// a few pixels, the mean over seeds of the probe's MSE is the image's MSE, and that of its noise
// part the image's noise.
TEST(BatchStatistics, ProbeErrorIsTheImagesMse) {
  Image a = Image::make(32, 32, false), b = Image::make(32, 32, false);
  for (int i = 0; i < 32; ++i) {
    b.set_pixel(i, 16, {0.8f, 0.8f, 0.8f, 1.0f});  // one row varies between the batches
    a.set_pixel(i, 16, {0.2f, 0.2f, 0.2f, 1.0f});
  }
  BatchStatistics s;
  ASSERT_TRUE(s.add(a).ok());
  ASSERT_TRUE(s.add(b).ok());
  // Exact zero everywhere: the mean's MSE is 0.5^2 on row 16, 0 elsewhere.
  const double mse = 0.25 / 32.0;
  double sum = 0.0, noise = 0.0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    ExactProbe p = s.choose_probe_pixels(64, static_cast<std::uint32_t>(seed));
    p.values.assign(p.pixels.size(), glm::vec4(0.0f));
    const auto e = s.probe_error(p);
    ASSERT_TRUE(e.ok());
    sum += e->mse;
    noise += e->noise_mse;
  }
  EXPECT_NEAR(sum / seeds, mse, 0.05 * mse);
  EXPECT_NEAR(noise / seeds, 0.09 / 32.0, 0.05 * 0.09 / 32.0);  // variance 0.18 of 2 batches: 0.09 for their mean, on row 16
  ExactProbe wrong = s.choose_probe_pixels(4, 1);
  EXPECT_FALSE(s.probe_error(wrong).ok());  // no values
}

}  // namespace
}  // namespace pbvr::core
