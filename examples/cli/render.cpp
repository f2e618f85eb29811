// pbvr render FILE --field NAME --tf TF.json [--tf TF2.json ...] [--range lo,hi] [camera]
//   --size WxH --dt DT --mode node --repetitions R --subpixel L --density claim|dual --seed S
//   -o OUT.exr|OUT.png [--report FILE.json] [--shading] [--background r,g,b] [--force]
//
// Under an MPI launcher (mpirun -np N pbvr render ...) every rank reads the file, takes its part
// of a spatial split of the cells (core/mesh/partition.h) and projects its particles; the ranks
// composite per repetition (insitu/distributed.h) and rank 0 writes the image and the report.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/geometry/geometry.h"
#include "core/io/parse.h"
#include "core/io/writers.h"
#include "core/mesh/merge.h"
#include "core/mesh/partition.h"
#include "core/particles/cell_particles.h"
#include "core/particles/convergence.h"
#include "core/particles/node_particles.h"
#include "core/reference/reference.h"
#include "examples/cli/commands.h"
#include "examples/cli/mode_options.h"
#include "examples/cli/progress.h"
#include "examples/cli/scene_options.h"
#include "insitu/distributed.h"
#include "vk/cell_renderer.h"
#include "vk/node_renderer.h"

namespace pbvr::cli {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

core::Result<vk::RenderOptions> render_options(const Args& args) {
  vk::RenderOptions r;
  PBVR_ASSIGN_OR_RETURN(r.repetitions, int_option(args, "repetitions", 16, 1, 1 << 20));
  PBVR_ASSIGN_OR_RETURN(r.subpixel_level, int_option(args, "subpixel", 1, 1, 8));
  PBVR_ASSIGN_OR_RETURN(const int seed, int_option(args, "seed", 0, 0, 2147483647));
  r.seed = static_cast<std::uint32_t>(seed);
  PBVR_ASSIGN_OR_RETURN(r.radius_cap_pixels, real_option(args, "radius-cap", r.radius_cap_pixels));
  if (r.radius_cap_pixels < 0.0) return core::error(core::Code::invalid_argument, "--radius-cap: must be positive (0: no cap)");
  PBVR_ASSIGN_OR_RETURN(r.line_radius, real_option(args, "line-radius", 0.0));
  PBVR_ASSIGN_OR_RETURN(r.line_radius_pixels, real_option(args, "line-radius-px", 1.0));
  return r;
}

nlohmann::json stats_json(const vk::RenderStats& stats) {
  return {{"projection_s", stats.projection_s},     {"device_projection_s", stats.device_projection_s},
          {"readback_s", stats.readback_s},         {"particles_drawn", stats.drawn},
          {"particles_capped", stats.capped},       {"particles_culled", stats.culled},
          {"skipped_alpha_zero", stats.skipped_alpha}, {"repetitions", stats.repetitions},
          {"passes", stats.passes},                 {"particles_large", stats.large},
          {"pass_reruns", stats.pass_reruns},       {"bands_per_pass", stats.bands},
          {"samples_tested", stats.samples_tested},
          // The splat's throughput both ways: particles alone hide how large they are.
          {"particles_per_s", stats.projection_s > 0.0 ? static_cast<double>(stats.drawn) / stats.projection_s : 0.0},
          {"samples_tested_per_s", stats.projection_s > 0.0 ? static_cast<double>(stats.samples_tested) / stats.projection_s : 0.0}};
}

// What the loop over TFs needs of a mode: upload a table, render one image (filling its report).
struct ModeRenderer {
  std::function<core::Status(const core::TransferTable&)> set_table;
  std::function<core::Result<core::Image>(nlohmann::json&)> render;
};

// This rank's share of the mesh in a distributed render: the part's geometry and the field
// restricted to it (the whole mesh and field on one rank).
struct RankMesh {
  std::optional<core::MeshPart> part;
  core::ScalarField scalar;
  core::MeshView view(const core::Mesh& whole) const { return part ? part->mesh.view() : whole.view(); }
};

core::Result<RankMesh> rank_mesh(const core::Mesh& mesh, core::ScalarField scalar, const insitu::Ranks& ranks) {
  RankMesh out;
  if (ranks.size() == 1) {
    out.scalar = std::move(scalar);
    return out;
  }
  PBVR_ASSIGN_OR_RETURN(const std::vector<std::int32_t> cell_part, core::spatial_partition(mesh.view(), ranks.size()));
  PBVR_ASSIGN_OR_RETURN(out.part, core::extract_part(mesh.view(), cell_part, ranks.rank()));
  out.scalar = core::restrict_scalar(scalar, *out.part);
  return out;
}

// --auto ERROR: an RMSE over RGB, in the images' colour convention ("0.005"), or a PSNR ("46dB").
constexpr int kAutoMaxRepetitions = 1024;     // without --repetitions

core::Result<std::optional<double>> auto_error(const Args& args) {
  const auto text = args.get("auto");
  if (!text) return std::optional<double>{};
  std::string number = *text;
  const bool decibels = number.size() > 2 && number.substr(number.size() - 2) == "dB";
  if (decibels) number.resize(number.size() - 2);
  double value = 0.0;
  if (!core::io::parse_number(number, value) || !(value > 0.0) || !std::isfinite(value)) {
    return core::error(core::Code::invalid_argument, core::cat("--auto: '", *text, "' is neither an RMSE (0.005) nor a PSNR (46dB)"));
  }
  return std::optional<double>(decibels ? std::pow(10.0, -value / 20.0) : value);
}

// What `pbvr render` is asked for, parsed and checked.
// One configuration --auto may render with: a mode, L and (cell mode) the radius in pixels.
struct AutoStep {
  bool cell = false;
  int subpixel_level = 1;
  double radius_pixels = 1.0;
  vk::Sampler sampler = vk::Sampler::metropolis;
  // The step's particle budget as a multiple of the default (vk::kAutoParticlesPerSample per
  // sample; --max-particles overrides it): a step of half the radius gets four times the budget,
  // or the budget would enlarge it again.
  double budget_scale = 1.0;
};

struct RenderRequest {
  Args args;
  SceneOptions scene;
  ModeChoice choice;
  std::optional<double> auto_target;  // --auto as an RMSE
  std::vector<AutoStep> auto_steps;   // --auto's candidates, in order (see auto_steps())
  std::string mode;                   // "node" or "cell": the mode rendering now
  std::string density_name, merge;
  vk::RenderOptions render;
};

// --auto's candidates. Each is rendered until the estimate (noise plus the exact probe's bias)
// reaches the target, or until the probe shows its bias alone takes the target
// (core::render_to_error's bias_limited); then the next is tried. Without --mode: node particles
// when core::auto_choice expects them to reach the target, then cell particles at the radius,
// half and a quarter of it (their bias is the blur by their radius, docs/method.md §4.1); with
// --mode node only node particles, with a world --radius only that radius. --subpixel fixes L.
// Cell particles are placed by Metropolis unless --sampler says otherwise: uniform placement's
// cell-constant density is a bias of its own (42 dB on narrow TF peaks, docs/accuracy.md).
std::vector<AutoStep> auto_steps(const RenderRequest& r) {
  std::vector<AutoStep> steps;
  const auto level = [&](bool cell) { return r.args.has("subpixel") ? r.render.subpixel_level : core::auto_subpixel_level(cell); };
  const bool node_first = r.args.has("mode") ? !r.choice.cell : !core::auto_choice(*r.auto_target).cell;
  if (node_first) steps.push_back({false, level(false), 0.0});
  if (r.args.has("mode") && !r.choice.cell) return steps;
  const int radii = r.choice.cells.radius > 0.0 ? 1 : 3;
  // The smaller radii at L = 1: L = 2 averages each pixel's area, itself a distance from the
  // centre-ray integral (about 0.001 RMSE on bluntfin) that a smaller radius cannot remove.
  for (int k = 0; k < radii; ++k) {
    const int l = r.args.has("subpixel") || k == 0 ? level(true) : 1;
    steps.push_back({true, l, r.choice.cells.radius_pixels / double(1 << k),
                     r.args.has("sampler") ? r.choice.cells.sampler : vk::Sampler::metropolis, double(1 << (2 * k))});
  }
  return steps;
}

// --report is an output like the images: refused before any work when it exists (without
// --force) or names the same file as one of them.
core::Status check_report_path(const std::filesystem::path& report, const SceneOptions& scene) {
  const auto resolved = [](const std::filesystem::path& p) {
    std::error_code ec;
    auto canonical = std::filesystem::weakly_canonical(p, ec);
    return ec ? std::filesystem::absolute(p, ec).lexically_normal() : canonical;
  };
  const auto same = [&](const std::filesystem::path& a, const std::filesystem::path& b) { return resolved(a) == resolved(b); };
  const std::size_t images = std::max<std::size_t>(scene.tf_specs.size(), 1);
  for (std::size_t k = 0; k < images; ++k) {
    const auto image = numbered_output(scene.output, k, images);
    if (same(report, image)) {
      return core::error(core::Code::invalid_argument, core::cat("--report and -o both name ", image.string()));
    }
  }
  return check_new_output(report, scene.overwrite);
}

core::Result<RenderRequest> parse_request(std::span<char* const> argv, const insitu::Ranks& ranks) {
  std::vector<OptionSpec> specs = scene_option_specs();
  for (const char* flag : {"shading"}) specs.push_back({flag, false});
  for (const char* value : {"repetitions", "subpixel", "density", "seed", "report", "radius-cap", "line-radius", "line-radius-px",
                            "merge-nodes", "device", "auto"}) {
    specs.push_back({value, true});
  }
  for (const OptionSpec& spec : mode_option_specs()) specs.push_back(spec);
  RenderRequest r;
  PBVR_ASSIGN_OR_RETURN(r.args, parse_args(argv, specs, "render"));
  PBVR_ASSIGN_OR_RETURN(r.scene, scene_options(r.args));
  if (auto report = r.args.get("report")) PBVR_TRY(check_report_path(*report, r.scene));
  PBVR_ASSIGN_OR_RETURN(r.choice, mode_options(r.args, {"density", "shading", "radius-cap", "line-radius", "line-radius-px", "merge-nodes"}));
  PBVR_ASSIGN_OR_RETURN(r.auto_target, auto_error(r.args));
  // The batches' stopping rule would need the ranks to agree after every batch.
  if (r.auto_target && ranks.size() > 1) {
    return core::error(core::Code::unsupported, "--auto is not available in a distributed render (mpirun) yet");
  }
  PBVR_ASSIGN_OR_RETURN(r.render, render_options(r.args));
  // --auto picks the mode (unless --mode), L (unless --subpixel) and the cell radius.
  if (r.auto_target) r.auto_steps = auto_steps(r);
  const bool cell_mode = r.auto_target ? r.auto_steps.front().cell : r.choice.cell;
  r.mode = cell_mode ? "cell" : "node";
  r.density_name = r.args.get("density").value_or("dual");
  if (r.density_name != "claim" && r.density_name != "dual") {
    return core::error(core::Code::invalid_argument, core::cat("--density: '", r.density_name, "' is neither claim nor dual"));
  }
  r.merge = r.args.get("merge-nodes").value_or("auto");
  if (r.merge != "auto" && r.merge != "on" && r.merge != "off") {
    return core::error(core::Code::invalid_argument, core::cat("--merge-nodes: '", r.merge, "' is not auto, on or off"));
  }
  if (r.auto_target) r.render.subpixel_level = r.auto_steps.front().subpixel_level;
  r.render.shading = r.args.has("shading");
  r.render.node_tf_at_particle = r.choice.node_tf_at_particle;
  r.render.background = r.scene.background;
  return r;
}

// The device and the mode's renderer on this rank's share of the mesh.
struct Renderers {
  std::unique_ptr<vk::Device> device;
  core::Mesh mesh;
  RankMesh local;  // this rank's share of `mesh` and its field
  std::unique_ptr<vk::NodeRenderer> node;
  std::unique_ptr<vk::CellRenderer> cell;
  ModeRenderer node_mode, cell_mode;  // each set up with its renderer
  ModeRenderer* mode = nullptr;       // the one rendering now
  std::optional<core::ReferenceScene> reference;  // --auto's exact probe
};

// Node particles need shared nodes: unless --merge-nodes off, coincident nodes are merged and the
// field selected again on the merged mesh.
core::Status merge_nodes(const RenderRequest& request, const Scene& scene, const insitu::Ranks& ranks, core::Mesh& mesh,
                         core::ScalarField& scalar) {
  if (request.mode != "node" || request.merge == "off") return core::Status::success();
  // "on" and "auto" differ only when nothing coincides: both then keep the mesh as it is.
  PBVR_ASSIGN_OR_RETURN(std::optional<core::MergeResult> merged,
                        core::merge_if_coincident(mesh.view(), core::default_merge_tolerance(mesh.view())));
  if (!merged) return core::Status::success();
  if (ranks.root()) {
    std::cerr << "pbvr: merged " << merged->merged_nodes << " coincident nodes (node particles need shared nodes; --merge-nodes off keeps them)\n";
  }
  mesh = std::move(merged->mesh);
  PBVR_ASSIGN_OR_RETURN(scalar, core::select_scalar(mesh.view(), scene.field));
  return core::Status::success();
}

core::Status set_up_node_mode(RenderRequest& request, const Scene& scene, const RankMesh& local, Clock::time_point setup_started,
                              Renderers& r, nlohmann::json& setup) {
  auto particles = core::build_node_particles(local.view(r.mesh), local.scalar,
                                              request.density_name == "claim" ? core::NodeVolume::claim : core::NodeVolume::dual,
                                              request.render.shading);
  if (!particles.ok()) return core::error(particles.status().code, core::cat(request.scene.input.string(), ": ", particles.status().message));
  if (local.part) PBVR_TRY(core::set_part_ownership(*particles, local.part->global_nodes, local.part->owned_nodes));
  setup["particles_s"] = since(setup_started);
  const auto upload_started = Clock::now();
  PBVR_ASSIGN_OR_RETURN(r.node, vk::NodeRenderer::create(*r.device, *particles));
  setup["mesh_upload_s"] = since(upload_started);
  setup["nodes_without_particle"] = particles->without_particle - particles->not_owned;
  r.node_mode.set_table = [&r](const core::TransferTable& t) { return r.node->set_transfer_function(t); };
  r.mode = &r.node_mode;
  r.node_mode.render = [&r, &scene, &request](nlohmann::json& row) -> core::Result<core::Image> {
    vk::RenderStats stats;
    auto image = r.node->render(scene.camera, request.render, &stats);
    row.update(stats_json(stats));
    row["table_bytes"] = r.node->last_upload_bytes();
    return image;
  };
  return core::Status::success();
}

core::Status set_up_cell_mode(RenderRequest& request, const Scene& scene, const RankMesh& local, insitu::Ranks& ranks,
                              Clock::time_point setup_started, Renderers& r, nlohmann::json& setup) {
  vk::CellSettings& cells = request.choice.cells;
  // The budget compares the whole mesh's expected particles with --max-particles.
  if (ranks.size() > 1) cells.sum_over_ranks = [&ranks](double value) { return ranks.sum(core::Status::success(), value); };
  auto particles = core::build_cell_particles(local.view(r.mesh), local.scalar);
  if (!particles.ok()) return core::error(particles.status().code, core::cat(request.scene.input.string(), ": ", particles.status().message));
  if (local.part) PBVR_TRY(core::set_part_keys(*particles, local.part->global_cells));
  setup["particles_s"] = since(setup_started);
  const auto upload_started = Clock::now();
  PBVR_ASSIGN_OR_RETURN(r.cell, vk::CellRenderer::create(*r.device, *particles));
  setup["mesh_upload_s"] = since(upload_started);
  setup["cells_without_particles"] = particles->unusable_cells - particles->ghost_cells;
  r.cell_mode.set_table = [&r](const core::TransferTable& t) { return r.cell->set_transfer_function(t); };
  r.mode = &r.cell_mode;
  // The budget's note once per radius it sets, not once per batch of --auto.
  r.cell_mode.render = [&r, &scene, &request, &cells, &ranks, noted_radius = 0.0](nlohmann::json& row) mutable -> core::Result<core::Image> {
    vk::CellRenderStats stats;
    auto image = r.cell->render(scene.camera, request.render, cells, &stats);
    row.update(stats_json(stats));
    row["count_s"] = stats.count_s;
    row["expected_particles_per_repetition"] = stats.expected_particles;
    row["particle_radius"] = stats.radius;
    row["budget_applied"] = stats.budget_applied;
    if (stats.budget_applied && ranks.root() && stats.radius != noted_radius) {
      noted_radius = stats.radius;
      std::cerr << "pbvr: "
                << (request.args.has("max-particles") ? core::cat("--max-particles ", cells.max_particles)
                    : cells.max_particles == 0
                        ? core::cat("the particle budget (", vk::kAutoParticlesPerSample, " per sample; --max-particles raises it)")
                        : core::cat("the particle budget (", cells.max_particles, " per repetition; --max-particles sets it)"))
                << " enlarged the radius to " << stats.radius << "\n";
    }
    return image;
  };
  return core::Status::success();
}

// Everything up to the first render, local to each rank (the ranks agree on it once): the
// device, the merged mesh, this rank's part, its particles and the mode's renderer.
core::Status set_up(RenderRequest& request, Scene& scene, insitu::Ranks& ranks, Renderers& r, nlohmann::json& report) {
  // Debug builds run with the validation layer (its messages are printed at the end).
#ifdef NDEBUG
  constexpr bool kValidation = false;
#else
  constexpr bool kValidation = true;
#endif
  const auto device_started = Clock::now();
  PBVR_ASSIGN_OR_RETURN(r.device, vk::create_device({.selector = request.args.get("device").value_or(""), .validation = kValidation}));
  report["setup"]["device_s"] = since(device_started);
  report["setup"]["device"] = r.device->info.name;
  const auto setup_started = Clock::now();
  core::ScalarField scalar = std::move(scene.scalar);
  PBVR_TRY(merge_nodes(request, scene, ranks, r.mesh, scalar));
  PBVR_ASSIGN_OR_RETURN(r.local, rank_mesh(r.mesh, std::move(scalar), ranks));
  if (request.auto_target) {
    const auto reference_started = Clock::now();
    PBVR_ASSIGN_OR_RETURN(r.reference, core::ReferenceScene::build(r.local.view(r.mesh), r.local.scalar));
    report["setup"]["auto_reference_s"] = since(reference_started);
  }
  if (request.mode == "node") return set_up_node_mode(request, scene, r.local, setup_started, r, report["setup"]);
  return set_up_cell_mode(request, scene, r.local, ranks, setup_started, r, report["setup"]);
}

// --auto's switch to a step: the mode's renderer (the cell one set up on first use, its set-up
// times under setup.cell_mode), the TF's table uploaded to it, L and the radius.
core::Status select_auto_step(RenderRequest& request, const Scene& scene, insitu::Ranks& ranks, Renderers& r,
                              const core::TransferTable& table, const AutoStep& step, nlohmann::json& report) {
  if (step.cell && !r.cell) PBVR_TRY(set_up_cell_mode(request, scene, r.local, ranks, Clock::now(), r, report["setup"]["cell_mode"]));
  if (!step.cell && !r.node) return core::error(core::Code::internal, "--auto: node particles were not set up");
  r.mode = step.cell ? &r.cell_mode : &r.node_mode;
  request.mode = step.cell ? "cell" : "node";
  if (step.cell) {
    request.choice.cells.radius_pixels = step.radius_pixels;
    request.choice.cells.sampler = step.sampler;
    if (!request.args.has("max-particles")) {
      const double samples = double(scene.camera.width) * scene.camera.height * step.subpixel_level * step.subpixel_level;
      request.choice.cells.max_particles =
          step.budget_scale > 1.0 ? static_cast<std::uint64_t>(std::min(step.budget_scale * vk::kAutoParticlesPerSample * samples,
                                                                        static_cast<double>(vk::kMaxCellParticles)))
                                  : 0;
    }
  }
  request.render.subpixel_level = step.subpixel_level;
  return r.mode->set_table(table);
}

// Counters of the report summed over the ranks (each node or cell is drawn on one rank).
core::Status sum_counters(insitu::Ranks& ranks, nlohmann::json& object, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    if (ranks.size() == 1 || !object.contains(name)) continue;
    PBVR_ASSIGN_OR_RETURN(object[name], ranks.sum(core::Status::success(), object[name].get<std::uint64_t>()));
  }
  return core::Status::success();
}

// What kept --auto's outcome from its target, and what may help: the bias (of node particles, of
// the radius the budget set, or of the radius asked for) and the noise left at the repetitions' cap.
std::string auto_shortfall(const core::ErrorOutcome& outcome, double target, bool node, bool budget_applied) {
  std::vector<std::string> parts;
  const double squared = target * target;
  if (outcome.bias_rmse * outcome.bias_rmse > core::kBiasShare * squared) {
    parts.push_back(node             ? "the bias limits it: --mode cell"
                    : budget_applied ? "the bias limits it: the particle budget enlarged the radius; raise --max-particles"
                                     : "the bias limits it: a smaller --radius-pixels");
  }
  if (outcome.noise_rmse * outcome.noise_rmse > (1.0 - core::kBiasShare) * squared || parts.empty()) parts.push_back("raise --repetitions");
  std::string text;
  for (const std::string& p : parts) text += (text.empty() ? "" : "; ") + p;
  return text;
}

// --auto on one TF: each step of request.auto_steps rendered in batches until one reaches the target; a
// step whose bias takes the target gives way to the next. The last step's image is returned. The
// error is measured against the exact probe: the reference integral at kAutoProbePixels pixels.
constexpr int kAutoProbePixels = 4096;
// A target out of every step's reach: the best step renders on when it is expected to end at
// most this share of the lowest estimate so far.
constexpr double kAutoBestEffortGain = 0.9;

core::Result<core::Image> render_to_target(RenderRequest& request, const Scene& scene, const core::TransferFunction& tf,
                                           const core::TransferTable& table, insitu::Ranks& ranks, Renderers& r,
                                           nlohmann::json& report, nlohmann::json& row, int& repetitions) {
  vk::RenderOptions& render = request.render;
  const vk::RenderOptions requested = render;
  core::ErrorTarget target;
  target.rmse = *request.auto_target;
  target.max_repetitions = request.args.has("repetitions") ? render.repetitions : kAutoMaxRepetitions;
  // Each step draws its probe's pixels from its own batch variance. The exact values are the
  // integral along each pixel's centre ray, what `pbvr reference` renders at L = 1, whatever L the
  // step renders with: the error asked for is the distance to that image.
  core::ExactProbe probe;
  target.probe = &probe;
  double probe_s = 0.0;
  target.fill_probe = [&](const core::BatchStatistics& stats, core::ExactProbe& p) -> core::Status {
    const auto probe_started = Clock::now();
    p = stats.choose_probe_pixels(kAutoProbePixels, render.seed ^ 0x6a09e667u);
    const core::ReferenceOptions exact{.dt = render.dt, .background = glm::dvec3(render.background), .subpixel_level = 1};
    PBVR_ASSIGN_OR_RETURN(p.values, r.reference->render_pixels(tf, scene.camera, exact, p.pixels));
    probe_s += since(probe_started);
    return core::Status::success();
  };
  nlohmann::json attempts = nlohmann::json::array();
  std::optional<core::ErrorOutcome> outcome, best;  // the last attempt's, the lowest estimate's
  std::size_t best_attempt = 0;
  std::vector<std::pair<std::size_t, double>> at_cap;  // per attempt: its step, its error expected at the cap
  const auto started = Clock::now();
  // Renders step k until `stop` ends it and records the attempt.
  const auto attempt_step = [&](std::size_t k, core::ErrorTarget::Stop stop) -> core::Status {
    const AutoStep& step = request.auto_steps[k];
    PBVR_TRY(select_auto_step(request, scene, ranks, r, table, step, report));
    probe = core::ExactProbe{};
    const auto step_started = Clock::now();
    target.stop = stop;
    const vk::RenderOptions batch = render;
    auto rendered = core::render_to_error(
        [&](int first, int count) {
          render.first_repetition = first;
          render.repetitions = count;
          return r.mode->render(row);
        },
        target);
    render = batch;
    PBVR_TRY(rendered.status());
    outcome = std::move(*rendered);
    nlohmann::json attempt = {{"mode", request.mode},
                              {"subpixel", step.subpixel_level},
                              {"repetitions", outcome->repetitions},
                              {"estimated_rmse", outcome->estimated_rmse},
                              {"noise_rmse", outcome->noise_rmse},
                              {"bias_rmse", outcome->bias_rmse},
                              {"rmse_at_cap", outcome->rmse_at_cap},
                              {"reached", outcome->reached},
                              {"bias_limited", outcome->bias_limited},
                              {"best_effort", stop == core::ErrorTarget::Stop::diminishing},
                              {"seconds", since(step_started)}};
    if (step.cell) {
      attempt["radius_pixels"] = step.radius_pixels;
      attempt["sampler"] = step.sampler == vk::Sampler::uniform ? "uniform" : step.sampler == vk::Sampler::metropolis ? "metropolis" : "rejection";
    }
    at_cap.emplace_back(k, outcome->rmse_at_cap);
    attempts.push_back(attempt);
    if (!best || outcome->estimated_rmse < best->estimated_rmse) {
      best = outcome;
      best_attempt = attempts.size() - 1;
    }
    return core::Status::success();
  };
  using Stop = core::ErrorTarget::Stop;
  for (std::size_t k = 0; k < request.auto_steps.size(); ++k) {
    const bool last = k + 1 == request.auto_steps.size();
    PBVR_TRY(attempt_step(k, last ? Stop::out_of_reach : Stop::give_way));
    if (!outcome->bias_limited || last) break;
    if (ranks.root()) {
      std::cerr << "pbvr: --auto " << target.rmse << ": the " << request.mode << " mode's bias (about " << outcome->bias_rmse
                << " RMSE) takes the target; trying " << (request.auto_steps[k + 1].cell ? "cell particles" : "node particles")
                << (request.auto_steps[k + 1].cell ? core::cat(" of radius ", request.auto_steps[k + 1].radius_pixels, " pixels") : "")
                << "\n";
    }
  }
  // Out of every step's reach: the steps stopped as soon as that was clear, so the one expected
  // to come closest at the cap renders on until more repetitions stop paying (its best image).
  if (!outcome->reached) {
    const auto promising = std::min_element(at_cap.begin(), at_cap.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    if (promising->second < kAutoBestEffortGain * best->estimated_rmse) {
      const std::size_t k = promising->first;
      if (ranks.root()) {
        std::cerr << "pbvr: --auto " << target.rmse << ": out of reach; rendering on with the attempt expected to come closest (about "
                  << promising->second << " RMSE at " << target.max_repetitions << " repetitions)\n";
      }
      PBVR_TRY(attempt_step(k, Stop::diminishing));
    }
  }
  // A target no step reached: the image of the lowest estimate.
  if (!outcome->reached) outcome = std::move(best);
  render = requested;
  repetitions = outcome->repetitions;
  const std::size_t chosen_attempt = outcome->reached ? attempts.size() - 1 : best_attempt;
  const nlohmann::json& chosen = attempts[chosen_attempt];
  row["auto"] = {{"target_rmse", target.rmse},
                 {"mode", chosen["mode"]},
                 {"chosen_attempt", chosen_attempt},
                 {"repetitions", outcome->repetitions},
                 {"estimated_rmse", outcome->estimated_rmse},
                 {"noise_rmse", outcome->noise_rmse},
                 {"bias_rmse", outcome->bias_rmse},
                 {"reached", outcome->reached},
                 {"estimate", core::cat("the batch spread (noise) plus the bias measured against the exact integral at ",
                                        probe.pixels.size(), " pixels drawn by their batch variance along the pixels' centre rays")},
                 {"probe_pixels", probe.pixels.size()},
                 {"probe_s", probe_s},
                 {"attempts", attempts},
                 {"seconds", since(started)}};
  row["repetitions"] = outcome->repetitions;
  row["subpixel"] = chosen["subpixel"];
  if (!outcome->reached && ranks.root()) {
    std::cerr << "pbvr: --auto " << target.rmse << ": estimated RMSE " << outcome->estimated_rmse << " (noise "
              << outcome->noise_rmse << ", bias " << outcome->bias_rmse << ") after " << outcome->repetitions << " repetitions"
              << " (" << auto_shortfall(*outcome, target.rmse, chosen["mode"] == "node", row.value("budget_applied", false)) << ")\n";
  }
  return std::move(outcome->image);
}

// One TF's image: its table uploaded, then R repetitions, or with --auto render_to_target. Fills
// `row` and `repetitions`.
core::Result<core::Image> render_tf(RenderRequest& request, const Scene& scene, const core::TransferFunction& tf,
                                    insitu::Ranks& ranks, Renderers& r, nlohmann::json& report, nlohmann::json& row,
                                    int& repetitions) {
  const auto tf_started = Clock::now();
  const core::TransferTable table = core::tabulate(tf);
  ranks.reset_stats();
  repetitions = request.render.repetitions;
  if (request.auto_target) return render_to_target(request, scene, tf, table, ranks, r, report, row, repetitions);
  // A failed table upload still takes part in the render's collectives, through the hook.
  const core::Status uploaded = r.mode->set_table(table);
  row["upload_s"] = since(tf_started);
  return ranks.gather(uploaded.ok() ? r.mode->render(row) : core::Result<core::Image>(uploaded));
}

// One TF's output: counters summed over the ranks, the image written (by rank 0) to the k-th
// output, the line on stdout and the row added to the report.
core::Status write_tf_output(const RenderRequest& request, const Scene& scene, std::size_t k, const core::Image& image,
                             int repetitions, insitu::Ranks& ranks, nlohmann::json& row, nlohmann::json& report) {
  PBVR_TRY(sum_counters(ranks, row, {"particles_drawn", "particles_capped", "particles_culled", "skipped_alpha_zero", "samples_tested"}));
  if (ranks.size() > 1) {
    const insitu::CompositeStats& c = ranks.stats();
    row["ranks"] = ranks.size();
    row["composite"] = {{"passes", c.passes}, {"sample_bytes", c.sample_bytes}, {"composite_s", c.composite_s},
                        {"gather_s", c.gather_s}};
  }
  const auto out = numbered_output(request.scene.output, k, scene.tfs.size());
  const auto write_started = Clock::now();
  PBVR_TRY(ranks.agree(ranks.root() ? core::write_image(image, out, request.scene.overwrite, request.scene.colors) : core::Status::success()));
  row["output"] = out.string();
  row["write_s"] = since(write_started);
  if (!ranks.root()) return core::Status::success();
  std::cout << "wrote " << out.string() << " (" << image.width << "x" << image.height << ", " << request.mode << " mode, R="
            << repetitions << ", " << row["particles_drawn"] << " particles, projection " << row["projection_s"] << " s"
            << (ranks.size() > 1 ? core::cat(", ", ranks.size(), " ranks") : std::string()) << ")\n";
  if (row["particles_capped"] > 0) {
    std::cerr << "pbvr: " << row["particles_capped"] << " caps bit: particle radius above " << request.render.radius_cap_pixels
              << " px (--radius-cap)" << (request.mode == "cell" ? " or a cell above its particle cap" : "") << "\n";
  }
  report["renders"].push_back(row);
  return core::Status::success();
}

// Rank 0's report (--report): the options the renders ran with beside the set-up and the rows.
core::Status write_report(const RenderRequest& request, const Scene& scene, const insitu::Ranks& ranks, nlohmann::json& report) {
  const vk::RenderOptions& render = request.render;
  report["options"] = {{"mode", request.mode}, {"density", request.density_name},
                       {"tf_at", render.node_tf_at_particle ? "particle" : "node"},
                       {"sampler", request.args.get("sampler").value_or("uniform")}, {"repetitions", render.repetitions},
                       {"subpixel", render.subpixel_level}, {"seed", render.seed}, {"dt", render.dt},
                       {"size", {scene.camera.width, scene.camera.height}}, {"ranks", ranks.size()}};
  if (auto path = request.args.get("report")) PBVR_TRY(core::io::write_file_atomically(*path, report.dump(2) + "\n", request.scene.overwrite));
  return core::Status::success();
}

}  // namespace

int run_render(std::span<char* const> argv) {
  auto launched = insitu::Ranks::from_launcher();
  if (!launched.ok()) return report_failure(launched.status().message);
  insitu::Ranks& ranks = **launched;
  // Every rank fails alike before the first collective (same arguments, same files), and after it
  // only through agree(): rank 0 says why.
  Progress* progress_shown = nullptr;  // ended before an error is printed
  const auto fail = [&](const std::string& message) {
    if (progress_shown != nullptr) progress_shown->end();
    return ranks.root() ? report_failure(message) : 1;
  };
  auto request = parse_request(argv, ranks);
  if (!request.ok()) return fail(request.status().message);

  nlohmann::json report;
  Progress progress(ranks.root() && Progress::wanted(request->scene.quiet));
  progress_shown = &progress;
  progress.begin(core::cat("reading ", request->scene.input.filename().string()));
  const auto load_started = Clock::now();
  auto scene = load_scene(request->scene);
  progress.end();
  if (auto s = ranks.agree(scene.ok() ? core::Status::success() : scene.status()); !s.ok()) return fail(s.message);
  report["load_s"] = since(load_started);
  if (ranks.root()) {
    for (const auto& note : scene->notes) std::cerr << "pbvr: " << note << "\n";
  }
  vk::RenderOptions& render = request->render;
  render.dt = scene->dt;
  ranks.attach(render, scene->camera.height);
  render.progress = [&progress](int done, int total) { progress.update(static_cast<double>(done) / total); };

  Renderers renderers;
  renderers.mesh = std::move(scene->loaded.mesh);
  progress.begin(core::cat("setting up the ", request->mode, " mode"));
  if (auto s = ranks.agree(set_up(*request, *scene, ranks, renderers, report)); !s.ok()) return fail(s.message);
  progress.end();
  if (auto s = sum_counters(ranks, report["setup"], {"nodes_without_particle", "cells_without_particles"}); !s.ok()) return fail(s.message);
  for (std::size_t k = 0; k < scene->tfs.size(); ++k) {
    nlohmann::json row = {{"transfer_function", scene->tfs[k].name}};
    int repetitions = 0;
    progress.begin(core::cat("rendering ", scene->tfs[k].name));
    const auto image = render_tf(*request, *scene, scene->tfs[k], ranks, renderers, report, row, repetitions);
    progress.end();
    if (!image.ok()) return fail(image.status().message);
    if (auto s = write_tf_output(*request, *scene, k, *image, repetitions, ranks, row, report); !s.ok()) return fail(s.message);
  }
  for (const auto& message : renderers.device->validation_log()) std::cerr << "pbvr: validation: " << message << "\n";
  if (!ranks.root()) return 0;
  if (auto s = write_report(*request, *scene, ranks, report); !s.ok()) return fail(s.message);
  return 0;
}

}  // namespace pbvr::cli
