#include "vk/projector.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "pbvr_shaders/embedded.h"
#include "vk/array.h"
#include "shaders/shared/limits.h"

namespace pbvr::vk {

namespace {

using core::Code;
using core::cat;
using core::error;

// The queue of large particles starts with this many entries and grows to at most kLargeBudget
// bytes; a pass that queues more runs again with fewer repetitions.
constexpr std::uint64_t kLargeInitial = 4096;
constexpr std::uint64_t kLargeBudget = std::uint64_t{64} << 20;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::uint64_t sample_buffer_bytes(std::uint32_t width, std::uint32_t height, std::uint32_t subpixel) {
  return std::uint64_t{width} * subpixel * height * subpixel * sizeof(std::uint64_t);
}

core::Result<PassLayout> pass_layout(const Device& device, std::uint32_t width, std::uint32_t height, std::uint32_t subpixel,
                                     int repetitions) {
  const std::uint64_t budget = device.caps.pass_sample_bytes;
  const std::uint64_t image = sample_buffer_bytes(width, height, subpixel);
  if (image <= budget) {
    const auto k = std::clamp<std::uint64_t>(budget / image, 1,
                                             std::min<std::uint64_t>(PBVR_MAX_REPS_PER_PASS, static_cast<std::uint64_t>(repetitions)));
    return PassLayout{static_cast<std::uint32_t>(k), height};
  }
  // One repetition in bands of rows, each within the budget.
  const std::uint64_t row = sample_buffer_bytes(width, 1, subpixel);
  if (row > budget) {
    return error(Code::unsupported, cat("one row of ", width, " pixels at subpixel level ", subpixel, " needs ", mib(row),
                                        " of samples, more than the ", mib(budget), " pbvr uses per pass: lower --size or --subpixel"));
  }
  return PassLayout{1, static_cast<std::uint32_t>(budget / row)};
}

std::pair<std::uint32_t, std::uint32_t> grid_for(std::uint64_t groups, std::uint32_t max_x) {
  if (groups <= max_x) return {static_cast<std::uint32_t>(std::max<std::uint64_t>(groups, 1)), 1};
  return {max_x, static_cast<std::uint32_t>((groups + max_x - 1) / max_x)};
}

void dispatch_items(const Device& device, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                    std::span<const Buffer* const> buffers, gpu::PassConstants pass, std::uint64_t first, std::uint64_t count) {
  const std::uint64_t per_dispatch = std::uint64_t{device.caps.max_workgroup_count[0]} * PBVR_WORKGROUP_SIZE;
  for (std::uint64_t done = 0; done < count; done += per_dispatch) {
    pass.item_offset = static_cast<std::uint32_t>(first + done);
    pass.item_count = static_cast<std::uint32_t>(std::min(per_dispatch, count - done));
    pipeline.dispatch(device, cmd, buffers, &pass, sizeof pass, groups_for(pass.item_count, PBVR_WORKGROUP_SIZE));
  }
}

SpecializationConstant depth_test_constant(const Device& device) {
  return {PBVR_SPEC_LOAD_BEFORE_ATOMIC, device.info.type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 0u : 1u};
}

core::Result<std::unique_ptr<Projector>> Projector::create(Device& device) {
  std::unique_ptr<Projector> p(new Projector(device));
  PBVR_ASSIGN_OR_RETURN(p->large_splat_, create_compute_pipeline(device, shaders::large_splat, 3, sizeof(gpu::PassConstants),
                                                                 std::array{depth_test_constant(device)}));
  PBVR_TRY(p->reserve_large(kLargeInitial));
  PBVR_ASSIGN_OR_RETURN(p->params_, create_buffer(device, sizeof(gpu::RenderParams), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::upload));
  PBVR_ASSIGN_OR_RETURN(p->counters_, create_buffer(device, sizeof(gpu::RenderCounters), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::readback));
  p->timestamps_ = std::make_unique<Timestamps>(device, 2);
  return p;
}

core::Status Projector::reserve_large(std::uint64_t count) {
  const std::uint64_t have = large_.bytes / sizeof(gpu::LargeParticle);
  if (count <= have) return core::Status::success();
  const std::uint64_t most = std::min<std::uint64_t>(kLargeBudget, device_.caps.max_storage_buffer_range) / sizeof(gpu::LargeParticle);
  if (count > most) {
    return error(Code::unsupported, cat("one repetition has ", count, " particles too large to splat inline, more than the ", most,
                                        " pbvr queues; lower the radius cap"));
  }
  const std::uint64_t entries = std::min(most, std::bit_ceil(count));
  PBVR_ASSIGN_OR_RETURN(large_, create_buffer(device_, entries * sizeof(gpu::LargeParticle), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                              MemoryUse::device));
  return core::Status::success();
}

std::uint64_t Projector::device_bytes() const {
  std::uint64_t total = 0;
  for (const Buffer* b : {&params_, &table_, &counters_, &samples_, &large_}) total += b->bytes;
  for (const DeviceArray* a : {&sums_, &rgba_, &depth_}) total += a->bytes();
  return total;
}

core::Status Projector::set_table(const core::TransferTable& table) {
  if (table.entries.size() < 2) return error(Code::invalid_argument, "transfer-function table needs at least 2 entries");
  const VkDeviceSize bytes = table.entries.size() * sizeof(glm::vec4);
  if (table_.bytes != bytes) {
    PBVR_ASSIGN_OR_RETURN(table_, create_buffer(device_, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::device));
  }
  PBVR_TRY(upload(device_, table_, std::as_bytes(std::span(table.entries))));
  table_info_ = table;
  has_table_ = true;
  last_upload_bytes_ = bytes;
  return core::Status::success();
}

core::Status Projector::prepare(const core::Camera& camera, const RenderOptions& options) {
  PBVR_TRY(camera.validate());
  if (!has_table_) return error(Code::invalid_argument, "no transfer function set");
  if (!(options.dt > 0.0)) return error(Code::invalid_argument, cat("dt must be positive, got ", options.dt));
  if (options.repetitions < 1) return error(Code::invalid_argument, cat("repetitions must be >= 1, got ", options.repetitions));
  if (options.first_repetition < 0) return error(Code::invalid_argument, cat("first repetition must be >= 0, got ", options.first_repetition));
  if (options.composite && !options.agree_stop && options.time_budget_s > 0.0) {
    return error(Code::unsupported, "a time budget is not available in a distributed render (the ranks would have to agree when to stop)");
  }
  if (options.subpixel_level < 1 || options.subpixel_level > 8) {
    return error(Code::invalid_argument, cat("subpixel level must be in [1, 8], got ", options.subpixel_level));
  }
  const auto width = static_cast<std::uint32_t>(camera.width), height = static_cast<std::uint32_t>(camera.height);
  const auto subpixel = static_cast<std::uint32_t>(options.subpixel_level);
  PBVR_ASSIGN_OR_RETURN(const PassLayout layout, pass_layout(device_, width, height, subpixel, options.repetitions));
  if (options.composite && layout.band_rows < height) {
    return error(Code::unsupported, cat("a distributed render composites whole images, and one repetition of ", width, "x", height,
                                        " at subpixel level ", subpixel, " needs ", mib(sample_buffer_bytes(width, height, subpixel)),
                                        " of samples, more than the ", mib(device_.caps.pass_sample_bytes),
                                        " pbvr uses per pass: lower --size or --subpixel"));
  }
  if (width != image_w_ || height != image_h_ || subpixel != image_l_ || layout.reps > reps_per_pass_ || layout.band_rows != band_rows_) {
    const std::uint64_t pixels = std::uint64_t{width} * height;
    // The image's buffers; a failure says which and what to change.
    const auto fail = [&](const char* what, const core::Status& s) {
      return error(s.code, cat("a ", width, "x", height, " image at subpixel level ", subpixel, ": the ", what, ": ", s.message,
                               "; lower --size or --subpixel"));
    };
    auto samples = create_buffer(device_, sample_buffer_bytes(width, layout.band_rows, subpixel) * layout.reps,
                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::device);
    if (!samples.ok()) return fail("sample buffers", samples.status());
    samples_ = std::move(*samples);
    const auto image_array = [&](DeviceArray& out, const char* what, std::uint64_t count, std::uint32_t stride) {
      auto a = create_array(device_, what, count, stride);
      if (!a.ok()) return fail(what, a.status());
      out = std::move(*a);
      return core::Status::success();
    };
    PBVR_TRY(image_array(sums_, "per-pixel sums", 2 * pixels, sizeof(glm::vec4)));
    PBVR_TRY(image_array(rgba_, "colours", pixels, sizeof(glm::vec4)));
    PBVR_TRY(image_array(depth_, "depths", pixels, sizeof(float)));
    std::array<const DeviceArray*, PBVR_ARRAY_SLOTS> slots{};
    slots[PBVR_ARRAY_SUMS] = &sums_;
    slots[PBVR_ARRAY_RGBA] = &rgba_;
    slots[PBVR_ARRAY_DEPTH] = &depth_;
    PBVR_ASSIGN_OR_RETURN(image_arrays_, ArrayTable::create(device_, slots));
    const auto constants = image_arrays_.constants();
    PBVR_ASSIGN_OR_RETURN(accumulate_, create_compute_pipeline(device_, shaders::accumulate, 3, sizeof(gpu::PassConstants), constants));
    PBVR_ASSIGN_OR_RETURN(resolve_, create_compute_pipeline(device_, shaders::resolve, 1, sizeof(gpu::PassConstants), constants));
    image_w_ = width;
    image_h_ = height;
    image_l_ = subpixel;
    reps_per_pass_ = layout.reps;
    band_rows_ = layout.band_rows;
  }
  return core::Status::success();
}

core::Status Projector::composite_pass(const CompositeHook& hook, core::Status local, const gpu::RenderParams& p, std::uint32_t k) {
  host_samples_.resize(std::size_t{p.sample_count} * k);
  const std::span<std::uint64_t> samples(host_samples_);
  if (local.ok()) local = download(device_, samples_, std::as_writable_bytes(samples));
  PBVR_TRY(hook(local, SamplePass{samples, p.width, p.height, p.subpixel, k}));
  return upload(device_, samples_, std::as_bytes(samples));
}

// One run's state across its passes.
struct Projector::Run {
  const RenderOptions& options;
  const gpu::RenderParams& params;
  const Splat& splat;
  std::chrono::steady_clock::time_point projection_started;
  // The pixel rows accumulated and resolved (options' rows of the image).
  std::uint32_t first_row = 0, last_row = 0;
  std::uint32_t k_limit = 0;  // repetitions per pass, lowered when the large queue cannot grow
  int done = 0, passes = 0, reruns = 0;
  std::uint64_t large_total = 0;
  double upload_s = 0.0, projection_s = 0.0, readback_s = 0.0;
  double clear_s = 0.0, splat_s = 0.0, accumulate_s = 0.0, composite_s = 0.0;
  // Per pass: one submission for the splat (the host then reads how many large particles it
  // queued), one for the large particles, then the composite across ranks, if any, and one for
  // the accumulation; with profile_phases the clear is a submission of its own too, each timed.
  std::vector<std::function<void(VkCommandBuffer)>> phases;
};

core::Result<core::Image> Projector::run(const core::Camera& camera, const RenderOptions& options, gpu::RenderParams p,
                                         const Splat& splat, RenderStats* stats) {
  const auto started = std::chrono::steady_clock::now();
  std::memcpy(params_.mapped, &p, sizeof p);
  std::memset(counters_.mapped, 0, sizeof(gpu::RenderCounters));
  Run run{.options = options, .params = p, .splat = splat};
  run.upload_s = seconds_since(started);

  run.projection_started = std::chrono::steady_clock::now();
  run.last_row = std::min(options.last_row, p.height);
  run.first_row = std::min(options.first_row, run.last_row);
  run.k_limit = reps_per_pass_;
  while (run.done < options.repetitions) {
    PBVR_ASSIGN_OR_RETURN(const bool completed, run_pass(run));
    if (!completed) continue;
    if (options.progress) options.progress(run.done, options.repetitions);
    if (options.time_budget_s > 0.0) {
      bool stop = seconds_since(run.projection_started) > options.time_budget_s;
      if (options.agree_stop) {
        PBVR_ASSIGN_OR_RETURN(stop, options.agree_stop(stop));
      }
      if (stop) break;
    }
  }
  PBVR_TRY(resolve(run, p));
  run.projection_s = seconds_since(run.projection_started);

  const auto readback_started = std::chrono::steady_clock::now();
  core::Image image = core::Image::make(camera.width, camera.height, true);
  PBVR_TRY(download(device_, rgba_, std::as_writable_bytes(std::span(image.rgba))));
  PBVR_TRY(download(device_, depth_, std::as_writable_bytes(std::span(image.depth))));
  run.readback_s = seconds_since(readback_started);
  if (stats != nullptr) fill_stats(run, *stats);
  return image;
}

core::Status Projector::submit(Run& run, double* elapsed) {
  const auto t = std::chrono::steady_clock::now();
  PBVR_TRY(submit_and_wait(device_, [&](VkCommandBuffer cmd) {
    for (const auto& phase : run.phases) phase(cmd);
  }));
  if (elapsed != nullptr) *elapsed += seconds_since(t);
  run.phases.clear();
  return core::Status::success();
}

namespace {

// Threads for the pixels of rows [first_row, last_row): the accumulate's and resolve's dispatch.
struct PixelRange {
  gpu::PassConstants pass;  // item_offset, item_count: the pixels
  std::pair<std::uint32_t, std::uint32_t> grid;
};
PixelRange pixel_range(const Device& device, const ArrayTable& arrays, gpu::PassConstants pass, std::uint32_t width,
                       std::uint32_t first_row, std::uint32_t last_row) {
  pass.item_offset = first_row * width;
  pass.item_count = last_row > first_row ? (last_row - first_row) * width : 0;
  arrays.fill(pass);
  return {pass, grid_for(groups_for(pass.item_count, PBVR_WORKGROUP_SIZE), device.caps.max_workgroup_count[0])};
}

}  // namespace

core::Result<bool> Projector::run_pass(Run& run) {
  const RenderOptions& options = run.options;
  const auto k = std::min<std::uint32_t>(run.k_limit, static_cast<std::uint32_t>(options.repetitions - run.done));
  const std::uint32_t height = run.params.height;
  for (std::uint32_t band = 0; band < height; band += band_rows_) {
    gpu::RenderParams p = run.params;
    p.band_first_row = band;
    p.band_rows = std::min(band_rows_, height - band);
    std::memcpy(params_.mapped, &p, sizeof p);  // the submissions before have completed
    PBVR_ASSIGN_OR_RETURN(const bool completed, run_band(run, p, k));
    if (!completed) return false;
  }
  run.done += static_cast<int>(k);
  ++run.passes;
  return true;
}

core::Result<bool> Projector::run_band(Run& run, const gpu::RenderParams& p, std::uint32_t k) {
  const RenderOptions& options = run.options;
  const bool first = run.done == 0 && p.band_first_row == 0;
  const gpu::PassConstants pass{static_cast<std::uint32_t>(options.first_repetition + run.done), k, 0, 0, 0};
  auto* counters = reinterpret_cast<gpu::RenderCounters*>(counters_.mapped);
  const std::uint64_t band_bytes = sample_buffer_bytes(p.width, p.band_rows, p.subpixel) * k;
  core::Status splatted = core::Status::success();
  std::uint32_t queued = 0;
  for (;;) {
    const gpu::RenderCounters before = *counters;
    run.phases.push_back([this, first, band_bytes](VkCommandBuffer cmd) {
      if (first) {
        timestamps_->reset(cmd);
        timestamps_->write(cmd, 0);
        for (const Buffer& b : sums_.segments) vkCmdFillBuffer(cmd, b.handle, 0, VK_WHOLE_SIZE, 0);
      }
      vkCmdFillBuffer(cmd, samples_.handle, 0, band_bytes, 0xFFFFFFFFu);
      vkCmdFillBuffer(cmd, counters_.handle, offsetof(gpu::RenderCounters, large), sizeof(std::uint32_t), 0);
      compute_barrier(cmd);
    });
    // With a composite, clear and splat go in one submission: every failure must reach the hook.
    if (options.profile_phases && !options.composite) PBVR_TRY(submit(run, &run.clear_s));
    const SplatWork work = run.splat.work(pass);
    for (std::uint64_t item = 0; item < work.items && splatted.ok(); item += work.per_submission) {
      const std::uint64_t count = std::min(work.per_submission, work.items - item);
      run.phases.push_back([&run, pass, item, count](VkCommandBuffer cmd) {
        run.splat.record(cmd, pass, item, count);
        compute_barrier(cmd);
      });
      splatted = submit(run, options.profile_phases ? &run.splat_s : nullptr);
    }
    if (work.items == 0) splatted = submit(run, options.profile_phases ? &run.splat_s : nullptr);  // the clear
    queued = splatted.ok() ? counters->large : 0u;
    if (queued <= large_.bytes / sizeof(gpu::LargeParticle)) break;
    // The queue was too short: enlarge it and run the band again from the same state (the
    // particles are the same, so is the image); beyond its budget, take fewer repetitions, but
    // not in a composite, whose ranks must agree on them, nor once a band is accumulated.
    *counters = before;
    ++run.reruns;
    splatted = reserve_large(queued);
    if (splatted.ok()) continue;
    if (k > 1 && !options.composite && band_rows_ >= p.height) {
      run.k_limit = (k + 1) / 2;
      return false;
    }
    queued = 0;
    break;
  }
  if (splatted.ok() && queued > 0) splatted = splat_large(run, pass, queued);
  if (options.composite) {
    const auto t = std::chrono::steady_clock::now();
    PBVR_TRY(composite_pass(options.composite, std::move(splatted), p, k));
    run.composite_s += seconds_since(t);
  } else {
    PBVR_TRY(splatted);
  }
  const Buffer* accumulate_buffers[] = {&params_, &table_, &samples_};
  const PixelRange pixels = pixel_range(device_, image_arrays_, pass, p.width, std::max(p.band_first_row, run.first_row),
                                        std::min(p.band_first_row + p.band_rows, run.last_row));
  run.phases.push_back([this, accumulate_buffers, pixels](VkCommandBuffer cmd) {
    accumulate_.dispatch(device_, cmd, accumulate_buffers, &pixels.pass, sizeof pixels.pass, pixels.grid.first, pixels.grid.second);
    compute_barrier(cmd);
  });
  PBVR_TRY(submit(run, options.profile_phases ? &run.accumulate_s : nullptr));
  return true;
}

core::Status Projector::splat_large(Run& run, const gpu::PassConstants& pass, std::uint32_t queued) {
  run.large_total += queued;
  run.phases.push_back([this, pass, queued](VkCommandBuffer cmd) {
    const Buffer* large_buffers[] = {&params_, &samples_, &large_};
    const std::uint32_t max_groups = device_.caps.max_workgroup_count[0];
    for (std::uint32_t first_entry = 0; first_entry < queued; first_entry += max_groups) {
      const gpu::PassConstants chunk{pass.repetition_base, pass.reps_in_pass, first_entry, 0, 0};
      large_splat_.dispatch(device_, cmd, large_buffers, &chunk, sizeof chunk, std::min(max_groups, queued - first_entry), 1);
    }
    compute_barrier(cmd);
  });
  return submit(run, run.options.profile_phases ? &run.splat_s : nullptr);
}

core::Status Projector::resolve(const Run& run, gpu::RenderParams& p) {
  // The resolve averages over the repetitions done (fewer than R when the time budget ran out),
  // with the whole image's parameters (the passes left the last band's).
  p.repetitions = static_cast<std::uint32_t>(run.done);
  std::memcpy(params_.mapped, &p, sizeof p);
  const Buffer* resolve_buffers[] = {&params_};
  const PixelRange pixels = pixel_range(device_, image_arrays_, gpu::PassConstants{}, p.width, run.first_row, run.last_row);
  return submit_and_wait(device_, [&](VkCommandBuffer cmd) {
    resolve_.dispatch(device_, cmd, resolve_buffers, &pixels.pass, sizeof pixels.pass, pixels.grid.first, pixels.grid.second);
    compute_barrier(cmd);
    timestamps_->write(cmd, 1);
  });
}

void Projector::fill_stats(const Run& run, RenderStats& stats) const {
  const auto& totals = *reinterpret_cast<const gpu::RenderCounters*>(counters_.mapped);
  stats.drawn = totals.drawn;
  stats.capped = totals.capped;
  stats.culled = totals.culled;
  stats.skipped_alpha = totals.skipped_alpha;
  stats.samples_tested = totals.samples_tested;
  stats.large = run.large_total;
  stats.pass_reruns = run.reruns;
  stats.passes = run.passes;
  stats.reps_per_pass = static_cast<int>(reps_per_pass_);
  stats.bands = static_cast<int>((image_h_ + band_rows_ - 1) / band_rows_);
  stats.repetitions = run.done;
  stats.upload_s = run.upload_s;
  stats.projection_s = run.projection_s;
  stats.readback_s = run.readback_s;
  stats.clear_s = run.clear_s;
  stats.splat_s = run.splat_s;
  stats.accumulate_s = run.accumulate_s;
  stats.composite_s = run.composite_s;
  stats.device_projection_s = timestamps_->seconds(0, 1);
}

}  // namespace pbvr::vk
