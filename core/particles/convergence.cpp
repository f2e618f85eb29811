#include "core/particles/convergence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/method.h"

namespace pbvr::core {

Status BatchStatistics::add(const Image& batch) {
  if (batches_ == 0) {
    width_ = batch.width;
    height_ = batch.height;
    sum_.assign(batch.rgba.size(), 0.0);
    sum_squares_.assign(batch.rgba.size(), 0.0);
    depth_ = batch.depth;
  } else if (batch.width != width_ || batch.height != height_ || batch.rgba.size() != sum_.size()) {
    return error(Code::invalid_argument, cat("batch image ", batch.width, "x", batch.height, " differs from the first, ", width_, "x", height_));
  }
  for (std::size_t k = 0; k < batch.rgba.size(); ++k) {
    const double v = batch.rgba[k];
    sum_[k] += v;
    sum_squares_[k] += v * v;
  }
  for (std::size_t k = 0; k < std::min(depth_.size(), batch.depth.size()); ++k) depth_[k] = std::min(depth_[k], batch.depth[k]);
  ++batches_;
  return Status::success();
}

Image BatchStatistics::mean() const {
  Image image = Image::make(width_, height_, !depth_.empty());
  for (std::size_t k = 0; k < sum_.size(); ++k) image.rgba[k] = static_cast<float>(sum_[k] / batches_);
  if (!depth_.empty()) image.depth = depth_;
  return image;
}

double BatchStatistics::variance(std::size_t at) const {
  if (batches_ < 2) return 0.0;
  const double n = batches_;
  const double mean = sum_[at] / n;
  return std::max(0.0, (sum_squares_[at] - n * mean * mean) / (n - 1.0));
}

double BatchStatistics::estimated_rmse() const {
  if (batches_ < 2) return std::numeric_limits<double>::infinity();
  const double n = batches_;
  double total = 0.0;
  std::size_t values = 0;
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    if (k % 4 == 3) continue;  // alpha is not compared
    total += variance(k) / n;
    ++values;
  }
  return values == 0 ? 0.0 : std::sqrt(total / static_cast<double>(values));
}

ExactProbe BatchStatistics::choose_probe_pixels(int count, std::uint32_t seed) const {
  ExactProbe probe;
  const std::size_t pixels = static_cast<std::size_t>(width_) * height_;
  if (pixels == 0 || count <= 0) return probe;
  // q_p = 1/2 (1 / N) + 1/2 (v_p / sum v), v_p the RGB mean of the batch variance.
  std::vector<double> cumulative(pixels);
  double variance_sum = 0.0;
  for (std::size_t p = 0; p < pixels; ++p) {
    double v = 0.0;
    for (int c = 0; c < 3; ++c) v += variance(p * 4 + c);
    variance_sum += v;
    cumulative[p] = v;
  }
  const double uniform_share = variance_sum > 0.0 ? 0.5 : 1.0;
  double running = 0.0;
  std::vector<double> q(pixels);
  for (std::size_t p = 0; p < pixels; ++p) {
    q[p] = uniform_share / static_cast<double>(pixels) + (variance_sum > 0.0 ? 0.5 * cumulative[p] / variance_sum : 0.0);
    running += q[p];
    cumulative[p] = running;
  }
  for (int k = 0; k < count; ++k) {
    const double u = method::f64::uniform_open(method::f64::random_draw(seed, static_cast<std::uint32_t>(k))) * running;
    const auto at = std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin()),
                                          pixels - 1);
    probe.pixels.push_back(static_cast<std::int64_t>(at));
    probe.weights.push_back(running / (static_cast<double>(pixels) * q[at]));
  }
  return probe;
}

Result<ProbeError> BatchStatistics::probe_error(const ExactProbe& probe) const {
  if (probe.values.size() != probe.pixels.size() || probe.weights.size() != probe.pixels.size()) {
    return error(Code::invalid_argument, "the probe's pixels, weights and values differ in number");
  }
  if (batches_ < 1) return error(Code::invalid_argument, "no batch to compare with the probe");
  const std::int64_t total = static_cast<std::int64_t>(width_) * height_;
  const double n = batches_;
  double sum = 0.0, sum_squares = 0.0, noise = 0.0;
  for (std::size_t k = 0; k < probe.pixels.size(); ++k) {
    const std::int64_t p = probe.pixels[k];
    if (p < 0 || p >= total) return error(Code::invalid_argument, cat("probe pixel ", p, " is outside the ", width_, "x", height_, " image"));
    double square = 0.0;
    const double w = probe.weights[k];
    for (int c = 0; c < 3; ++c) {
      const std::size_t at = static_cast<std::size_t>(p) * 4 + c;
      const double d = sum_[at] / n - probe.values[k][c];
      square += w * d * d / 3.0;
      noise += w * variance(at) / n / 3.0;
    }
    sum += square;
    sum_squares += square * square;
  }
  ProbeError e;
  const double k = static_cast<double>(probe.pixels.size());
  if (k == 0) return e;
  e.mse = sum / k;
  e.noise_mse = noise / k;
  e.mse_standard_error = k > 1 ? std::sqrt(std::max(0.0, (sum_squares / k - e.mse * e.mse) / (k - 1.0))) : e.mse;
  return e;
}

int auto_subpixel_level(bool cell) { return cell ? 2 : 1; }

AutoChoice auto_choice(double target_rmse) {
  const bool cell = target_rmse < kNodeAutoRmse;
  return {cell, auto_subpixel_level(cell)};
}

Result<ErrorOutcome> render_to_error(const std::function<Result<Image>(int, int)>& render, const ErrorTarget& target) {
  if (!(target.rmse > 0.0)) return error(Code::invalid_argument, cat("the requested error must be positive, got ", target.rmse));
  if (target.batch_repetitions < 1 || target.min_batches < 2 || target.max_repetitions < target.batch_repetitions * target.min_batches) {
    return error(Code::invalid_argument, cat("error target: batch of ", target.batch_repetitions, ", at least ", target.min_batches,
                                             " batches, at most ", target.max_repetitions, " repetitions do not fit together"));
  }
  BatchStatistics stats;
  ErrorOutcome out;
  while (out.repetitions + target.batch_repetitions <= target.max_repetitions) {
    PBVR_ASSIGN_OR_RETURN(const Image batch, render(out.repetitions, target.batch_repetitions));
    PBVR_TRY(stats.add(batch));
    out.repetitions += target.batch_repetitions;
    if (stats.batches() < 2) continue;
    const double noise = stats.estimated_rmse();
    double bias = 0.0, bias_low = 0.0;  // mean squares
    if (target.probe != nullptr) {
      if (target.probe->pixels.empty() && target.fill_probe) PBVR_TRY(target.fill_probe(stats, *target.probe));
      PBVR_ASSIGN_OR_RETURN(const ProbeError e, stats.probe_error(*target.probe));
      bias = e.bias_mse();
      bias_low = bias - 2.0 * e.mse_standard_error;
    }
    out.noise_rmse = noise;
    out.bias_rmse = std::sqrt(bias);
    out.estimated_rmse = std::sqrt(noise * noise + bias);
    out.estimates.push_back(out.estimated_rmse);
    // The noise left at max_repetitions (falling as 1/R in square).
    const double at_most = noise * noise * out.repetitions / target.max_repetitions;
    out.rmse_at_cap = std::sqrt(bias + at_most);
    if (stats.batches() < target.min_batches) continue;
    if (out.estimated_rmse <= target.rmse) {
      out.reached = true;
      out.bias_limited = false;
      out.rmse_at_cap = out.estimated_rmse;
      break;
    }
    const double squared = target.rmse * target.rmse;
    out.bias_limited = target.probe != nullptr && (bias + at_most > squared || bias_low > kBiasShare * squared);
    if (target.probe == nullptr) continue;
    using Stop = ErrorTarget::Stop;
    if (target.stop == Stop::give_way && out.bias_limited) break;
    if (target.stop == Stop::out_of_reach && bias_low + at_most > squared) break;
    if (target.stop == Stop::diminishing && noise * noise < 0.25 * bias_low) break;
  }
  out.image = stats.mean();
  return out;
}

}  // namespace pbvr::core
