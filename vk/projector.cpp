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
#include "shaders/shared/limits.h"

namespace pbvr::vk {

namespace {

using core::Code;
using core::cat;
using core::error;

// Sample buffers of one pass are capped at this many bytes (and the device's storage range).
constexpr std::uint64_t kSampleBudget = std::uint64_t{64} << 20;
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

core::Result<std::uint32_t> reps_per_pass(const Device& device, std::uint32_t width, std::uint32_t height, std::uint32_t subpixel,
                                          int repetitions) {
  const std::uint64_t sample_bytes = sample_buffer_bytes(width, height, subpixel);
  const std::uint64_t budget = std::min<std::uint64_t>(kSampleBudget, device.caps.max_storage_buffer_range);
  if (sample_bytes > budget) {
    // What does fit: the largest image of the same aspect at this level, and level 1.
    const double scale = std::sqrt(static_cast<double>(budget) / static_cast<double>(sample_bytes));
    auto fit_w = static_cast<std::uint32_t>(width * scale), fit_h = static_cast<std::uint32_t>(height * scale);
    while (fit_w > 0 && fit_h > 0 && sample_buffer_bytes(fit_w, fit_h, subpixel) > budget) {
      if (fit_w > fit_h) --fit_w;
      else --fit_h;
    }
    std::string fits = fit_w > 0 && fit_h > 0 ? cat(": at this level an image of at most ", fit_w, "x", fit_h, " fits") : "";
    if (subpixel > 1 && sample_buffer_bytes(width, height, 1) <= budget) {
      fits += cat(fits.empty() ? ": " : ", or ", "this size at subpixel level 1");
    }
    return error(Code::unsupported, cat("one repetition of ", width, "x", height, " at subpixel level ", subpixel, " needs ",
                                        sample_bytes >> 20, " MiB of samples, more than the ", budget >> 20,
                                        " MiB pbvr uses per pass", fits));
  }
  return static_cast<std::uint32_t>(std::clamp<std::uint64_t>(
      budget / sample_bytes, 1, std::min<std::uint64_t>(PBVR_MAX_REPS_PER_PASS, static_cast<std::uint64_t>(repetitions))));
}

std::pair<std::uint32_t, std::uint32_t> grid_for(std::uint64_t groups, std::uint32_t max_x) {
  if (groups <= max_x) return {static_cast<std::uint32_t>(std::max<std::uint64_t>(groups, 1)), 1};
  return {max_x, static_cast<std::uint32_t>((groups + max_x - 1) / max_x)};
}

void dispatch_items(const Device& device, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                    std::span<const Buffer* const> buffers, gpu::PassConstants pass, std::uint64_t items) {
  const std::uint64_t per_dispatch = std::uint64_t{device.caps.max_workgroup_count[0]} * PBVR_WORKGROUP_SIZE;
  for (std::uint64_t first = 0; first < items; first += per_dispatch) {
    pass.item_offset = static_cast<std::uint32_t>(first);
    pass.item_count = static_cast<std::uint32_t>(std::min(per_dispatch, items - first));
    pipeline.dispatch(device, cmd, buffers, &pass, sizeof pass, groups_for(pass.item_count, PBVR_WORKGROUP_SIZE));
  }
}

SpecializationConstant depth_test_constant(const Device& device) {
  return {PBVR_SPEC_LOAD_BEFORE_ATOMIC, device.info.type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 0u : 1u};
}

core::Result<std::unique_ptr<Projector>> Projector::create(Device& device) {
  std::unique_ptr<Projector> p(new Projector(device));
  PBVR_ASSIGN_OR_RETURN(p->accumulate_, create_compute_pipeline(device, shaders::accumulate, 4, sizeof(gpu::PassConstants)));
  PBVR_ASSIGN_OR_RETURN(p->resolve_, create_compute_pipeline(device, shaders::resolve, 4, sizeof(gpu::PassConstants)));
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
  for (const Buffer* b : {&params_, &table_, &counters_, &samples_, &sums_, &rgba_, &depth_, &large_}) total += b->bytes;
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
  if (options.composite && options.time_budget_s > 0.0) {
    return error(Code::unsupported, "a time budget is not available in a distributed render (the ranks would have to agree when to stop)");
  }
  if (options.subpixel_level < 1 || options.subpixel_level > 8) {
    return error(Code::invalid_argument, cat("subpixel level must be in [1, 8], got ", options.subpixel_level));
  }
  const auto width = static_cast<std::uint32_t>(camera.width), height = static_cast<std::uint32_t>(camera.height);
  const auto subpixel = static_cast<std::uint32_t>(options.subpixel_level);
  PBVR_ASSIGN_OR_RETURN(const std::uint32_t k, reps_per_pass(device_, width, height, subpixel, options.repetitions));
  if (width != image_w_ || height != image_h_ || subpixel != image_l_ || k > reps_per_pass_) {
    const std::uint64_t pixels = std::uint64_t{width} * height;
    // The image's buffers; a failure says which and what to change.
    const auto image_buffer = [&](const char* what, std::uint64_t bytes, MemoryUse use) -> core::Result<Buffer> {
      auto b = create_buffer(device_, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, use);
      if (b.ok()) return b;
      return error(b.status().code, cat("a ", width, "x", height, " image at subpixel level ", subpixel, ": the ", what, ": ",
                                        b.status().message, "; lower --size or --subpixel"));
    };
    PBVR_ASSIGN_OR_RETURN(samples_, image_buffer("sample buffers", sample_buffer_bytes(width, height, subpixel) * k, MemoryUse::device));
    PBVR_ASSIGN_OR_RETURN(sums_, image_buffer("per-pixel sums", pixels * 32, MemoryUse::device));
    PBVR_ASSIGN_OR_RETURN(rgba_, image_buffer("colours", pixels * 16, MemoryUse::readback));
    PBVR_ASSIGN_OR_RETURN(depth_, image_buffer("depths", pixels * 4, MemoryUse::readback));
    image_w_ = width;
    image_h_ = height;
    image_l_ = subpixel;
    reps_per_pass_ = k;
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
  const SplatRecorder& splat;
  std::chrono::steady_clock::time_point projection_started;
  // The pixels accumulated and resolved (options' rows of the image) and their dispatch grid.
  std::uint32_t first_pixel = 0, pixels = 0;
  std::pair<std::uint32_t, std::uint32_t> pixel_grid;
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
                                         const SplatRecorder& splat, RenderStats* stats) {
  const auto started = std::chrono::steady_clock::now();
  std::memcpy(params_.mapped, &p, sizeof p);
  std::memset(counters_.mapped, 0, sizeof(gpu::RenderCounters));
  Run run{.options = options, .params = p, .splat = splat};
  run.upload_s = seconds_since(started);

  run.projection_started = std::chrono::steady_clock::now();
  const std::uint32_t last_row = std::min(options.last_row, p.height), first_row = std::min(options.first_row, last_row);
  run.first_pixel = first_row * p.width;
  run.pixels = (last_row - first_row) * p.width;
  run.pixel_grid = grid_for(groups_for(run.pixels, PBVR_WORKGROUP_SIZE), device_.caps.max_workgroup_count[0]);
  run.k_limit = reps_per_pass_;
  while (run.done < options.repetitions) {
    PBVR_ASSIGN_OR_RETURN(const bool completed, run_pass(run));
    if (!completed) continue;
    if (options.progress) options.progress(run.done, options.repetitions);
    if (options.time_budget_s > 0.0 && seconds_since(run.projection_started) > options.time_budget_s) break;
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

core::Result<bool> Projector::run_pass(Run& run) {
  const RenderOptions& options = run.options;
  const auto k = std::min<std::uint32_t>(run.k_limit, static_cast<std::uint32_t>(options.repetitions - run.done));
  const bool first = run.done == 0;
  const gpu::PassConstants pass{static_cast<std::uint32_t>(options.first_repetition + run.done), k, run.first_pixel, run.pixels, 0};
  auto* counters = reinterpret_cast<gpu::RenderCounters*>(counters_.mapped);
  const gpu::RenderCounters before = *counters;
  run.phases.push_back([this, &run, first, k](VkCommandBuffer cmd) {
    if (first) {
      timestamps_->reset(cmd);
      timestamps_->write(cmd, 0);
      vkCmdFillBuffer(cmd, sums_.handle, 0, VK_WHOLE_SIZE, 0);
    }
    vkCmdFillBuffer(cmd, samples_.handle, 0, std::uint64_t{run.params.sample_count} * 8 * k, 0xFFFFFFFFu);
    vkCmdFillBuffer(cmd, counters_.handle, offsetof(gpu::RenderCounters, large), sizeof(std::uint32_t), 0);
    compute_barrier(cmd);
  });
  // With a composite, clear and splat go in one submission: every failure must reach the hook.
  if (options.profile_phases && !options.composite) PBVR_TRY(submit(run, &run.clear_s));
  run.phases.push_back([&run, pass](VkCommandBuffer cmd) {
    run.splat(cmd, pass);
    compute_barrier(cmd);
  });
  core::Status splatted = submit(run, options.profile_phases ? &run.splat_s : nullptr);
  const std::uint32_t queued = splatted.ok() ? counters->large : 0u;
  if (queued > large_.bytes / sizeof(gpu::LargeParticle)) {
    // The queue was too short: enlarge it (or, beyond its budget, take fewer repetitions, but
    // not in a composite, whose ranks must agree on them) and run the pass again from the same
    // state. The particles are the same, so is the image.
    *counters = before;
    ++run.reruns;
    splatted = reserve_large(queued);
    if (splatted.ok()) return false;
    if (k > 1 && !options.composite) {
      run.k_limit = (k + 1) / 2;
      return false;
    }
  }
  if (splatted.ok() && queued > 0) splatted = splat_large(run, pass, queued);
  if (options.composite) {
    const auto t = std::chrono::steady_clock::now();
    PBVR_TRY(composite_pass(options.composite, std::move(splatted), run.params, k));
    run.composite_s += seconds_since(t);
  } else {
    PBVR_TRY(splatted);
  }
  const Buffer* accumulate_buffers[] = {&params_, &table_, &samples_, &sums_};
  run.phases.push_back([this, &run, accumulate_buffers, pass](VkCommandBuffer cmd) {
    accumulate_.dispatch(device_, cmd, accumulate_buffers, &pass, sizeof pass, run.pixel_grid.first, run.pixel_grid.second);
    compute_barrier(cmd);
  });
  PBVR_TRY(submit(run, options.profile_phases ? &run.accumulate_s : nullptr));
  run.done += static_cast<int>(k);
  ++run.passes;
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
  if (run.done < run.options.repetitions) {
    // The resolve averages over the repetitions done.
    p.repetitions = static_cast<std::uint32_t>(run.done);
    std::memcpy(params_.mapped, &p, sizeof p);
  }
  const Buffer* resolve_buffers[] = {&params_, &sums_, &rgba_, &depth_};
  return submit_and_wait(device_, [&](VkCommandBuffer cmd) {
    const gpu::PassConstants rows{0, 0, run.first_pixel, run.pixels, 0};
    resolve_.dispatch(device_, cmd, resolve_buffers, &rows, sizeof rows, run.pixel_grid.first, run.pixel_grid.second);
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
  stats.large = run.large_total;
  stats.pass_reruns = run.reruns;
  stats.passes = run.passes;
  stats.reps_per_pass = static_cast<int>(reps_per_pass_);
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
