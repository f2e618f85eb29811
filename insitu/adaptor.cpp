#include "insitu/adaptor.h"

#include <algorithm>
#include <array>
#include <limits>
#include <new>
#include <numeric>
#include <span>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/geometry/geometry.h"
#include "core/particles/cell_particles.h"
#include "core/image/scene_setup.h"
#include "core/mesh/validate.h"

namespace pbvr::insitu {

namespace {

using Clock = std::chrono::steady_clock;
using core::cat;
using core::Code;
using core::error;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The solver's nodes with the cells `cells` (indices into the view, in that order) and their
// ghost marks; node numbering is kept, so the solver's node fields still apply.
core::Mesh copy_cells(const core::MeshView& view, std::span<const std::int64_t> cells) {
  core::Mesh m;
  m.points = core::DataArray::make(core::ScalarType::float64, 3, view.node_count);
  double* p = m.points.data_as<double>();
  for (std::int64_t i = 0; i < view.node_count; ++i) {
    const glm::dvec3 x = view.point(i);
    p[3 * i] = x.x;
    p[3 * i + 1] = x.y;
    p[3 * i + 2] = x.z;
  }
  std::array<std::int64_t, core::kMaxCellNodes> ids{};
  for (const std::int64_t e : cells) {
    const int n = view.cell_nodes(e, ids);
    m.add_cell(view.cell_type(e), std::span<const std::int64_t>(ids.data(), n));
    if (!view.ghost_cells.empty()) m.ghost_cells.push_back(view.is_ghost(e) ? 1 : 0);
  }
  return m;
}

// Without the cells marked DUPLICATECELL (another rank owns them).
core::Mesh drop_ghost_cells(const core::MeshView& view) {
  std::vector<std::int64_t> kept;
  for (std::int64_t e = 0; e < view.cell_count; ++e) {
    if (!view.is_ghost(e)) kept.push_back(e);
  }
  core::MeshView no_marks = view;
  no_marks.ghost_cells = {};
  return copy_cells(no_marks, kept);
}

// The cells sorted by their global ids when the solver's order is another; empty when it is
// ascending already.
std::vector<std::int64_t> global_cell_order(const core::ArrayView& ids) {
  bool ascending = true;
  for (std::int64_t e = 1; e < ids.count && ascending; ++e) ascending = ids.as_int(e - 1) < ids.as_int(e);
  if (ascending) return {};
  std::vector<std::int64_t> order(static_cast<std::size_t>(ids.count));
  std::iota(order.begin(), order.end(), std::int64_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) { return ids.as_int(a) < ids.as_int(b); });
  return order;
}

bool has_ghost_cells(const core::MeshView& view) {
  for (std::int64_t e = 0; e < view.cell_count && !view.ghost_cells.empty(); ++e) {
    if (view.is_ghost(e)) return true;
  }
  return false;
}

// A node scalar on the merged nodes: the mean of each node's copies (what merge_coincident_nodes
// gives a node field), O(nodes).
core::ScalarField merged_scalar(const core::ScalarField& scalar, const core::NodeMap& map) {
  core::ScalarField out;
  out.association = scalar.association;
  out.nan_count = scalar.nan_count;
  out.min = scalar.min;
  out.max = scalar.max;
  out.values.assign(static_cast<std::size_t>(map.unique_count), 0.0);
  std::vector<int> copies(static_cast<std::size_t>(map.unique_count), 0);
  for (std::size_t i = 0; i < scalar.values.size(); ++i) {
    out.values[map.new_id[i]] += scalar.values[i];
    ++copies[map.new_id[i]];
  }
  for (std::size_t j = 0; j < out.values.size(); ++j) out.values[j] /= copies[j];
  return out;
}

// The solver's global ids (int32 or int64) as the 64-bit keys core::set_part_* take.
std::vector<std::int64_t> global_ids(const core::ArrayView& ids) {
  std::vector<std::int64_t> out(static_cast<std::size_t>(ids.count));
  for (std::int64_t i = 0; i < ids.count; ++i) out[i] = ids.as_int(i);
  return out;
}

nlohmann::json status_json(const core::Status& s) {
  return {{"code", std::string(core::code_name(s.code))}, {"message", s.message}};
}

}  // namespace

// Per-phase times and results of one step, for its log line.
struct Adaptor::StepReport {
  double tf_s = 0.0, check_s = 0.0, mesh_s = 0.0, scalars_s = 0.0, render_s = 0.0, write_s = 0.0, save_s = 0.0;
  bool mesh_setup = false;
  vk::RenderStats render;
  std::vector<std::filesystem::path> images;
};

Adaptor::StepRender Adaptor::step_renderer(Mode mode) {
  switch (mode) {
    case Mode::node: return &Adaptor::render_nodes;
    case Mode::cell: return &Adaptor::render_cells;
  }
  return nullptr;
}

core::Result<std::unique_ptr<Adaptor>> Adaptor::create(Options options, Ranks* ranks) {
  std::unique_ptr<Adaptor> a(new Adaptor(std::move(options)));
  if (ranks == nullptr) a->own_ranks_ = Ranks::serial();
  a->ranks_ = ranks != nullptr ? ranks : a->own_ranks_.get();
  const core::Status opened = a->open();
  if (a->partitioned()) {
    PBVR_TRY(a->share_tf_source(opened));
  } else {
    PBVR_TRY(opened);
  }
  const Options& o = a->options_;
  if (!a->partitioned() && a->tf_source_->is_file() && o.steering_interval_s) {
    Adaptor* self = a.get();
    a->watcher_ = std::make_unique<Watcher>(std::chrono::duration<double>(*o.steering_interval_s), [self] { (void)self->steer(); });
  }
  return a;
}

// What create does on each rank on its own: options, template, field, the TF and the outputs
// (rank 0's), the device.
core::Status Adaptor::open() {
  const Options& o = options_;
  PBVR_TRY(check_options(o));
  if (o.save_data && ranks_->size() > 1) {
    return error(Code::unsupported, "save_data writes one mesh per step, and under a communicator of more than one rank each holds a piece only");
  }
  render_step_ = step_renderer(o.mode);
  PBVR_ASSIGN_OR_RETURN(FileTemplate file_template, FileTemplate::parse(o.file_template));
  template_ = std::move(file_template);
  if (o.field) {
    PBVR_ASSIGN_OR_RETURN(field_, core::parse_field_selector(*o.field));
    field_given_ = true;
  }
  if (ranks_->root()) {
    PBVR_ASSIGN_OR_RETURN(TfSource tf, TfSource::open(o.tf));
    tf_source_ = std::move(tf);
    PBVR_ASSIGN_OR_RETURN(RunOutputs outputs, RunOutputs::open(o.output_dir, o.png, o.exr, o.overwrite));
    outputs_ = std::move(outputs);
  }
  PBVR_ASSIGN_OR_RETURN(device_, vk::create_device({.selector = o.device, .validation = o.validation}));
  if (ranks_->size() > 1 && o.mode == Mode::cell) {
    // The particle budget compares the whole mesh's expected particles with max_particles.
    options_.cells.sum_over_ranks = [this](double value) { return ranks_->sum(core::Status::success(), value); };
  }
  return core::Status::success();
}

// Under a communicator: every rank's open agreed on, then rank 0's TF (its file's text) copied to
// the others, which never read the file.
core::Status Adaptor::share_tf_source(const core::Status& local) {
  std::string text = ranks_->root() && tf_source_->is_file() ? "F" + tf_source_->text() : std::string();
  PBVR_TRY(ranks_->broadcast(local, text));
  core::Status replicated = core::Status::success();
  if (!ranks_->root()) {
    auto replica = TfSource::replica(options_.tf, text.empty() ? std::nullopt : std::optional<std::string>(text.substr(1)));
    if (replica.ok()) tf_source_ = std::move(replica).value();
    replicated = replica.status();
  }
  return ranks_->agree(replicated);
}

Adaptor::~Adaptor() { watcher_.reset(); }

core::Status Adaptor::fault(Phase phase) const { return options_.fault ? options_.fault(phase) : core::Status::success(); }

void Adaptor::record_error(const core::Status& status) {
  std::lock_guard lock(error_mutex_);
  last_error_ = status.message;
}

std::string Adaptor::last_error() const {
  std::lock_guard lock(error_mutex_);
  return last_error_;
}

bool Adaptor::disabled() const {
  std::lock_guard lock(mutex_);
  return stats_.disabled;
}

Stats Adaptor::stats() const {
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.validation_messages = device_ ? device_->validation_messages() : 0;
  return s;
}

std::string Adaptor::device_name() const {
  std::lock_guard lock(mutex_);
  return device_ ? device_->info.name : std::string();
}

bool Adaptor::run_watcher_check(std::chrono::milliseconds timeout) { return watcher_ && watcher_->check_now(timeout); }

void Adaptor::forget_device_state(const core::Status& status) {
  // A lost device cannot be used again; after an allocation failure the renderer's buffers are
  // in doubt. Either way the next step sets the mesh up anew (and makes a new device).
  if (status.code != Code::device_error && status.code != Code::out_of_memory) return;
  renderer_.reset();
  cell_renderer_.reset();
  topology_version_.reset();
  if (status.code == Code::device_error) device_.reset();
}

core::Status Adaptor::log(const nlohmann::json& line) { return ranks_->root() ? outputs_->log(line.dump()) : core::Status::success(); }

core::Status Adaptor::execute(const StepInput& step) {
  std::lock_guard lock(mutex_);
  if (stats_.disabled) return error(Code::unsupported, cat("rendering is disabled: ", last_error()));
  ++stats_.steps;
  ranks_->begin_operation();
  const auto started = Clock::now();
  const bool first_step = !camera_;
  StepReport report;
  core::Status status;
  try {
    status = run_step(step, report);
    if (status.ok()) status = log_step(step, report, since(started));
  } catch (const std::bad_alloc&) {
    status = error(Code::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    status = error(Code::internal, e.what());
  }
  // A rank that threw still meets the others at their next agreement.
  status = ranks_->agree(status);
  if (status.ok()) {
    consecutive_failures_ = 0;
    return status;
  }
  if (first_step) camera_.reset();
  return fail_step_locked(step.cycle, std::move(status));
}

core::Status Adaptor::fail_step(std::int64_t cycle, core::Status status) {
  std::lock_guard lock(mutex_);
  if (stats_.disabled) return error(Code::unsupported, cat("rendering is disabled: ", last_error()));
  ++stats_.steps;
  ranks_->begin_operation();
  // Where the other ranks agree on their step's set-up (prepare_step).
  return fail_step_locked(cycle, ranks_->agree(status));
}

core::Status Adaptor::fail_step_locked(std::int64_t cycle, core::Status status) {
  status = error(status.code, core::DataLoc{.step = cycle}, status.message);
  ++stats_.failures;
  ++consecutive_failures_;
  forget_device_state(status);
  (void)log({{"event", "error"}, {"cycle", cycle}, {"error", status_json(status)}});
  if (consecutive_failures_ >= options_.max_failures) {
    stats_.disabled = true;
    status.message = cat(status.message, "; rendering disabled after ", consecutive_failures_, " failed steps in a row");
    (void)log({{"event", "disabled"}, {"cycle", cycle}, {"failures", consecutive_failures_}, {"error", status_json(status)}});
  }
  record_error(status);
  return status;
}

core::Result<core::ScalarField> Adaptor::step_scalar(const core::MeshView& mesh) const {
  core::FieldSelector selector = field_;
  if (!field_given_ && !camera_) {
    const core::FieldView* first = core::default_field(mesh);
    if (first == nullptr) return error(Code::invalid_argument, "the mesh has no fields to render");
    selector = {first->name, core::FieldSelector::kMagnitude};
  }
  return core::select_scalar(mesh, selector);
}

// This rank's own work before the step's first collective: the mesh checked, set up or its
// scalar updated. Exceptions become the status, which the ranks then agree on.
core::Status Adaptor::prepare_step(const StepInput& step, StepReport& report, core::ScalarField& scalar) {
  try {
    auto t = Clock::now();
    const core::MeshView& mesh = step.mesh;
    const bool same_topology = topology_version_ && *topology_version_ == step.topology_version;
    if (same_topology) {
      if (mesh.node_count != node_count_ || mesh.cell_count != cell_count_) {
        return error(Code::invalid_argument, cat("topology_version ", step.topology_version, " was kept, but the mesh went from ",
                                                 node_count_, " nodes and ", cell_count_, " cells to ", mesh.node_count, " and ",
                                                 mesh.cell_count, "; change the version with the mesh"));
      }
      PBVR_TRY(core::check_fields(mesh));
    } else {
      PBVR_TRY(core::check_structure(mesh));
    }
    PBVR_ASSIGN_OR_RETURN(scalar, step_scalar(mesh));
    report.check_s = since(t);

    t = Clock::now();
    if (!same_topology) {
      PBVR_TRY(fault(Phase::mesh_setup));
      PBVR_TRY(setup_topology(step, scalar));
      report.mesh_setup = true;
      report.mesh_s = since(t);
      return core::Status::success();
    }
    PBVR_TRY(fault(Phase::scalars));
    if (renderer_) {
      PBVR_TRY(core::set_node_scalars(particles_, merge_map_ ? merged_scalar(scalar, *merge_map_) : scalar));
      PBVR_TRY(renderer_->update_nodes(particles_));
    }
    if (cell_renderer_) {
      PBVR_TRY(core::set_cell_scalars(cell_particles_, scalar));
      PBVR_TRY(cell_renderer_->update_scalars(cell_particles_));
    }
    ++stats_.scalar_updates;
    report.scalars_s = since(t);
    return core::Status::success();
  } catch (const std::bad_alloc&) {
    return error(Code::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    return error(Code::internal, e.what());
  }
}

core::Status Adaptor::run_step(const StepInput& step, StepReport& report) {
  core::ScalarField scalar;
  PBVR_TRY(ranks_->agree(prepare_step(step, report, scalar)));

  auto t = Clock::now();
  bool tf_changed = false;
  core::Status rejected;
  PBVR_TRY(sync_tf(tf_changed, rejected));
  // A bad TF file does not fail the step: the step renders with the TF it had.
  if (!rejected.ok()) (void)log({{"event", "tf_rejected"}, {"cycle", step.cycle}, {"error", status_json(rejected)}});
  report.tf_s = since(t);
  if (!camera_) PBVR_TRY(fix_run_settings(step.mesh, scalar));

  t = Clock::now();
  PBVR_TRY(fault(Phase::render));
  ranks_->reset_stats();
  PBVR_ASSIGN_OR_RETURN(core::Image image, ranks_->gather((this->*render_step_)(report.render)));
  ++stats_.renders;
  report.render_s = since(t);

  t = Clock::now();
  const std::string name = template_->format(step.cycle, step.time);
  const auto write = [&]() -> core::Status {
    PBVR_TRY(fault(Phase::write));
    if (!ranks_->root()) return core::Status::success();
    PBVR_ASSIGN_OR_RETURN(report.images, write_images(image, name));
    return outputs_->add_row(step.time, step.cycle, field_.to_string(), tf_name_, report.images);
  };
  PBVR_TRY(ranks_->agree(write()));
  report.write_s = since(t);
  if (options_.save_data) {
    t = Clock::now();
    PBVR_TRY(outputs_->save_step(step.mesh, step.time, name));
    report.save_s = since(t);
  }
  last_cycle_ = step.cycle;
  last_time_ = step.time;
  return core::Status::success();
}

// The first step fixes what makes images of the run comparable, from every rank's piece: the
// camera from the bounds, dt from the mean edge length (an exact sum, so the same on any number
// of ranks), the field and the TF's range.
core::Status Adaptor::fix_run_settings(const core::MeshView& mesh, const core::ScalarField& scalar) {
  const core::Bounds local = core::bounds(mesh);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const bool has_values = scalar.nan_count < static_cast<std::int64_t>(scalar.values.size());
  // Minima of: the bounds' lo, -hi, the range's min, -max, -(longest edge's exponent).
  std::array<double, 9> lows = {kInf, kInf, kInf, kInf, kInf, kInf, has_values ? scalar.min : kInf, has_values ? -scalar.max : kInf,
                                options_.dt ? kInf : -static_cast<double>(core::longest_edge_exponent(mesh))};
  if (!local.empty) {
    for (int a = 0; a < 3; ++a) {
      lows[a] = local.lo[a];
      lows[3 + a] = -local.hi[a];
    }
  }
  PBVR_TRY(ranks_->reduce(core::Status::success(), lows, Reduction::min));
  if (lows[0] > -lows[3]) return error(Code::invalid_argument, "the mesh has no nodes on any rank");
  core::Bounds box;
  box.extend(glm::dvec3(lows[0], lows[1], lows[2]));
  box.extend(glm::dvec3(-lows[3], -lows[4], -lows[5]));
  PBVR_ASSIGN_OR_RETURN(camera_, core::scene_camera(box, options_.width, options_.height, options_.camera));
  if (options_.dt) {
    dt_ = *options_.dt;
  } else {
    const int exponent = static_cast<int>(-lows[8]);
    const core::EdgeLengthSum local_sum = core::edge_length_sum(mesh, exponent);
    std::array<std::uint64_t, 5> words = {local_sum.limbs[0], local_sum.limbs[1], local_sum.limbs[2], local_sum.limbs[3], local_sum.edges};
    PBVR_TRY(ranks_->reduce(core::Status::success(), words, Reduction::sum));
    dt_ = core::mean_edge_length(core::EdgeLengthSum{{words[0], words[1], words[2], words[3]}, words[4]}, exponent);
  }
  if (!(dt_ > 0.0)) return error(Code::invalid_argument, "the mesh has no edges to take dt from; set the dt option");
  if (!field_given_) {
    const core::FieldView* first = core::default_field(mesh);
    if (first == nullptr) return error(Code::invalid_argument, "the mesh has no fields to render");
    field_ = {first->name, core::FieldSelector::kMagnitude};
  }
  first_range_.min = lows[6] <= -lows[7] ? lows[6] : 0.0;
  first_range_.max = lows[6] <= -lows[7] ? -lows[7] : 0.0;
  return apply_tf(tf_source_->current());
}

// The step's log line (rank 0 writes it): per-phase times as the maximum over the ranks (what the
// solver waits for) and, on more than one rank, their mean; counters summed.
core::Status Adaptor::log_step(const StepInput& step, const StepReport& report, double total_s) {
  static constexpr const char* kPhases[] = {"tf_check", "mesh_check", "mesh_setup", "scalars", "render", "write", "save_data"};
  const double times[] = {report.tf_s, report.check_s, report.mesh_s, report.scalars_s, report.render_s, report.write_s, report.save_s};
  constexpr std::size_t kCount = std::size(kPhases);
  std::array<double, kCount + 2> max{}, mean{};
  std::copy(std::begin(times), std::end(times), max.begin());
  max[kCount] = total_s;
  max[kCount + 1] = step.solver_step_s;
  mean = max;
  PBVR_TRY(ranks_->reduce(core::Status::success(), max, Reduction::max));
  PBVR_TRY(ranks_->reduce(core::Status::success(), mean, Reduction::sum));
  for (double& m : mean) m /= ranks_->size();
  PBVR_ASSIGN_OR_RETURN(const std::uint64_t drawn, ranks_->sum(core::Status::success(), report.render.drawn));
  const auto phases = [&](const auto& values) {
    nlohmann::json j;
    for (std::size_t k = 0; k < kCount; ++k) j[kPhases[k]] = values[k];
    return j;
  };
  const double solver_s = max[kCount + 1];
  nlohmann::json line = {
      {"event", "step"}, {"mode", options_.mode == Mode::node ? "node" : "cell"}, {"cycle", step.cycle}, {"time", step.time},
      {"mesh_setup", report.mesh_setup}, {"phases_s", phases(max)}, {"total_s", max[kCount]}, {"solver_step_s", solver_s},
      // pbvr's time as a share of the solver's step: what in situ rendering costs the run.
      {"render_share", solver_s > 0.0 ? nlohmann::json(max[kCount] / solver_s) : nlohmann::json()},
      {"repetitions", report.render.repetitions}, {"particles_drawn", drawn}, {"tf", tf_name_}};
  if (ranks_->size() > 1) {
    line["ranks"] = ranks_->size();
    line["phases_mean_s"] = phases(mean);
    line["total_mean_s"] = mean[kCount];
    const CompositeStats& c = ranks_->stats();
    line["composite"] = {{"passes", c.passes}, {"sample_bytes_rank0", c.sample_bytes}, {"composite_s_rank0", c.composite_s},
                         {"gather_s_rank0", c.gather_s}};
  }
  for (const auto& image : report.images) line["images"].push_back(image.string());
  return ranks_->agree(log(line));
}
core::Status Adaptor::setup_topology(const StepInput& step, const core::ScalarField& scalar) {
  topology_version_.reset();
  renderer_.reset();
  cell_renderer_.reset();
  core::MeshView geometry = step.mesh;
  geometry.fields.clear();
  for (const auto& [ids, count, what] : {std::tuple{step.global_node_ids, step.mesh.node_count, "global_node_ids"},
                                         std::tuple{step.global_cell_ids, step.mesh.cell_count, "global_cell_ids"},
                                         std::tuple{step.node_owner, step.mesh.node_count, "node_owner"}}) {
    if (!ids.empty() && ids.count != count) {
      return error(Code::invalid_argument, cat(what, " has ", ids.count, " entries, the mesh has ", count));
    }
  }
  // Alone, another rank's cells are dropped; over ranks they complete this rank's node volumes.
  core::Mesh without_ghosts;
  if (!partitioned() && has_ghost_cells(geometry)) {
    without_ghosts = drop_ghost_cells(geometry);
    geometry = without_ghosts.view();
  }
  if (!device_) {
    PBVR_ASSIGN_OR_RETURN(device_, vk::create_device({.selector = options_.device, .validation = options_.validation}));
  }
  if (options_.mode == Mode::cell) {
    // Cell particles need no shared nodes: the cells as the solver has them, its scalar as is.
    auto cells = core::build_cell_particles(geometry, scalar);
    if (!cells.ok()) return error(cells.status().code, core::DataLoc{.field = field_.name}, cells.status().message);
    cell_particles_ = std::move(cells).value();
    if (partitioned() && !step.global_cell_ids.empty()) {
      PBVR_TRY(core::set_part_keys(cell_particles_, global_ids(step.global_cell_ids)));
    }
    PBVR_ASSIGN_OR_RETURN(cell_renderer_, vk::CellRenderer::create(*device_, cell_particles_));
    if (camera_) PBVR_TRY(cell_renderer_->set_transfer_function(table_));
  }
  if (options_.mode == Mode::node || scalar.association == core::Association::node) {
    PBVR_TRY(setup_node_particles(geometry, scalar, step));
  }
  node_count_ = step.mesh.node_count;
  cell_count_ = step.mesh.cell_count;
  topology_version_ = step.topology_version;
  ++stats_.mesh_setups;
  return core::Status::success();
}

// Over ranks: which of this rank's nodes it draws. The solver's node_owner when given; else, with
// ghost cells, the rank that has the node's lowest-global-id cell as its own (the rule of
// core::node_owners, so every rank decides alike); with no ghost cells every rank draws its nodes,
// each with the volume of its own cells around them.
core::Result<std::vector<std::uint8_t>> Adaptor::owned_nodes(const StepInput& step) const {
  const core::MeshView& mesh = step.mesh;
  std::vector<std::uint8_t> owned(static_cast<std::size_t>(mesh.node_count), 1);
  if (!step.node_owner.empty()) {
    for (std::int64_t i = 0; i < mesh.node_count; ++i) {
      const std::int64_t owner = step.node_owner.as_int(i);
      if (owner < 0 || owner >= ranks_->size()) {
        return error(Code::invalid_argument, core::DataLoc{.node = i},
                     cat("node_owner ", owner, " is not a rank of the communicator (0 .. ", ranks_->size() - 1, ")"));
      }
      owned[i] = owner == ranks_->rank();
    }
    return owned;
  }
  if (!has_ghost_cells(mesh)) return owned;
  if (step.global_cell_ids.empty()) {
    return error(Code::invalid_argument, "the mesh has ghost cells but neither node_owner nor global_cell_ids: give one, so that the "
                                         "nodes shared with another rank are drawn by one rank only");
  }
  std::vector<std::int64_t> lowest(owned.size(), std::numeric_limits<std::int64_t>::max());
  std::array<std::int64_t, core::kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const std::int64_t id = step.global_cell_ids.as_int(e);
    const int n = mesh.cell_nodes(e, ids);
    for (int c = 0; c < n; ++c) {
      if (id < lowest[ids[c]]) {
        lowest[ids[c]] = id;
        owned[ids[c]] = !mesh.is_ghost(e);
      }
    }
  }
  return owned;
}

core::Status Adaptor::setup_node_particles(core::MeshView geometry, const core::ScalarField& scalar, const StepInput& step) {
  std::vector<std::uint8_t> owned;
  std::vector<std::int64_t> keys;
  if (partitioned()) {
    PBVR_ASSIGN_OR_RETURN(owned, owned_nodes(step));
    keys = step.global_node_ids.empty() ? std::vector<std::int64_t>() : global_ids(step.global_node_ids);
    if (keys.empty()) {
      keys.resize(owned.size());
      std::iota(keys.begin(), keys.end(), std::int64_t{0});
    }
  }
  // Node particles need shared nodes; solvers that store each element with its own nodes (MFEM's
  // discontinuous output, for one) get theirs merged, as pbvr render does.
  PBVR_ASSIGN_OR_RETURN(std::optional<core::MergeResult> merged,
                        core::merge_if_coincident(geometry, core::default_merge_tolerance(geometry)));
  merge_map_.reset();
  if (merged) {
    geometry = merged->mesh.view();
    merge_map_ = std::move(merged->map);
    if (partitioned()) {
      // A merged node is drawn when a copy is, with the lowest key of its copies.
      std::vector<std::uint8_t> merged_owned(static_cast<std::size_t>(merge_map_->unique_count), 0);
      std::vector<std::int64_t> merged_keys(merged_owned.size(), std::numeric_limits<std::int64_t>::max());
      for (std::size_t i = 0; i < owned.size(); ++i) {
        const auto j = static_cast<std::size_t>(merge_map_->new_id[i]);
        merged_owned[j] |= owned[i];
        merged_keys[j] = std::min(merged_keys[j], keys[i]);
      }
      owned = std::move(merged_owned);
      keys = std::move(merged_keys);
    }
  }
  const core::ScalarField& node_scalar = merge_map_ ? merged_scalar(scalar, *merge_map_) : scalar;
  // A node's volume and its cell shares are sums and lists over its cells in mesh order: over
  // ranks, in global order, so that they come out of the operations one rank does.
  core::Mesh sorted;
  if (partitioned() && !step.global_cell_ids.empty()) {
    const std::vector<std::int64_t> order = global_cell_order(step.global_cell_ids);
    if (!order.empty()) {
      sorted = copy_cells(geometry, order);
      geometry = sorted.view();
    }
  }
  auto particles = core::build_node_particles(geometry, node_scalar, core::NodeVolume::dual, false);
  if (!particles.ok()) return error(particles.status().code, core::DataLoc{.field = field_.name}, particles.status().message);
  particles_ = std::move(particles).value();
  if (partitioned()) PBVR_TRY(core::set_part_ownership(particles_, keys, owned));
  PBVR_ASSIGN_OR_RETURN(renderer_, vk::NodeRenderer::create(*device_, particles_));
  core::release_upload_only(particles_);  // later steps update the node records only
  if (camera_) PBVR_TRY(renderer_->set_transfer_function(table_));
  return core::Status::success();
}

core::Status Adaptor::apply_tf(const core::TransferFunction& tf) {
  PBVR_ASSIGN_OR_RETURN(core::TransferFunction fitted,
                        core::fit_transfer_function(tf, tf_source_->builtin(), options_.range, first_range_, field_.to_string()));
  fitted.convention = options_.colors;
  table_ = core::tabulate(fitted);
  tf_name_ = fitted.name;
  if (renderer_) PBVR_TRY(renderer_->set_transfer_function(table_));
  return cell_renderer_ ? cell_renderer_->set_transfer_function(table_) : core::Status::success();
}

// A changed TF file, applied. Alone, the file is polled here; over ranks rank 0 polls it and
// broadcasts what it found (collective): the new text, which every other rank parses, or why the
// file was rejected. A torn or invalid file keeps the TF and comes back in `rejected`.
core::Status Adaptor::sync_tf(bool& changed, core::Status& rejected) {
  std::string news;  // rank 0's: "T" and the new TF's text, "E" and why the file was rejected, or nothing
  if (ranks_->root()) {
    auto polled = tf_source_->poll();
    if (!polled.ok()) news = "E" + polled.status().message;
    else if (polled->has_value()) news = "T" + tf_source_->text();
  }
  if (partitioned()) PBVR_TRY(ranks_->broadcast(core::Status::success(), news));
  if (news.empty()) return core::Status::success();
  if (news[0] == 'E') {
    rejected = error(Code::invalid_argument, news.substr(1));
    record_error(rejected);
    return core::Status::success();
  }
  if (!ranks_->root()) PBVR_TRY(tf_source_->adopt(news.substr(1)));
  changed = true;
  ++stats_.tf_changes;
  // Before the first step there is no range to fit it to yet: the first step applies it.
  if (camera_) PBVR_TRY(apply_tf(tf_source_->current()));
  return log({{"event", "tf_change"}, {"revision", tf_source_->revision()}, {"tf", tf_source_->current().name}});
}

vk::RenderOptions Adaptor::render_options() const {
  vk::RenderOptions r;
  r.repetitions = options_.repetitions;
  r.subpixel_level = options_.subpixel_level;
  r.seed = options_.seed;
  r.dt = dt_;
  r.background = options_.background;
  r.node_tf_at_particle = options_.node_tf_at_particle;
  r.time_budget_s = options_.time_budget_s;
  ranks_->attach(r, options_.height);
  return r;
}

core::Result<core::Image> Adaptor::render_nodes(vk::RenderStats& stats) { return renderer_->render(*camera_, render_options(), &stats); }

core::Result<core::Image> Adaptor::render_cells(vk::RenderStats& stats) {
  vk::CellRenderStats cell_stats;
  auto image = cell_renderer_->render(*camera_, render_options(), options_.cells, &cell_stats);
  stats = cell_stats;
  return image;
}

core::Result<std::vector<std::filesystem::path>> Adaptor::write_images(const core::Image& image, const std::string& name) {
  std::vector<std::filesystem::path> files;
  if (outputs_->png()) files.push_back(outputs_->image_path(name, ".png"));
  if (outputs_->exr()) files.push_back(outputs_->image_path(name, ".exr"));
  for (const auto& f : files) PBVR_TRY(core::write_image(image, f, options_.overwrite, options_.colors));
  return files;
}

core::Status Adaptor::steer() {
  std::lock_guard lock(mutex_);
  // Said once, when it happened; the watcher keeps asking and must not repeat it.
  if (stats_.disabled) return error(Code::unsupported, "rendering is disabled");
  ranks_->begin_operation();
  core::Status status;
  try {
    status = steer_locked();
  } catch (const std::bad_alloc&) {
    status = error(Code::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    status = error(Code::internal, e.what());
  }
  status = ranks_->agree(status);
  if (!status.ok()) {
    forget_device_state(status);
    record_error(status);
    (void)log({{"event", "steer_error"}, {"error", status_json(status)}});
  }
  return status;
}

core::Status Adaptor::steer_locked() {
  bool changed = false;
  core::Status rejected;
  PBVR_TRY(sync_tf(changed, rejected));
  PBVR_TRY(rejected);
  if (!changed || !last_cycle_ || (!renderer_ && !cell_renderer_)) return core::Status::success();
  // The cheap recompute of the patent: the latest step's node particles under the new TF, now,
  // without waiting for the solver (cell particles only for a cell field, which has no nodes).
  const auto started = Clock::now();
  vk::RenderStats stats;
  ranks_->reset_stats();
  PBVR_ASSIGN_OR_RETURN(const core::Image image, ranks_->gather(renderer_ ? render_nodes(stats) : render_cells(stats)));
  const double render_s = since(started);
  const std::string name = cat(template_->format(*last_cycle_, last_time_), "_tf", tf_source_->revision());
  std::vector<std::filesystem::path> images;
  const auto write = [&]() -> core::Status {
    if (!ranks_->root()) return core::Status::success();
    PBVR_ASSIGN_OR_RETURN(images, write_images(image, name));
    return outputs_->add_row(last_time_, *last_cycle_, field_.to_string(), tf_name_, images);
  };
  PBVR_TRY(ranks_->agree(write()));
  ++stats_.steering_renders;
  nlohmann::json line = {{"event", "steer"},          {"mode", renderer_ ? "node" : "cell"},
                         {"cycle", *last_cycle_},     {"revision", tf_source_->revision()},
                         {"tf", tf_name_},            {"render_s", render_s},  {"total_s", since(started)},
                         {"repetitions", stats.repetitions}};
  for (const auto& image_path : images) line["images"].push_back(image_path.string());
  return log(line);
}

}  // namespace pbvr::insitu
