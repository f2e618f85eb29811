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
          {"pass_reruns", stats.pass_reruns},       {"bands_per_pass", stats.bands}};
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

// --auto ERROR: an RMSE over linear RGB ("0.005") or a PSNR ("46dB").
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
struct RenderRequest {
  Args args;
  SceneOptions scene;
  ModeChoice choice;
  std::optional<double> auto_target;  // --auto as an RMSE
  std::string mode;                   // "node" or "cell"
  std::string density_name, merge;
  vk::RenderOptions render;
};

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
  // --auto picks the mode (unless --mode) and L (unless --subpixel): core::auto_choice.
  const bool cell_mode = r.auto_target && !r.args.has("mode") ? core::auto_choice(*r.auto_target).cell : r.choice.cell;
  r.mode = cell_mode ? "cell" : "node";
  r.density_name = r.args.get("density").value_or("dual");
  if (r.density_name != "claim" && r.density_name != "dual") {
    return core::error(core::Code::invalid_argument, core::cat("--density: '", r.density_name, "' is neither claim nor dual"));
  }
  r.merge = r.args.get("merge-nodes").value_or("auto");
  if (r.merge != "auto" && r.merge != "on" && r.merge != "off") {
    return core::error(core::Code::invalid_argument, core::cat("--merge-nodes: '", r.merge, "' is not auto, on or off"));
  }
  PBVR_ASSIGN_OR_RETURN(r.render, render_options(r.args));
  if (r.auto_target && !r.args.has("subpixel")) r.render.subpixel_level = core::auto_subpixel_level(cell_mode);
  r.render.shading = r.args.has("shading");
  r.render.node_tf_at_particle = r.choice.node_tf_at_particle;
  r.render.background = r.scene.background;
  return r;
}

// The device and the mode's renderer on this rank's share of the mesh.
struct Renderers {
  std::unique_ptr<vk::Device> device;
  core::Mesh mesh;
  std::unique_ptr<vk::NodeRenderer> node;
  std::unique_ptr<vk::CellRenderer> cell;
  ModeRenderer mode;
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
                              Renderers& r, nlohmann::json& report) {
  auto particles = core::build_node_particles(local.view(r.mesh), local.scalar,
                                              request.density_name == "claim" ? core::NodeVolume::claim : core::NodeVolume::dual,
                                              request.render.shading);
  if (!particles.ok()) return core::error(particles.status().code, core::cat(request.scene.input.string(), ": ", particles.status().message));
  if (local.part) PBVR_TRY(core::set_part_ownership(*particles, local.part->global_nodes, local.part->owned_nodes));
  report["setup"]["particles_s"] = since(setup_started);
  const auto upload_started = Clock::now();
  PBVR_ASSIGN_OR_RETURN(r.node, vk::NodeRenderer::create(*r.device, *particles));
  report["setup"]["mesh_upload_s"] = since(upload_started);
  report["setup"]["nodes_without_particle"] = particles->without_particle - particles->not_owned;
  r.mode.set_table = [&r](const core::TransferTable& t) { return r.node->set_transfer_function(t); };
  r.mode.render = [&r, &scene, &request](nlohmann::json& row) -> core::Result<core::Image> {
    vk::RenderStats stats;
    auto image = r.node->render(scene.camera, request.render, &stats);
    row.update(stats_json(stats));
    row["table_bytes"] = r.node->last_upload_bytes();
    return image;
  };
  return core::Status::success();
}

core::Status set_up_cell_mode(RenderRequest& request, const Scene& scene, const RankMesh& local, insitu::Ranks& ranks,
                              Clock::time_point setup_started, Renderers& r, nlohmann::json& report) {
  vk::CellSettings& cells = request.choice.cells;
  // The budget compares the whole mesh's expected particles with --max-particles.
  if (ranks.size() > 1) cells.sum_over_ranks = [&ranks](double value) { return ranks.sum(core::Status::success(), value); };
  auto particles = core::build_cell_particles(local.view(r.mesh), local.scalar);
  if (!particles.ok()) return core::error(particles.status().code, core::cat(request.scene.input.string(), ": ", particles.status().message));
  if (local.part) PBVR_TRY(core::set_part_keys(*particles, local.part->global_cells));
  report["setup"]["particles_s"] = since(setup_started);
  const auto upload_started = Clock::now();
  PBVR_ASSIGN_OR_RETURN(r.cell, vk::CellRenderer::create(*r.device, *particles));
  report["setup"]["mesh_upload_s"] = since(upload_started);
  report["setup"]["cells_without_particles"] = particles->unusable_cells - particles->ghost_cells;
  r.mode.set_table = [&r](const core::TransferTable& t) { return r.cell->set_transfer_function(t); };
  r.mode.render = [&r, &scene, &request, &cells, &ranks](nlohmann::json& row) -> core::Result<core::Image> {
    vk::CellRenderStats stats;
    auto image = r.cell->render(scene.camera, request.render, cells, &stats);
    row.update(stats_json(stats));
    row["count_s"] = stats.count_s;
    row["expected_particles_per_repetition"] = stats.expected_particles;
    row["particle_radius"] = stats.radius;
    row["budget_applied"] = stats.budget_applied;
    if (stats.budget_applied && ranks.root()) {
      std::cerr << "pbvr: --max-particles " << cells.max_particles << " bites: radius enlarged to " << stats.radius << "\n";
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
  PBVR_ASSIGN_OR_RETURN(const RankMesh local, rank_mesh(r.mesh, std::move(scalar), ranks));
  if (request.mode == "node") return set_up_node_mode(request, scene, local, setup_started, r, report);
  return set_up_cell_mode(request, scene, local, ranks, setup_started, r, report);
}

// Counters of the report summed over the ranks (each node or cell is drawn on one rank).
core::Status sum_counters(insitu::Ranks& ranks, nlohmann::json& object, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    if (ranks.size() == 1 || !object.contains(name)) continue;
    PBVR_ASSIGN_OR_RETURN(object[name], ranks.sum(core::Status::success(), object[name].get<std::uint64_t>()));
  }
  return core::Status::success();
}

// One TF's image: its table uploaded, then R repetitions, or with --auto batches until the
// spread of their means says the noise is below the target. Fills `row` and `repetitions`.
core::Result<core::Image> render_tf(RenderRequest& request, const core::TransferFunction& tf, ModeRenderer& mode,
                                    insitu::Ranks& ranks, nlohmann::json& row, int& repetitions) {
  const auto tf_started = Clock::now();
  const core::TransferTable table = core::tabulate(tf);
  ranks.reset_stats();
  // A failed table upload still takes part in the render's collectives, through the hook.
  const core::Status uploaded = mode.set_table(table);
  row["upload_s"] = since(tf_started);
  core::Result<core::Image> image = core::error(core::Code::internal, "not rendered");
  vk::RenderOptions& render = request.render;
  repetitions = render.repetitions;
  if (request.auto_target) {
    PBVR_TRY(uploaded);
    core::ErrorTarget target;
    target.rmse = *request.auto_target;
    target.max_repetitions = request.args.has("repetitions") ? render.repetitions : kAutoMaxRepetitions;
    const auto started = Clock::now();
    const vk::RenderOptions batch = render;
    auto outcome = core::render_to_error(
        [&](int first, int count) {
          render.first_repetition = first;
          render.repetitions = count;
          return mode.render(row);
        },
        target);
    render = batch;
    PBVR_TRY(outcome.status());
    repetitions = outcome->repetitions;
    row["auto"] = {{"target_rmse", target.rmse}, {"mode", request.mode}, {"repetitions", outcome->repetitions},
                   {"estimated_rmse", outcome->estimated_rmse}, {"reached", outcome->reached}, {"seconds", since(started)}};
    row["repetitions"] = outcome->repetitions;
    if (!outcome->reached) {
      std::cerr << "pbvr: --auto " << target.rmse << ": estimated RMSE " << outcome->estimated_rmse << " after "
                << outcome->repetitions << " repetitions (raise --repetitions)\n";
    }
    image = std::move(outcome->image);
  } else {
    image = ranks.gather(uploaded.ok() ? mode.render(row) : core::Result<core::Image>(uploaded));
  }
  return image;
}

// One TF's output: counters summed over the ranks, the image written (by rank 0) to the k-th
// output, the line on stdout and the row added to the report.
core::Status write_tf_output(const RenderRequest& request, const Scene& scene, std::size_t k, const core::Image& image,
                             int repetitions, insitu::Ranks& ranks, nlohmann::json& row, nlohmann::json& report) {
  PBVR_TRY(sum_counters(ranks, row, {"particles_drawn", "particles_capped", "particles_culled", "skipped_alpha_zero"}));
  if (ranks.size() > 1) {
    const insitu::CompositeStats& c = ranks.stats();
    row["ranks"] = ranks.size();
    row["composite"] = {{"passes", c.passes}, {"sample_bytes", c.sample_bytes}, {"composite_s", c.composite_s},
                        {"gather_s", c.gather_s}};
  }
  const auto out = numbered_output(request.scene.output, k, scene.tfs.size());
  const auto write_started = Clock::now();
  PBVR_TRY(ranks.agree(ranks.root() ? core::write_image(image, out, request.scene.overwrite) : core::Status::success()));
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
    const auto image = render_tf(*request, scene->tfs[k], renderers.mode, ranks, row, repetitions);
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
