// The passes every particle mode shares (docs/method.md §2): K sample buffers of packed (depth,
// colour) values cleared per pass, the mode's splat dispatches, accumulation of the K
// repetitions, the final resolve, and the readback of RGBA + depth. A mode (node particles,
// cell particles) supplies only its splat. Memory does not grow with R: K is set by a byte
// budget, and the repetitions run in passes of K; an image whose one repetition exceeds the
// budget runs each repetition in bands of rows.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/image/image.h"
#include "core/particles/render_params.h"
#include "vk/array.h"
#include "vk/buffer.h"
#include "vk/commands.h"
#include "vk/device.h"
#include "vk/pipeline.h"

namespace pbvr::vk {

// What each sample is cleared to before a pass (no particle): kEmptySample of samples.glsl.
inline constexpr std::uint64_t kEmptySample = ~std::uint64_t{0};

// One pass's sample buffers on the host, for a composite across ranks: `count` repetitions of
// (width L) x (height L) packed (depth, payload) values, row by row from the top.
// One pass's samples on the host: sample s (row-major in the W L x H L grid) of its repetition k
// at s * count + k (shaders/include/samples.glsl).
struct SamplePass {
  std::span<std::uint64_t> samples;
  std::uint32_t width = 0, height = 0, subpixel = 0, count = 0;  // pixels, L, repetitions
};

// Replaces a pass's samples with their composite over all ranks (the element-wise minimum: the
// depth test across ranks, per repetition; docs/method.md §2). Collective: every rank calls it once
// per pass with its own status, failed or not, so a failure on one rank ends the render on all.
using CompositeHook = std::function<core::Status(const core::Status& local, const SamplePass& pass)>;

struct RenderOptions : core::ParticleSettings {
  // Renders repetitions [first_repetition, + repetitions): batches of one image's repetitions
  // (core/particles/convergence.h) are then independent and average to the image of all of them.
  int first_repetition = 0;
  // Called after each pass with (repetitions done, R).
  std::function<void(int, int)> progress;
  // Submit clear, splat and accumulate separately and time each on the host (benchmarks; it
  // adds a submission per phase).
  bool profile_phases = false;
  // Stop adding passes once this many seconds of projection are spent (0: no limit); the image
  // is then the average of the repetitions done (RenderStats::repetitions).
  double time_budget_s = 0.0;
  // Distributed rendering: set, it runs between each pass's splat and its accumulate.
  CompositeHook composite;
  // With a composite and a time budget (collective): whether to stop after a pass, from every
  // rank's "over budget"; true when any rank is, so all ranks stop after the same pass. Without
  // it a composite refuses the budget.
  std::function<core::Result<bool>(bool over_budget)> agree_stop;
  // The pixel rows [first_row, last_row) accumulated and resolved: the rows whose composite this
  // rank holds in a distributed render (the rest of the image it returns is undefined). Clamped
  // to the image.
  std::uint32_t first_row = 0, last_row = 0xFFFFFFFFu;
};

struct RenderStats {
  std::uint64_t drawn = 0, capped = 0, culled = 0, skipped_alpha = 0;
  std::uint64_t samples_tested = 0;  // footprint samples tested for coverage (inline and large)
  std::uint64_t large = 0;  // of the drawn, splatted by a workgroup each (large_splat.comp)
  int pass_reruns = 0;      // passes run again after enlarging the queue of large particles
  int passes = 0;
  int reps_per_pass = 0;
  int bands = 1;  // bands of rows per pass (one unless a repetition's samples exceed the budget)
  int repetitions = 0;  // done: R, or fewer when the time budget ran out
  double upload_s = 0.0, projection_s = 0.0, readback_s = 0.0;
  double clear_s = 0.0, splat_s = 0.0, accumulate_s = 0.0;  // with profile_phases
  double composite_s = 0.0;  // with a composite hook: sample download, the hook, upload
  double device_projection_s = 0.0;  // GPU timestamps around all passes; 0 without timestamps
};

// A mode's splat for repetitions [pass.repetition_base, + pass.reps_in_pass) into the pass's
// sample buffers k = 0.. . The projector submits it in chunks of the mode's work, so that no
// submission runs long: each is waited for at most kSubmitTimeout (vk/commands.h), and a mesh of
// tens of millions of cells on a CPU device would pass that in one.
struct SplatWork {
  std::uint64_t items = 1;           // node mode: nodes; cell mode: the pass's repetitions
  std::uint64_t per_submission = 1;  // items one submission records
};
struct Splat {
  std::function<SplatWork(const gpu::PassConstants&)> work;
  // Records items [first, first + count) of the pass's work.
  std::function<void(VkCommandBuffer, const gpu::PassConstants&, std::uint64_t first, std::uint64_t count)> record;
};

// Particles one submission of a splat places at most (node mode: nodes x repetitions of the
// pass): seconds on lavapipe, milliseconds on a GPU.
inline constexpr std::uint64_t kParticlesPerSubmission = std::uint64_t{1} << 24;

// The specialisation of every pass with a depth test (shaders/include/depth_test.glsl): load the
// sample before its atomic, except on CPU implementations.
SpecializationConstant depth_test_constant(const Device& device);

class Projector {
 public:
  static core::Result<std::unique_ptr<Projector>> create(Device& device);

  // Uploads the TF table (the whole cost of a TF change in node mode).
  core::Status set_table(const core::TransferTable& table);
  const core::TransferTable& table() const { return table_info_; }
  std::uint64_t last_upload_bytes() const { return last_upload_bytes_; }

  // Checks the options and sizes the image buffers for K, the repetitions per pass.
  core::Status prepare(const core::Camera& camera, const RenderOptions& options);
  // Runs the repetitions (after prepare()) and reads back.
  core::Result<core::Image> run(const core::Camera& camera, const RenderOptions& options, gpu::RenderParams params,
                                const Splat& splat, RenderStats* stats);

  // Bindings the modes' splat passes use.
  const Buffer& params() const { return params_; }
  const Buffer& table_buffer() const { return table_; }
  const Buffer& samples() const { return samples_; }
  const Buffer& counters() const { return counters_; }
  // The queue of large particles (shaders/include/splat.glsl), binding PBVR_LARGE_BINDING.
  const Buffer& large_queue() const { return large_; }
  Device& device() const { return device_; }
  // Bytes of device memory in the projector's buffers (after prepare(): the image's too).
  std::uint64_t device_bytes() const;
 private:
  explicit Projector(Device& device) : device_(device) {}
  // Makes the queue of large particles hold at least `count` (error: more than pbvr queues).
  core::Status reserve_large(std::uint64_t count);
  core::Status composite_pass(const CompositeHook& hook, core::Status local, const gpu::RenderParams& p, std::uint32_t k);
  // The steps of run(), on its state (projector.cpp).
  struct Run;
  // Submits the phases recorded so far, adding the time to `elapsed` unless null.
  core::Status submit(Run& run, double* elapsed);
  // One pass of K repetitions, band by band. false: the queue of large particles overflowed
  // beyond its budget and the pass must run again with fewer repetitions.
  core::Result<bool> run_pass(Run& run);
  // One band of rows of a pass (p.band_first_row): clear, splat, large particles, composite,
  // accumulate; a band whose large particles overflow the queue runs again with a longer one.
  core::Result<bool> run_band(Run& run, const gpu::RenderParams& p, std::uint32_t k);
  core::Status splat_large(Run& run, const gpu::PassConstants& pass, std::uint32_t queued);
  // The resolve of the repetitions done (fewer than asked when the time budget ran out).
  core::Status resolve(const Run& run, gpu::RenderParams& p);
  void fill_stats(const Run& run, RenderStats& stats) const;

  Device& device_;
  ComputePipeline accumulate_, resolve_, large_splat_;  // accumulate_ and resolve_: made by prepare()
  Buffer params_, table_, counters_, samples_, large_;
  DeviceArray sums_, rgba_, depth_;  // per pixel (arrays.glsl), whatever the image size
  ArrayTable image_arrays_;
  std::unique_ptr<Timestamps> timestamps_;
  core::TransferTable table_info_;
  std::vector<std::uint64_t> host_samples_;  // a pass's samples on the host, for the composite hook
  bool has_table_ = false;
  std::uint64_t last_upload_bytes_ = 0;
  std::uint32_t image_w_ = 0, image_h_ = 0, image_l_ = 0, reps_per_pass_ = 0, band_rows_ = 0;
};

// Bytes of one repetition's sample buffer: W L x H L packed samples.
std::uint64_t sample_buffer_bytes(std::uint32_t width, std::uint32_t height, std::uint32_t subpixel);

// How a render fills its passes within the per-pass budget of samples
// (DeviceCaps::pass_sample_bytes): K repetitions of the whole image per pass, as many as fit (at
// most PBVR_MAX_REPS_PER_PASS and `repetitions`), or, when one repetition does not fit, one
// repetition per pass in bands of rows, each splatting every particle and keeping the samples
// of its rows. Unsupported when not even one row fits.
struct PassLayout {
  std::uint32_t reps = 0;       // K
  std::uint32_t band_rows = 0;  // pixel rows per band; the image height: one band
};
core::Result<PassLayout> pass_layout(const Device& device, std::uint32_t width, std::uint32_t height, std::uint32_t subpixel,
                                     int repetitions);

// Dispatch size for `groups` workgroups within the per-dimension limit: (x, y) with x * y >= groups.
std::pair<std::uint32_t, std::uint32_t> grid_for(std::uint64_t groups, std::uint32_t max_x);

// Records one dispatch per chunk of at most max_x workgroups over items [first, first + count)
// (one thread per item), setting pass.item_offset / item_count for each.
void dispatch_items(const Device& device, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                    std::span<const Buffer* const> buffers, gpu::PassConstants pass, std::uint64_t first, std::uint64_t count);

}  // namespace pbvr::vk
