// Process 1 on the device: the node-particle renderer. create() uploads the per-mesh data once;
// set_transfer_function() uploads only the TF table; render() runs R repetitions of
// splat (K repetitions per pass into K sample buffers) -> accumulate -> resolve and reads back
// RGBA + depth. Memory does not grow with R: K is fixed by a byte budget.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "core/camera.h"
#include "core/image.h"
#include "core/node_particles.h"
#include "core/render_params.h"
#include "core/transfer_function.h"
#include "vk/buffer.h"
#include "vk/commands.h"
#include "vk/device.h"
#include "vk/pipeline.h"

namespace pbvr::vk {

struct RenderOptions : core::ParticleSettings {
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
  int passes = 0;
  int reps_per_pass = 0;
  int repetitions = 0;  // done: R, or fewer when the time budget ran out
  double upload_s = 0.0, projection_s = 0.0, readback_s = 0.0;
  double clear_s = 0.0, splat_s = 0.0, accumulate_s = 0.0;  // with profile_phases
  double device_projection_s = 0.0;  // GPU timestamps around all passes; 0 without timestamps
};

class NodeRenderer {
 public:
  // Uploads the mesh data; `device` must outlive the renderer.
  static core::Result<std::unique_ptr<NodeRenderer>> create(Device& device, const core::NodeParticles& particles);

  // A new time step on the same mesh: only the node records (scalars) go to the device.
  core::Status update_nodes(const core::NodeParticles& particles);

  // The TF change: only the table goes to the device.
  core::Status set_transfer_function(const core::TransferTable& table);

  core::Result<core::Image> render(const core::Camera& camera, const RenderOptions& options, RenderStats* stats = nullptr);

  std::uint64_t node_count() const { return node_count_; }
  // Bytes uploaded by the last set_transfer_function (what a TF change costs in transfers).
  std::uint64_t last_upload_bytes() const { return last_upload_bytes_; }

 private:
  NodeRenderer(Device& device) : device_(device) {}
  core::Status ensure_image_buffers(std::uint32_t width, std::uint32_t height, std::uint32_t subpixel, int repetitions);

  Device& device_;
  ComputePipeline splat_, accumulate_, resolve_;
  Buffer params_, table_, nodes_, corners_, cells_, connectivity_, gradients_, counters_;
  Buffer samples_, sums_, rgba_, depth_;
  std::unique_ptr<Timestamps> timestamps_;
  std::uint64_t node_count_ = 0;
  bool has_gradients_ = false;
  core::TransferTable table_info_;
  bool has_table_ = false;
  std::uint64_t last_upload_bytes_ = 0;
  std::uint32_t image_w_ = 0, image_h_ = 0, image_l_ = 0, reps_per_pass_ = 0;
};

// Dispatch size for `groups` workgroups within the per-dimension limit: (x, y) with x * y >= groups.
std::pair<std::uint32_t, std::uint32_t> grid_for(std::uint64_t groups, std::uint32_t max_x);

}  // namespace pbvr::vk
