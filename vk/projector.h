// The passes every particle mode shares (method.md §2): K sample buffers of packed (depth,
// colour) values cleared per pass, the mode's splat dispatches, accumulation of the K
// repetitions, the final resolve, and the readback of RGBA + depth. A mode (node particles,
// cell particles) supplies only its splat. Memory does not grow with R: K is set by a byte
// budget, and the repetitions run in passes of K.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "core/camera.h"
#include "core/image.h"
#include "core/render_params.h"
#include "core/transfer_function.h"
#include "vk/buffer.h"
#include "vk/commands.h"
#include "vk/device.h"
#include "vk/pipeline.h"

namespace pbvr::vk {

struct RenderOptions : core::ParticleSettings {
  // Renders repetitions [first_repetition, + repetitions): batches of one image's repetitions
  // (core/convergence.h) are then independent and average to the image of all of them.
  int first_repetition = 0;
  // Called after each pass with (repetitions done, R).
  std::function<void(int, int)> progress;
  // Submit clear, splat and accumulate separately and time each on the host (benchmarks; it
  // adds a submission per phase).
  bool profile_phases = false;
  // Stop adding passes once this many seconds of projection are spent (0: no limit); the image
  // is then the average of the repetitions done (RenderStats::repetitions).
  double time_budget_s = 0.0;
};

struct RenderStats {
  std::uint64_t drawn = 0, capped = 0, culled = 0, skipped_alpha = 0;
  std::uint64_t large = 0;  // of the drawn, splatted by a workgroup each (large_splat.comp)
  int pass_reruns = 0;      // passes run again after enlarging the queue of large particles
  int passes = 0;
  int reps_per_pass = 0;
  int repetitions = 0;  // done: R, or fewer when the time budget ran out
  double upload_s = 0.0, projection_s = 0.0, readback_s = 0.0;
  double clear_s = 0.0, splat_s = 0.0, accumulate_s = 0.0;  // with profile_phases
  double device_projection_s = 0.0;  // GPU timestamps around all passes; 0 without timestamps
};

// Records a mode's splat for repetitions [pass.repetition_base, + pass.reps_in_pass) into the
// pass's sample buffers k = 0.. .
using SplatRecorder = std::function<void(VkCommandBuffer, const gpu::PassConstants&)>;

class Projector {
 public:
  static core::Result<std::unique_ptr<Projector>> create(Device& device);

  // Uploads the TF table (the whole cost of a TF change in node mode).
  core::Status set_table(const core::TransferTable& table);
  bool has_table() const { return has_table_; }
  const core::TransferTable& table() const { return table_info_; }
  std::uint64_t last_upload_bytes() const { return last_upload_bytes_; }

  // Checks the options and sizes the image buffers; returns K, the repetitions per pass.
  core::Result<std::uint32_t> prepare(const core::Camera& camera, const RenderOptions& options);
  // Runs the repetitions (after prepare(), with params built for its K) and reads back.
  core::Result<core::Image> run(const core::Camera& camera, const RenderOptions& options, gpu::RenderParams params,
                                const SplatRecorder& splat, RenderStats* stats);

  // Bindings the modes' splat passes use.
  const Buffer& params() const { return params_; }
  const Buffer& table_buffer() const { return table_; }
  const Buffer& samples() const { return samples_; }
  const Buffer& counters() const { return counters_; }
  // The queue of large particles (shaders/include/splat.glsl), binding PBVR_LARGE_BINDING.
  const Buffer& large_queue() const { return large_; }
  Device& device() const { return device_; }

 private:
  explicit Projector(Device& device) : device_(device) {}
  // Makes the queue of large particles hold at least `count` (error: more than pbvr queues).
  core::Status reserve_large(std::uint64_t count);
  Device& device_;
  ComputePipeline accumulate_, resolve_, large_splat_;
  Buffer params_, table_, counters_, samples_, sums_, rgba_, depth_, large_;
  std::unique_ptr<Timestamps> timestamps_;
  core::TransferTable table_info_;
  bool has_table_ = false;
  std::uint64_t last_upload_bytes_ = 0;
  std::uint32_t image_w_ = 0, image_h_ = 0, image_l_ = 0, reps_per_pass_ = 0;
};

// Dispatch size for `groups` workgroups within the per-dimension limit: (x, y) with x * y >= groups.
std::pair<std::uint32_t, std::uint32_t> grid_for(std::uint64_t groups, std::uint32_t max_x);

// Records one dispatch per chunk of at most max_x workgroups over `items` items (one thread per
// item), setting pass.item_offset / item_count for each.
void dispatch_items(const Device& device, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                    std::span<const Buffer* const> buffers, gpu::PassConstants pass, std::uint64_t items);

}  // namespace pbvr::vk
