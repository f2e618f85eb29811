// pbvr render FILE --field NAME --tf TF.json [--tf TF2.json ...] [--range lo,hi] [camera]
//   --size WxH --dt DT --mode node --repetitions R --subpixel L --density claim|dual --seed S
//   -o OUT.exr|OUT.png [--report FILE.json] [--shading] [--background r,g,b] [--force]
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/convergence.h"
#include "core/geometry.h"
#include "core/io/parse.h"
#include "core/io/writers.h"
#include "core/merge.h"
#include "core/node_particles.h"
#include "examples/cli/commands.h"
#include "examples/cli/mode_options.h"
#include "examples/cli/scene_options.h"
#include "core/cell_particles.h"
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
          {"pass_reruns", stats.pass_reruns}};
}

// What the loop over TFs needs of a mode: upload a table, render one image (filling its report).
struct ModeRenderer {
  std::function<core::Status(const core::TransferTable&)> set_table;
  std::function<core::Result<core::Image>(nlohmann::json&)> render;
};

}  // namespace

// --auto ERROR: an RMSE over linear RGB ("0.005") or a PSNR ("46dB").
constexpr double kNodeAutoRmse = 0.01;        // 40 dB: node particles' floor is ~43 dB on the bench scenes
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

int run_render(std::span<char* const> argv) {
  std::vector<OptionSpec> specs = scene_option_specs();
  for (const char* flag : {"shading"}) specs.push_back({flag, false});
  for (const char* value : {"repetitions", "subpixel", "density", "seed", "report", "radius-cap", "line-radius", "line-radius-px",
                            "merge-nodes", "device", "auto"}) {
    specs.push_back({value, true});
  }
  for (const OptionSpec& spec : mode_option_specs()) specs.push_back(spec);
  auto args = parse_args(argv, specs, "render");
  if (!args.ok()) return report_failure(args.status().message);
  auto options = scene_options(*args);
  if (!options.ok()) return report_failure(options.status().message);
  auto choice = mode_options(*args, {"density", "shading", "radius-cap", "line-radius", "line-radius-px", "merge-nodes"});
  if (!choice.ok()) return report_failure(choice.status().message);
  auto auto_target = auto_error(*args);
  if (!auto_target.ok()) return report_failure(auto_target.status().message);
  // --auto without --mode: node particles when their bias floor (~43 dB, README) is below the
  // target, else the unbiased cell particles.
  const std::string mode = *auto_target && !args->has("mode") ? (**auto_target >= kNodeAutoRmse ? "node" : "cell")
                                                              : (choice->cell ? "cell" : "node");
  const vk::CellSettings* cell_settings = &choice->cells;
  const std::string density_name = args->get("density").value_or("dual");
  if (density_name != "claim" && density_name != "dual") return report_failure(core::cat("--density: '", density_name, "' is neither claim nor dual"));
  const std::string merge = args->get("merge-nodes").value_or("auto");
  if (merge != "auto" && merge != "on" && merge != "off") return report_failure(core::cat("--merge-nodes: '", merge, "' is not auto, on or off"));
  auto parsed = render_options(*args);
  if (!parsed.ok()) return report_failure(parsed.status().message);
  vk::RenderOptions render = std::move(parsed).value();
  render.shading = args->has("shading");
  render.background = options->background;

  nlohmann::json report;
  const auto load_started = Clock::now();
  auto scene = load_scene(*options);
  if (!scene.ok()) return report_failure(scene.status().message);
  report["load_s"] = since(load_started);
  for (const auto& note : scene->notes) std::cerr << "pbvr: " << note << "\n";
  render.dt = scene->dt;

  // Debug builds run with the validation layer (its messages are printed at the end).
#ifdef NDEBUG
  constexpr bool kValidation = false;
#else
  constexpr bool kValidation = true;
#endif
  const auto device_started = Clock::now();
  auto device = vk::create_device({.selector = args->get("device").value_or(""), .validation = kValidation});
  if (!device.ok()) return report_failure(device.status().message);
  report["setup"]["device_s"] = since(device_started);
  report["setup"]["device"] = (*device)->info.name;
  const bool terminal = isatty(STDOUT_FILENO) != 0;
  if (terminal) {
    render.progress = [](int done, int total) {
      std::printf("\rrepetitions %d/%d", done, total);
      std::fflush(stdout);
    };
  }

  const auto setup_started = Clock::now();
  core::Mesh mesh = std::move(scene->loaded.mesh);
  core::ScalarField scalar = std::move(scene->scalar);
  ModeRenderer mode_renderer;
  std::unique_ptr<vk::NodeRenderer> node_renderer;
  std::unique_ptr<vk::CellRenderer> cell_renderer;
  if (mode == "node") {
    if (merge != "off") {
      const double tolerance = core::default_merge_tolerance(mesh.view());
      const core::NodeMap map = core::find_coincident_nodes(mesh.view(), tolerance);
      if (merge == "on" || map.unique_count < mesh.node_count()) {
        auto merged = core::merge_coincident_nodes(mesh.view(), tolerance);
        if (!merged.ok()) return report_failure(merged.status().message);
        std::cerr << "pbvr: merged " << merged->merged_nodes << " coincident nodes (node particles need shared nodes; --merge-nodes off keeps them)\n";
        mesh = std::move(merged->mesh);
        auto s = core::select_scalar(mesh.view(), scene->field);
        if (!s.ok()) return report_failure(s.status().message);
        scalar = std::move(s).value();
      }
    }
    auto particles = core::build_node_particles(mesh.view(), scalar,
                                                density_name == "claim" ? core::NodeVolume::claim : core::NodeVolume::dual, render.shading);
    if (!particles.ok()) return report_failure(core::cat(options->input.string(), ": ", particles.status().message));
    report["setup"]["particles_s"] = since(setup_started);
    const auto upload_started = Clock::now();
    auto created = vk::NodeRenderer::create(**device, *particles);
    if (!created.ok()) return report_failure(created.status().message);
    node_renderer = std::move(created).value();
    report["setup"]["mesh_upload_s"] = since(upload_started);
    report["setup"]["nodes_without_particle"] = particles->without_particle;
    mode_renderer.set_table = [&](const core::TransferTable& t) { return node_renderer->set_transfer_function(t); };
    mode_renderer.render = [&](nlohmann::json& row) -> core::Result<core::Image> {
      vk::RenderStats stats;
      auto image = node_renderer->render(scene->camera, render, &stats);
      row.update(stats_json(stats));
      row["table_bytes"] = node_renderer->last_upload_bytes();
      return image;
    };
  } else {
    auto particles = core::build_cell_particles(mesh.view(), scalar);
    if (!particles.ok()) return report_failure(core::cat(options->input.string(), ": ", particles.status().message));
    report["setup"]["particles_s"] = since(setup_started);
    const auto upload_started = Clock::now();
    auto created = vk::CellRenderer::create(**device, *particles);
    if (!created.ok()) return report_failure(created.status().message);
    cell_renderer = std::move(created).value();
    report["setup"]["mesh_upload_s"] = since(upload_started);
    report["setup"]["cells_without_particles"] = particles->unusable_cells;
    mode_renderer.set_table = [&](const core::TransferTable& t) { return cell_renderer->set_transfer_function(t); };
    mode_renderer.render = [&](nlohmann::json& row) -> core::Result<core::Image> {
      vk::CellRenderStats stats;
      auto image = cell_renderer->render(scene->camera, render, *cell_settings, &stats);
      row.update(stats_json(stats));
      row["count_s"] = stats.count_s;
      row["expected_particles_per_repetition"] = stats.expected_particles;
      row["particle_radius"] = stats.radius;
      row["budget_applied"] = stats.budget_applied;
      if (stats.budget_applied) {
        std::cerr << "pbvr: --max-particles " << cell_settings->max_particles << " bites: radius enlarged to " << stats.radius << "\n";
      }
      return image;
    };
  }
  for (std::size_t k = 0; k < scene->tfs.size(); ++k) {
    const auto tf_started = Clock::now();
    const core::TransferTable table = core::tabulate(scene->tfs[k]);
    if (auto s = mode_renderer.set_table(table); !s.ok()) return report_failure(s.message);
    nlohmann::json row = {{"transfer_function", scene->tfs[k].name}, {"upload_s", since(tf_started)}};
    core::Result<core::Image> image = core::error(core::Code::internal, "not rendered");
    int repetitions = render.repetitions;
    if (*auto_target) {
      // Batches until the spread of their means says the noise is below the target.
      core::ErrorTarget target;
      target.rmse = **auto_target;
      target.max_repetitions = args->has("repetitions") ? render.repetitions : kAutoMaxRepetitions;
      const auto started = Clock::now();
      vk::RenderOptions batch = render;
      auto outcome = core::render_to_error(
          [&](int first, int count) {
            render.first_repetition = first;
            render.repetitions = count;
            return mode_renderer.render(row);
          },
          target);
      render = batch;
      if (!outcome.ok()) return report_failure(outcome.status().message);
      repetitions = outcome->repetitions;
      row["auto"] = {{"target_rmse", target.rmse}, {"mode", mode}, {"repetitions", outcome->repetitions},
                     {"estimated_rmse", outcome->estimated_rmse}, {"reached", outcome->reached}, {"seconds", since(started)}};
      row["repetitions"] = outcome->repetitions;
      if (!outcome->reached) {
        std::cerr << "pbvr: --auto " << target.rmse << ": estimated RMSE " << outcome->estimated_rmse << " after "
                  << outcome->repetitions << " repetitions (raise --repetitions)\n";
      }
      image = std::move(outcome->image);
    } else {
      image = mode_renderer.render(row);
    }
    if (terminal) std::printf("\r");
    if (!image.ok()) return report_failure(image.status().message);
    const auto out = numbered_output(options->output, k, scene->tfs.size());
    const auto write_started = Clock::now();
    if (auto s = core::write_image(*image, out, options->overwrite); !s.ok()) return report_failure(s.message);
    row["output"] = out.string();
    row["write_s"] = since(write_started);
    std::cout << "wrote " << out.string() << " (" << image->width << "x" << image->height << ", " << mode << " mode, R="
              << repetitions << ", " << row["particles_drawn"] << " particles, projection " << row["projection_s"] << " s)\n";
    if (row["particles_capped"] > 0) {
      std::cerr << "pbvr: " << row["particles_capped"] << " caps bit: particle radius above " << render.radius_cap_pixels
                << " px (--radius-cap)" << (mode == "cell" ? " or a cell above its particle cap" : "") << "\n";
    }
    report["renders"].push_back(row);
  }
  report["options"] = {{"mode", mode}, {"density", density_name}, {"sampler", args->get("sampler").value_or("uniform")},
                       {"repetitions", render.repetitions},
                       {"subpixel", render.subpixel_level}, {"seed", render.seed}, {"dt", render.dt},
                       {"size", {scene->camera.width, scene->camera.height}}};
  for (const auto& message : (*device)->validation_log()) std::cerr << "pbvr: validation: " << message << "\n";
  if (auto path = args->get("report")) {
    if (auto s = core::io::write_file_atomically(*path, report.dump(2) + "\n", options->overwrite); !s.ok()) return report_failure(s.message);
  }
  return 0;
}

}  // namespace pbvr::cli
