// The in-situ adaptor in C++: what a pbvr_handle holds (insitu/c_api.cpp) and what pbvr replay
// drives (examples/cli/replay.cpp), so a solver and a replayed series take one code path.
//
// Per topology (a new topology version): the mesh's structure is checked, ghost cells dropped
// and coincident nodes merged (node particles need shared nodes), node volumes built and the
// mesh uploaded; in mode cell the cells are uploaded too (unmerged), and the node particles are
// kept as the steering preview. Per step with the same version: the scalar only (O(nodes), no
// pass over the cells), then render, write, index and log. The first successful step fixes the camera, dt and
// the TF's range, so images of a run can be compared.
//
// Over ranks (a communicator, insitu/distributed.h) every step is collective: each rank sets up
// and projects its own piece, keeping its ghost cells for the node volumes; the ranks agree on
// every failure, reduce the first step's bounds, range and dt over all pieces, composite each
// pass, and rank 0 alone writes the images, the index and the log (with per-phase times as max
// and mean over the ranks). The TF file is read by rank 0 only and broadcast.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/image/image.h"
#include "core/mesh/merge.h"
#include "core/mesh/mesh.h"
#include "core/particles/node_particles.h"
#include "core/status.h"
#include "insitu/distributed.h"
#include "insitu/options.h"
#include "insitu/outputs.h"
#include "insitu/steering.h"
#include "vk/cell_renderer.h"
#include "vk/device.h"
#include "vk/node_renderer.h"

namespace pbvr::insitu {

// One step as the solver lends it.
struct StepInput {
  core::MeshView mesh;
  std::int64_t topology_version = 0;
  core::ArrayView node_owner;  // optional, over ranks: the rank that draws each node
  std::int64_t cycle = 0;
  double time = 0.0;
  double solver_step_s = 0.0;  // 0: unknown
  core::ArrayView global_node_ids, global_cell_ids;  // optional, over ranks: the particles' random keys
};

struct Stats {
  std::uint64_t steps = 0;            // execute calls that were not refused as disabled
  std::uint64_t failures = 0;         // of those, failed
  std::uint64_t mesh_setups = 0;      // node volumes built and the mesh uploaded
  std::uint64_t scalar_updates = 0;   // fields-only steps: scalars set and uploaded
  std::uint64_t renders = 0;          // step images
  std::uint64_t steering_renders = 0; // re-renders after a TF change between steps
  std::uint64_t tf_changes = 0;
  int validation_messages = 0;        // of the Vulkan validation layer, when on
  bool disabled = false;
};

class Adaptor {
 public:
  // Checks the options, opens the outputs, creates the device, loads the TF, starts the watcher.
  // With `ranks` (borrowed; it outlives the adaptor) every call is collective over them, even on
  // one rank: rank 0 opens the outputs and the TF file, and there is no watcher thread.
  static core::Result<std::unique_ptr<Adaptor>> create(Options options, Ranks* ranks = nullptr);
  ~Adaptor();
  Adaptor(const Adaptor&) = delete;
  Adaptor& operator=(const Adaptor&) = delete;

  // One step. A failure leaves the state later steps see unchanged; max_failures in a row
  // disable rendering (disabled() then; later calls return at once).
  core::Status execute(const StepInput& step);
  // A step that could not even be described (the C ABI's unreadable structs): counted, logged
  // and returned like any failed step. `cycle` is -1 when unknown.
  core::Status fail_step(std::int64_t cycle, core::Status status);
  // Checks the TF file now; on a change, re-renders the latest step and writes it.
  core::Status steer();

  bool disabled() const;
  Stats stats() const;
  std::string device_name() const;
  // The latest failure of any call, or of the watcher; empty when none.
  std::string last_error() const;

  // Tests: runs one check of the watcher thread now and waits for it (false: no watcher, or it
  // did not finish within the timeout).
  bool run_watcher_check(std::chrono::milliseconds timeout);

 private:
  struct StepReport;
  using StepRender = core::Result<core::Image> (Adaptor::*)(vk::RenderStats&);
  // The one place the particle modes are dispatched: what renders a step's image. Steering
  // re-renders are node particles (the cheap preview) whenever there are any.
  static StepRender step_renderer(Mode mode);

  explicit Adaptor(Options options) : options_(std::move(options)) {}
  core::Status open();
  core::Status share_tf_source(const core::Status& local);
  bool partitioned() const { return own_ranks_ == nullptr; }
  core::Status run_step(const StepInput& step, StepReport& report);
  core::Status prepare_step(const StepInput& step, StepReport& report, core::ScalarField& scalar);
  core::Status fix_run_settings(const core::MeshView& mesh, const core::ScalarField& scalar);
  core::Status log_step(const StepInput& step, const StepReport& report, double total_s);
  core::Status setup_topology(const StepInput& step, const core::ScalarField& scalar);
  core::Result<core::ScalarField> step_scalar(const core::MeshView& mesh) const;
  core::Result<std::vector<std::uint8_t>> owned_nodes(const StepInput& step) const;
  core::Status setup_node_particles(core::MeshView geometry, const core::ScalarField& scalar, const StepInput& step);
  core::Status apply_tf(const core::TransferFunction& tf);
  core::Status sync_tf(bool& changed, core::Status& rejected);
  core::Status log(const nlohmann::json& line);
  vk::RenderOptions render_options() const;
  core::Result<core::Image> render_nodes(vk::RenderStats& stats);
  core::Result<core::Image> render_cells(vk::RenderStats& stats);
  core::Result<std::vector<std::filesystem::path>> write_images(const core::Image& image, const std::string& name);
  core::Status steer_locked();
  core::Status fault(Phase phase) const;
  core::Status fail_step_locked(std::int64_t cycle, core::Status status);
  void record_error(const core::Status& status);
  void forget_device_state(const core::Status& status);

  Options options_;
  std::unique_ptr<Ranks> own_ranks_;  // the serial rank, without a communicator
  Ranks* ranks_ = nullptr;
  std::optional<FileTemplate> template_;
  std::optional<RunOutputs> outputs_;
  std::optional<TfSource> tf_source_;
  StepRender render_step_ = nullptr;
  core::FieldSelector field_;
  bool field_given_ = false;

  mutable std::mutex mutex_;  // serializes execute, steer and the watcher
  std::unique_ptr<vk::Device> device_;
  std::unique_ptr<vk::NodeRenderer> renderer_;  // node particles (in mode cell: the preview, node fields only)
  core::NodeParticles particles_;
  std::unique_ptr<vk::CellRenderer> cell_renderer_;  // mode cell
  core::CellParticles cell_particles_;
  std::optional<std::int64_t> topology_version_;  // of the mesh on the device
  std::int64_t node_count_ = 0, cell_count_ = 0;
  std::optional<core::NodeMap> merge_map_;        // when coincident nodes were merged

  // Fixed by the first successful step.
  std::optional<core::Camera> camera_;
  double dt_ = 0.0;
  core::ScalarField first_range_;  // min/max of the first step's scalar (values empty)
  core::TransferTable table_;      // the current TF, fitted, as on the device
  std::string tf_name_;

  // The latest successful step, for steering re-renders.
  std::optional<std::int64_t> last_cycle_;
  double last_time_ = 0.0;

  Stats stats_;
  int consecutive_failures_ = 0;

  mutable std::mutex error_mutex_;  // last_error_ is also set by the watcher thread
  std::string last_error_;

  std::unique_ptr<Watcher> watcher_;  // last: stopped before anything it uses goes
};

}  // namespace pbvr::insitu
