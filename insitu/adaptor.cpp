#include "insitu/adaptor.h"

#include <array>
#include <new>

#include <nlohmann/json.hpp>

#include "core/geometry/geometry.h"
#include "core/image/scene_setup.h"
#include "core/mesh/validate.h"

namespace pbvr::insitu {

namespace {

using Clock = std::chrono::steady_clock;
using core::cat;
using core::Code;
using core::error;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The solver's geometry without the cells marked DUPLICATECELL (another rank owns them); node
// numbering is kept, so the solver's node fields still apply.
core::Mesh drop_ghost_cells(const core::MeshView& view) {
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
  for (std::int64_t e = 0; e < view.cell_count; ++e) {
    if (view.is_ghost(e)) continue;
    const int n = view.cell_nodes(e, ids);
    m.add_cell(view.cell_type(e), std::span<const std::int64_t>(ids.data(), n));
  }
  return m;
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

core::Result<std::unique_ptr<Adaptor>> Adaptor::create(Options options) {
  PBVR_TRY(check_options(options));
  std::unique_ptr<Adaptor> a(new Adaptor(std::move(options)));
  const Options& o = a->options_;
  a->render_step_ = step_renderer(o.mode);
  PBVR_ASSIGN_OR_RETURN(FileTemplate file_template, FileTemplate::parse(o.file_template));
  a->template_ = std::move(file_template);
  if (o.field) {
    PBVR_ASSIGN_OR_RETURN(a->field_, core::parse_field_selector(*o.field));
    a->field_given_ = true;
  }
  PBVR_ASSIGN_OR_RETURN(TfSource tf, TfSource::open(o.tf));
  a->tf_source_ = std::move(tf);
  PBVR_ASSIGN_OR_RETURN(RunOutputs outputs, RunOutputs::open(o.output_dir, o.png, o.exr, o.overwrite));
  a->outputs_ = std::move(outputs);
  PBVR_ASSIGN_OR_RETURN(a->device_, vk::create_device({.selector = o.device, .validation = o.validation}));
  if (a->tf_source_->is_file() && o.steering_interval_s) {
    Adaptor* self = a.get();
    a->watcher_ = std::make_unique<Watcher>(std::chrono::duration<double>(*o.steering_interval_s), [self] { (void)self->steer(); });
  }
  return a;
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

core::Status Adaptor::execute(const StepInput& step) {
  std::lock_guard lock(mutex_);
  if (stats_.disabled) return error(Code::unsupported, cat("rendering is disabled: ", last_error()));
  ++stats_.steps;
  const auto started = Clock::now();
  const bool first_step = !camera_;
  StepReport report;
  core::Status status;
  try {
    status = run_step(step, report);
  } catch (const std::bad_alloc&) {
    status = error(Code::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    status = error(Code::internal, e.what());
  }
  const double total_s = since(started);
  if (status.ok()) {
    consecutive_failures_ = 0;
    nlohmann::json line = {
        {"event", "step"}, {"mode", options_.mode == Mode::node ? "node" : "cell"}, {"cycle", step.cycle}, {"time", step.time}, {"mesh_setup", report.mesh_setup},
        {"phases_s", {{"tf_check", report.tf_s}, {"mesh_check", report.check_s}, {"mesh_setup", report.mesh_s},
                      {"scalars", report.scalars_s}, {"render", report.render_s}, {"write", report.write_s},
                      {"save_data", report.save_s}}},
        {"total_s", total_s},
        {"solver_step_s", step.solver_step_s},
        // pbvr's time as a share of the solver's step: what in situ rendering costs the run.
        {"render_share", step.solver_step_s > 0.0 ? nlohmann::json(total_s / step.solver_step_s) : nlohmann::json()},
        {"repetitions", report.render.repetitions},
        {"particles_drawn", report.render.drawn},
        {"tf", tf_name_}};
    for (const auto& image : report.images) line["images"].push_back(image.string());
    status = outputs_->log(line.dump());
    if (status.ok()) return status;
  }
  if (first_step) camera_.reset();
  return fail_step_locked(step.cycle, std::move(status));
}

core::Status Adaptor::fail_step(std::int64_t cycle, core::Status status) {
  std::lock_guard lock(mutex_);
  if (stats_.disabled) return error(Code::unsupported, cat("rendering is disabled: ", last_error()));
  ++stats_.steps;
  return fail_step_locked(cycle, std::move(status));
}

core::Status Adaptor::fail_step_locked(std::int64_t cycle, core::Status status) {
  status = error(status.code, core::DataLoc{.step = cycle}, status.message);
  ++stats_.failures;
  ++consecutive_failures_;
  forget_device_state(status);
  (void)outputs_->log(nlohmann::json{{"event", "error"}, {"cycle", cycle}, {"error", status_json(status)}}.dump());
  if (consecutive_failures_ >= options_.max_failures) {
    stats_.disabled = true;
    status.message = cat(status.message, "; rendering disabled after ", consecutive_failures_, " failed steps in a row");
    (void)outputs_->log(nlohmann::json{{"event", "disabled"}, {"cycle", cycle}, {"failures", consecutive_failures_},
                                       {"error", status_json(status)}}.dump());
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

core::Status Adaptor::run_step(const StepInput& step, StepReport& report) {
  auto t = Clock::now();
  bool tf_changed = false;
  if (auto s = poll_tf(tf_changed); !s.ok()) {
    // A bad TF file does not fail the step: the step renders with the TF it had.
    record_error(s);
    (void)outputs_->log(nlohmann::json{{"event", "tf_rejected"}, {"cycle", step.cycle}, {"error", status_json(s)}}.dump());
  }
  report.tf_s = since(t);

  t = Clock::now();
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
  PBVR_ASSIGN_OR_RETURN(core::ScalarField scalar, step_scalar(mesh));
  report.check_s = since(t);

  t = Clock::now();
  if (!same_topology) {
    PBVR_TRY(fault(Phase::mesh_setup));
    PBVR_TRY(setup_topology(step, scalar));
    report.mesh_setup = true;
    report.mesh_s = since(t);
  } else {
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
  }
  if (!camera_) {
    // The first step fixes what makes images of the run comparable.
    PBVR_ASSIGN_OR_RETURN(camera_, core::scene_camera(core::bounds(mesh), options_.width, options_.height, options_.camera));
    dt_ = options_.dt ? *options_.dt : core::mean_edge_length(mesh);
    if (!(dt_ > 0.0)) return error(Code::invalid_argument, "the mesh has no edges to take dt from; set the dt option");
    if (!field_given_) field_ = {core::default_field(mesh)->name, core::FieldSelector::kMagnitude};
    first_range_.min = scalar.min;
    first_range_.max = scalar.max;
    PBVR_TRY(apply_tf(tf_source_->current()));
  }

  t = Clock::now();
  PBVR_TRY(fault(Phase::render));
  PBVR_ASSIGN_OR_RETURN(core::Image image, (this->*render_step_)(report.render));
  ++stats_.renders;
  report.render_s = since(t);

  t = Clock::now();
  PBVR_TRY(fault(Phase::write));
  const std::string name = template_->format(step.cycle, step.time);
  PBVR_ASSIGN_OR_RETURN(report.images, write_images(image, name));
  PBVR_TRY(outputs_->add_row(step.time, step.cycle, field_.to_string(), tf_name_, report.images));
  report.write_s = since(t);
  if (options_.save_data) {
    t = Clock::now();
    PBVR_TRY(outputs_->save_step(mesh, step.time, name));
    report.save_s = since(t);
  }
  last_cycle_ = step.cycle;
  last_time_ = step.time;
  return core::Status::success();
}

core::Status Adaptor::setup_topology(const StepInput& step, const core::ScalarField& scalar) {
  topology_version_.reset();
  renderer_.reset();
  cell_renderer_.reset();
  core::MeshView geometry = step.mesh;
  geometry.fields.clear();
  core::Mesh without_ghosts;
  if (has_ghost_cells(geometry)) {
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
    PBVR_ASSIGN_OR_RETURN(cell_renderer_, vk::CellRenderer::create(*device_, cell_particles_));
    if (camera_) PBVR_TRY(cell_renderer_->set_transfer_function(table_));
  }
  if (options_.mode == Mode::node || scalar.association == core::Association::node) PBVR_TRY(setup_node_particles(geometry, scalar));
  if (!step.node_owner.empty() && step.node_owner.count != step.mesh.node_count) {
    return error(Code::invalid_argument, cat("node_owner has ", step.node_owner.count, " entries, the mesh has ",
                                             step.mesh.node_count, " nodes"));
  }
  node_count_ = step.mesh.node_count;
  cell_count_ = step.mesh.cell_count;
  topology_version_ = step.topology_version;
  ++stats_.mesh_setups;
  return core::Status::success();
}

core::Status Adaptor::setup_node_particles(core::MeshView geometry, const core::ScalarField& scalar) {
  // Node particles need shared nodes; solvers that store each element with its own nodes (MFEM's
  // discontinuous output, for one) get theirs merged, as pbvr render does.
  PBVR_ASSIGN_OR_RETURN(std::optional<core::MergeResult> merged,
                        core::merge_if_coincident(geometry, core::default_merge_tolerance(geometry)));
  merge_map_.reset();
  if (merged) {
    geometry = merged->mesh.view();
    merge_map_ = std::move(merged->map);
  }
  const core::ScalarField& node_scalar = merge_map_ ? merged_scalar(scalar, *merge_map_) : scalar;
  auto particles = core::build_node_particles(geometry, node_scalar, core::NodeVolume::dual, false);
  if (!particles.ok()) return error(particles.status().code, core::DataLoc{.field = field_.name}, particles.status().message);
  particles_ = std::move(particles).value();
  PBVR_ASSIGN_OR_RETURN(renderer_, vk::NodeRenderer::create(*device_, particles_));
  core::release_upload_only(particles_);  // later steps update the node records only
  if (camera_) PBVR_TRY(renderer_->set_transfer_function(table_));
  return core::Status::success();
}

core::Status Adaptor::apply_tf(const core::TransferFunction& tf) {
  PBVR_ASSIGN_OR_RETURN(const core::TransferFunction fitted,
                        core::fit_transfer_function(tf, tf_source_->builtin(), options_.range, first_range_, field_.to_string()));
  table_ = core::tabulate(fitted);
  tf_name_ = fitted.name;
  if (renderer_) PBVR_TRY(renderer_->set_transfer_function(table_));
  return cell_renderer_ ? cell_renderer_->set_transfer_function(table_) : core::Status::success();
}

core::Status Adaptor::poll_tf(bool& changed) {
  PBVR_ASSIGN_OR_RETURN(const std::optional<core::TransferFunction> tf, tf_source_->poll());
  if (!tf) return core::Status::success();
  changed = true;
  ++stats_.tf_changes;
  // Before the first step there is no range to fit it to yet: the first step applies it.
  if (camera_) PBVR_TRY(apply_tf(*tf));
  return outputs_->log(nlohmann::json{{"event", "tf_change"}, {"revision", tf_source_->revision()}, {"tf", tf->name}}.dump());
}

vk::RenderOptions Adaptor::render_options() const {
  vk::RenderOptions r;
  r.repetitions = options_.repetitions;
  r.subpixel_level = options_.subpixel_level;
  r.seed = options_.seed;
  r.dt = dt_;
  r.background = options_.background;
  r.time_budget_s = options_.time_budget_s;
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
  for (const auto& f : files) PBVR_TRY(core::write_image(image, f, options_.overwrite));
  return files;
}

core::Status Adaptor::steer() {
  std::lock_guard lock(mutex_);
  // Said once, when it happened; the watcher keeps asking and must not repeat it.
  if (stats_.disabled) return error(Code::unsupported, "rendering is disabled");
  core::Status status;
  try {
    status = steer_locked();
  } catch (const std::bad_alloc&) {
    status = error(Code::out_of_memory, "out of host memory");
  } catch (const std::exception& e) {
    status = error(Code::internal, e.what());
  }
  if (!status.ok()) {
    forget_device_state(status);
    record_error(status);
    (void)outputs_->log(nlohmann::json{{"event", "steer_error"}, {"error", status_json(status)}}.dump());
  }
  return status;
}

core::Status Adaptor::steer_locked() {
  bool changed = false;
  PBVR_TRY(poll_tf(changed));
  if (!changed || !last_cycle_ || (!renderer_ && !cell_renderer_)) return core::Status::success();
  // The cheap recompute of the patent: the latest step's node particles under the new TF, now,
  // without waiting for the solver (cell particles only for a cell field, which has no nodes).
  const auto started = Clock::now();
  vk::RenderStats stats;
  PBVR_ASSIGN_OR_RETURN(const core::Image image, renderer_ ? render_nodes(stats) : render_cells(stats));
  const double render_s = since(started);
  const std::string name = cat(template_->format(*last_cycle_, last_time_), "_tf", tf_source_->revision());
  PBVR_ASSIGN_OR_RETURN(const auto images, write_images(image, name));
  PBVR_TRY(outputs_->add_row(last_time_, *last_cycle_, field_.to_string(), tf_name_, images));
  ++stats_.steering_renders;
  nlohmann::json line = {{"event", "steer"},          {"mode", renderer_ ? "node" : "cell"},
                         {"cycle", *last_cycle_},     {"revision", tf_source_->revision()},
                         {"tf", tf_name_},            {"render_s", render_s},  {"total_s", since(started)},
                         {"repetitions", stats.repetitions}};
  for (const auto& image_path : images) line["images"].push_back(image_path.string());
  return outputs_->log(line.dump());
}

}  // namespace pbvr::insitu
