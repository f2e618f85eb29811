// pbvr replay SERIES.pvd [scene options] [--mode node|cell] [cell options] [--repetitions R] [--subpixel L] [--seed S]
//   [--steps a:b:c] [--exr] [--device SEL] -o DIR [--force]
//
// Re-renders a saved time series (pbvr's own save-data output or another tool's, e.g. MFEM's
// ParaView output) through the in-situ adaptor, the code path a solver's steps take: the first
// step fixes camera, dt and TF range; DIR gets the images, the Cinema index and the step log. A
// step whose mesh equals the previous step's keeps the topology version, so only its scalars go
// to the device. Coincident nodes are merged as pbvr render does.
//
// Batch under MPI (mpirun -np N pbvr replay ... --distribute steps): the selected steps are dealt
// round-robin to the ranks, each rendering its own through its own adaptor into DIR/rankR (a
// complete output of its steps: Cinema index, log, images). Every rank fixes camera, dt and TF
// range from the first selected step, as one rank does, so the images of all ranks match.
//
// For a series too large for one rank (mpirun -np N pbvr replay ... --distribute image): every step
// is rendered by all ranks together through one collective adaptor, each projecting a part of
// the step's mesh, and rank 0 writes DIR. A step of at least N pieces (a .pvtu's, or a .pvd
// step's parts) is split by pieces: each rank reads only its own share, and draws the nodes it
// has (interface nodes by each rank that has them, each with its own cells' volume: an image of
// the same distribution). A step of fewer pieces is read whole by every rank and split as
// mpirun pbvr render splits it (core/mesh/partition.h: ghost layer and global ids), which gives
// the one-rank image bit for bit.
#include <iostream>

#include "core/geometry/geometry.h"
#include "core/image/scene_setup.h"
#include "core/io/parse.h"
#include "core/io/readers.h"
#include "core/mesh/merge.h"
#include "core/mesh/partition.h"
#include "examples/cli/commands.h"
#include "examples/cli/mode_options.h"
#include "examples/cli/scene_options.h"
#include "insitu/adaptor.h"
#include "insitu/distributed.h"
#include "insitu/steering.h"

namespace pbvr::cli {

namespace {

using core::cat;
using core::Code;
using core::error;

// "a:b:c" as Python slices the steps 0..count-1 (b exclusive, each part optional); "a" is one step.
core::Result<std::vector<std::size_t>> parse_steps(const std::optional<std::string>& text, std::size_t count) {
  std::int64_t part[3] = {0, static_cast<std::int64_t>(count), 1};
  if (text) {
    std::vector<std::string> pieces(1);
    for (const char c : *text) {
      if (c == ':') pieces.emplace_back();
      else pieces.back() += c;
    }
    if (pieces.size() > 3) return error(Code::invalid_argument, cat("--steps: '", *text, "' is not a:b:c"));
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      if (!pieces[k].empty() && !core::io::parse_number(pieces[k], part[k])) {
        return error(Code::invalid_argument, cat("--steps: '", pieces[k], "' is not a step number"));
      }
    }
    if (pieces.size() == 1) part[1] = part[0] + 1;
  }
  if (part[0] < 0 || part[2] < 1 || part[0] >= static_cast<std::int64_t>(count)) {
    return error(Code::invalid_argument, cat("--steps: ", text.value_or(""), " selects no step of the series' ", count));
  }
  std::vector<std::size_t> steps;
  for (std::int64_t k = part[0]; k < std::min<std::int64_t>(part[1], static_cast<std::int64_t>(count)); k += part[2]) {
    steps.push_back(static_cast<std::size_t>(k));
  }
  return steps;
}

bool same_geometry(const core::Mesh& a, const core::Mesh& b) {
  return a.points.type == b.points.type && a.points.bytes == b.points.bytes && a.cell_types == b.cell_types &&
         a.offsets == b.offsets && a.connectivity == b.connectivity && a.ghost_cells == b.ghost_cells;
}

core::Result<insitu::Options> replay_options(const Args& args, const SceneOptions& scene) {
  insitu::Options o;
  PBVR_ASSIGN_OR_RETURN(const ModeChoice choice, mode_options(args, {}));
  o.mode = choice.cell ? insitu::Mode::cell : insitu::Mode::node;
  o.cells = choice.cells;
  o.node_tf_at_particle = choice.node_tf_at_particle;
  if (scene.tf_specs.size() > 1) return error(Code::invalid_argument, "replay takes one --tf (edit the file to steer)");
  if (!scene.tf_specs.empty()) o.tf = scene.tf_specs.front();
  o.output_dir = scene.output;
  o.field = scene.field;
  o.width = scene.width;
  o.height = scene.height;
  o.camera = scene.camera;
  o.range = {scene.range, scene.range_from_data};
  o.dt = scene.dt;
  o.background = scene.background;
  o.colors = scene.colors;
  o.overwrite = scene.overwrite;
  o.exr = args.has("exr");
  o.device = args.get("device").value_or("");
  PBVR_ASSIGN_OR_RETURN(o.repetitions, int_option(args, "repetitions", 16, 1, 1 << 20));
  PBVR_ASSIGN_OR_RETURN(o.subpixel_level, int_option(args, "subpixel", 1, 1, 8));
  PBVR_ASSIGN_OR_RETURN(const int seed, int_option(args, "seed", 0, 0, 2147483647));
  o.seed = static_cast<std::uint32_t>(seed);
  // A replay has no "between steps": the TF file is read at every step, no watcher thread.
  o.steering_interval_s.reset();
  // Every step is tried; only a broken series stops the replay (below).
  o.max_failures = 1 << 30;
  return o;
}

// What one rank's first step would fix (camera, dt, TF range), taken from the first selected
// step and set as options, so that ranks starting at different steps render alike.
core::Status fix_view_from(const core::Mesh& first, insitu::Options& o) {
  const core::MeshView mesh = first.view();
  PBVR_ASSIGN_OR_RETURN(const core::Camera camera, core::scene_camera(core::bounds(mesh), o.width, o.height, o.camera));
  o.camera.eye = camera.eye;
  o.camera.target = camera.target;
  o.camera.up = camera.up;
  if (camera.projection == core::Projection::orthographic) o.camera.ortho = camera.ortho_height;
  else o.camera.fovy = camera.fovy_degrees;
  if (!o.dt) o.dt = core::mean_edge_length(mesh);
  const core::FieldView* fallback = core::default_field(mesh);
  if (!o.field && fallback == nullptr) return error(Code::invalid_argument, "the first step has no fields to render");
  if (!o.field) o.field = fallback->name;
  PBVR_ASSIGN_OR_RETURN(const core::FieldSelector selector, core::parse_field_selector(*o.field));
  PBVR_ASSIGN_OR_RETURN(const core::ScalarField scalar, core::select_scalar(mesh, selector));
  PBVR_ASSIGN_OR_RETURN(const insitu::TfSource tf, insitu::TfSource::open(o.tf));
  // fit_transfer_function's rule: a range given, or the data's for built-ins and range_from_data.
  if (!o.range.range && (o.range.from_data || tf.builtin())) o.range.range = std::array<double, 2>{scalar.min, scalar.max};
  return core::Status::success();
}

// One step's mesh on this rank under --distribute image, and the arrays its StepInput borrows.
struct RankStep {
  core::Mesh mesh;                 // the share of pieces, the whole (one rank) or this rank's part
  std::optional<core::MeshPart> part;
  std::vector<std::int32_t> owners;  // the rank that draws each of the part's nodes
  core::MeshView view() const { return part ? part->mesh.view() : mesh.view(); }
  core::ArrayView ids(const std::vector<std::int64_t>& v) const {
    return {reinterpret_cast<const std::byte*>(v.data()), core::ScalarType::int64, static_cast<std::int64_t>(v.size()), 0};
  }
};

// The whole step split as pbvr render splits it: coincident nodes merged first in node mode (as
// one rank's adaptor merges them), then this rank's spatial part with its fields.
core::Status split_whole_step(RankStep& out, const insitu::Ranks& ranks, insitu::Mode mode) {
  if (mode == insitu::Mode::node) {
    PBVR_ASSIGN_OR_RETURN(std::optional<core::MergeResult> merged,
                          core::merge_if_coincident(out.mesh.view(), core::default_merge_tolerance(out.mesh.view())));
    if (merged) out.mesh = std::move(merged->mesh);
  }
  PBVR_ASSIGN_OR_RETURN(const std::vector<std::int32_t> cell_part, core::spatial_partition(out.mesh.view(), ranks.size()));
  PBVR_ASSIGN_OR_RETURN(out.part, core::extract_part(out.mesh.view(), cell_part, ranks.rank()));
  core::restrict_fields(out.mesh, *out.part);
  const std::vector<std::int32_t> owners = core::node_owners(out.mesh.view(), cell_part);
  for (const std::int64_t g : out.part->global_nodes) out.owners.push_back(owners[static_cast<std::size_t>(g)]);
  return core::Status::success();
}

}  // namespace

int run_replay(std::span<char* const> argv) {
  std::vector<OptionSpec> specs = scene_option_specs();
  for (const char* value : {"repetitions", "subpixel", "seed", "steps", "device", "distribute"}) specs.push_back({value, true});
  for (const OptionSpec& spec : mode_option_specs()) specs.push_back(spec);
  specs.push_back({"exr", false});
  auto args = parse_args(argv, specs, "replay");
  if (!args.ok()) return report_failure(args.status().message);
  if (args->has("step")) return report_failure("--step: replay takes --steps a:b:c");
  auto scene = scene_options(*args, OutputKind::directory);
  if (!scene.ok()) return report_failure(scene.status().message);
  if (!core::io::is_series(scene->input)) return report_failure(cat(scene->input.string(), ": replay reads a .pvd series"));
  auto series = core::io::read_series(scene->input);
  if (!series.ok()) return report_failure(series.status().message);
  auto steps = parse_steps(args->get("steps"), series->steps.size());
  if (!steps.ok()) return report_failure(steps.status().message);
  auto options = replay_options(*args, *scene);
  if (!options.ok()) return report_failure(options.status().message);
  const std::string distribute = args->get("distribute").value_or("steps");
  if (distribute != "steps" && distribute != "image") {
    return report_failure(cat("--distribute: '", distribute, "' is neither steps (round-robin over the ranks) nor image (every step by all ranks)"));
  }
  auto launched = insitu::Ranks::from_launcher();
  if (!launched.ok()) return report_failure(launched.status().message);
  insitu::Ranks& ranks = **launched;
  const bool by_image = distribute == "image" && ranks.size() > 1;
  if (ranks.size() > 1 && !by_image) {
    // Each rank's share, and the view one rank would fix at the first selected step.
    std::vector<std::size_t> mine;
    for (std::size_t k = static_cast<std::size_t>(ranks.rank()); k < steps->size(); k += static_cast<std::size_t>(ranks.size())) {
      mine.push_back((*steps)[k]);
    }
    auto first = core::io::read_series_step(*series, steps->front());
    core::Status fixed = first.ok() ? fix_view_from(first->mesh, *options) : first.status();
    options->output_dir /= cat("rank", ranks.rank());
    if (auto s = ranks.agree(fixed); !s.ok()) return ranks.root() ? report_failure(s.message) : 1;
    *steps = std::move(mine);
  }
  const insitu::Mode mode = options->mode;
  auto adaptor = insitu::Adaptor::create(std::move(options).value(), by_image ? &ranks : nullptr);
  if (!adaptor.ok()) return ranks.root() || !by_image ? report_failure(adaptor.status().message) : 1;
  const bool talk = ranks.root() || !by_image;  // under --distribute image rank 0 speaks for all

  std::optional<core::Mesh> previous;
  std::int64_t version = 0;
  std::size_t failed = 0;
  for (const std::size_t k : *steps) {
    const core::io::ReadOptions share{.part = by_image ? ranks.rank() : 0, .parts = by_image ? ranks.size() : 1};
    auto loaded = core::io::read_series_step(*series, k, share);
    // A broken series stops the replay, on every rank at once.
    const core::Status read = by_image ? ranks.agree(loaded.status()) : loaded.status();
    if (!read.ok()) return talk ? report_failure(read.message) : 1;
    if (!previous || !same_geometry(*previous, loaded->mesh)) ++version;
    previous = loaded->mesh;
    RankStep mine{std::move(loaded->mesh), {}};
    if (by_image && !loaded->share) {
      if (auto s = ranks.agree(split_whole_step(mine, ranks, mode)); !s.ok()) return talk ? report_failure(s.message) : 1;
    }
    insitu::StepInput step{.mesh = mine.view(), .topology_version = version, .cycle = static_cast<std::int64_t>(k),
                           .time = series->steps[k].time};
    if (mine.part) {
      step.global_node_ids = mine.ids(mine.part->global_nodes);
      step.global_cell_ids = mine.ids(mine.part->global_cells);
      step.node_owner = {reinterpret_cast<const std::byte*>(mine.owners.data()), core::ScalarType::int32,
                         static_cast<std::int64_t>(mine.owners.size()), 0};
    }
    if (auto s = (*adaptor)->execute(step); !s.ok()) {
      ++failed;
      if (talk) std::cerr << "pbvr: " << scene->input.string() << ": " << s.message << "\n";
      continue;
    }
    if (talk) std::cout << "step " << k << " (time " << series->steps[k].time << ") rendered\n";
  }
  const insitu::Stats stats = (*adaptor)->stats();
  const bool by_steps = ranks.size() > 1 && !by_image;
  const auto into = by_steps ? scene->output / cat("rank", ranks.rank()) : scene->output;
  if (talk) {
    std::cout << "replayed " << stats.renders << " of " << steps->size() << " steps (" << stats.mesh_setups << " mesh setups) into "
              << (into / "pbvr.cdb").string() << (by_steps ? cat(" on rank ", ranks.rank(), " of ", ranks.size()) : "")
              << (by_image ? cat(" on ", ranks.size(), " ranks") : "") << "\n";
  }
  if (failed == 0) return 0;
  return talk ? report_failure(cat(failed, " of ", steps->size(), " steps failed")) : 1;
}

}  // namespace pbvr::cli
