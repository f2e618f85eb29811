// Rendering to a requested error (pbvr render --auto): the repetitions of a particle image are
// independent, so batches of them are independent images whose mean is the image of all the
// repetitions, and the spread of the batch means estimates the noise of that mean. Noise is not
// the whole error: a method's bias (node particles' floor, docs/method.md §3.4; cell particles'
// blur by their radius, §4.1) does not fall with the repetitions. An ExactProbe, the exact integral
// at a random subset of pixels, measures the whole error there: its mean square minus the noise
// at those pixels estimates the bias. Memory: two images of sums, whatever the repetition count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec4.hpp>

#include "core/image/image.h"
#include "core/status.h"

namespace pbvr::core {

// The exact integral at k pixels drawn at random (with replacement) with probabilities q_p: the
// mean of w_p e_p^2, w_p = 1 / (N q_p), is an unbiased estimate of the image's mean square error
// e^2 over its N pixels, whatever q is. choose_probe_pixels draws half of the probability
// uniformly and half in proportion to the pixels' batch variance, where the errors gather (edges,
// half-covered pixels), so a few thousand rays measure the error to a few per cent.
struct ExactProbe {
  std::vector<std::int64_t> pixels;  // j * width + i
  std::vector<double> weights;       // w_p
  std::vector<glm::vec4> values;     // RGBA there (RGB compared)
};

// An image's error at a probe's pixels, over RGB.
struct ProbeError {
  double mse = 0.0;                 // mean square of (image - exact)
  double mse_standard_error = 0.0;  // of that mean, from the spread of the pixels' squares
  double noise_mse = 0.0;           // the part of mse the batch spread explains (noise)
  // The bias's share: mse - noise_mse, at least 0.
  double bias_mse() const { return mse > noise_mse ? mse - noise_mse : 0.0; }
};

// Running sums of equally sized batch images (linear RGB).
class BatchStatistics {
 public:
  Status add(const Image& batch);
  int batches() const { return batches_; }
  // The mean of the batches: the image of all their repetitions. Depth: the nearest of any batch.
  Image mean() const;
  // Estimated RMSE of mean() against its expectation over RGB, as compare_rgb measures:
  // sqrt(mean over pixels and channels of s^2 / n), s^2 the unbiased variance of the n batch
  // values. Infinity with fewer than 2 batches.
  double estimated_rmse() const;
  // mean() against the probe's exact values, with the noise of mean() at those pixels.
  Result<ProbeError> probe_error(const ExactProbe& probe) const;
  // `count` pixels drawn as ExactProbe says (values left empty), the same for a seed; needs 2 batches.
  ExactProbe choose_probe_pixels(int count, std::uint32_t seed) const;

 private:
  // The unbiased variance of the batch values of value `at` (0 with fewer than 2 batches).
  double variance(std::size_t at) const;

  int batches_ = 0, width_ = 0, height_ = 0;
  std::vector<double> sum_, sum_squares_;  // RGBA
  std::vector<float> depth_;
};

struct ErrorTarget {
  double rmse = 0.01;          // stop once the estimate is at or below it
  int batch_repetitions = 4;   // repetitions per batch
  int min_batches = 4;         // before the estimate is trusted (its relative spread ~ 1/sqrt(2 (n - 1) pixels))
  int max_repetitions = 4096;  // stop here even if the target is not reached
  // Called after the second batch when `probe` has no pixels: fills its pixels (choose_probe_pixels)
  // and exact values. With a probe the estimate is the noise plus the probe's bias, and `stop`
  // says when the loop ends short of the target (bias_limited says whether the bias takes it):
  // - give_way: once the bias alone, less two standard errors, takes more than kBiasShare of the
  //   target's square, or the bias plus the noise left at max_repetitions would exceed it (more
  //   repetitions cannot buy that back; another method may);
  // - out_of_reach (the last method): only when the bias's lower bound plus that noise exceeds it;
  // - diminishing (the best image a method can give): only at max_repetitions, or once the noise
  //   is under half the bias's lower bound (more repetitions would lower the error by under 12 %).
  enum class Stop { give_way, out_of_reach, diminishing };
  ExactProbe* probe = nullptr;
  std::function<Status(const BatchStatistics&, ExactProbe&)> fill_probe;
  Stop stop = Stop::give_way;
};
inline constexpr double kBiasShare = 0.5;

struct ErrorOutcome {
  Image image;
  int repetitions = 0;
  double estimated_rmse = 0.0;
  // The error expected at max_repetitions, the noise falling as 1/sqrt(R): what this method could
  // still reach (the estimate where it was reached).
  double rmse_at_cap = 0.0;
  bool reached = false;
  bool bias_limited = false;      // stopped because the bias alone exceeds the target's share
  double noise_rmse = 0.0;        // the estimate's parts: the batch spread over the image ...
  double bias_rmse = 0.0;         // ... and the probe's bias (0 without a probe)
  std::vector<double> estimates;  // after each batch from the second on
};

// What pbvr render --auto renders with, from the sweep (docs/accuracy.md): node
// particles (dual density) at L = 1 when the target RMSE is at least kNodeAutoRmse, above their
// bias floor (~43 dB) on the benchmark scenes; below it cell particles (uniform), at L = 2, where
// they reach a given error sooner than at L = 1 (up to 25 % lower error at equal time: their
// count pass is a fixed cost per image, and the same particles cover finer samples less noisily).
inline constexpr double kNodeAutoRmse = 0.01;
struct AutoChoice {
  bool cell = false;
  int subpixel_level = 1;
};
AutoChoice auto_choice(double target_rmse);
// The L of that choice for a mode (for --auto with the mode given).
int auto_subpixel_level(bool cell);

// Calls render(first_repetition, count) for batches of target.batch_repetitions until the
// estimated RMSE reaches target.rmse (after at least min_batches), the probe shows the bias
// limits it, or max_repetitions are done.
Result<ErrorOutcome> render_to_error(const std::function<Result<Image>(int first_repetition, int count)>& render,
                                     const ErrorTarget& target);

}  // namespace pbvr::core
