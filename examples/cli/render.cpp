// pbvr render FILE --field NAME --tf TF.json [--tf TF2.json ...] [--range lo,hi] [camera]
//   --size WxH --dt DT --mode node --repetitions R --subpixel L --density claim|dual --seed S
//   -o OUT.exr|OUT.png [--report FILE.json] [--shading] [--background r,g,b] [--force]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/geometry.h"
#include "core/io/parse.h"
#include "core/io/writers.h"
#include "core/merge.h"
#include "core/node_particles.h"
#include "examples/cli/commands.h"
#include "examples/cli/scene_options.h"
#include "vk/node_renderer.h"

namespace pbvr::cli {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

core::Result<int> int_option(const Args& args, const char* name, int fallback, int lo, int hi) {
  const auto v = args.get(name);
  if (!v) return fallback;
  std::int64_t x = 0;
  if (!core::io::parse_number(*v, x) || x < lo || x > hi) {
    return core::error(core::Code::invalid_argument, core::cat("--", name, ": '", *v, "' is not an integer in [", lo, ", ", hi, "]"));
  }
  return static_cast<int>(x);
}

core::Result<double> real_option(const Args& args, const char* name, double fallback) {
  const auto v = args.get(name);
  if (!v) return fallback;
  double x = 0;
  if (!core::io::parse_number(*v, x) || !std::isfinite(x) || x < 0) {
    return core::error(core::Code::invalid_argument, core::cat("--", name, ": '", *v, "' is not a non-negative number"));
  }
  return x;
}

core::Result<vk::RenderOptions> render_options(const Args& args) {
  vk::RenderOptions r;
  PBVR_ASSIGN_OR_RETURN(r.repetitions, int_option(args, "repetitions", 16, 1, 1 << 20));
  PBVR_ASSIGN_OR_RETURN(r.subpixel_level, int_option(args, "subpixel", 1, 1, 8));
  PBVR_ASSIGN_OR_RETURN(const int seed, int_option(args, "seed", 0, 0, 2147483647));
  r.seed = static_cast<std::uint32_t>(seed);
  PBVR_ASSIGN_OR_RETURN(r.radius_cap_pixels, real_option(args, "radius-cap", r.radius_cap_pixels));
  PBVR_ASSIGN_OR_RETURN(r.line_radius, real_option(args, "line-radius", 0.0));
  PBVR_ASSIGN_OR_RETURN(r.line_radius_pixels, real_option(args, "line-radius-px", 1.0));
  return r;
}

}  // namespace

int run_render(std::span<char* const> argv) {
  std::vector<OptionSpec> specs = scene_option_specs();
  for (const char* flag : {"shading"}) specs.push_back({flag, false});
  for (const char* value : {"mode", "repetitions", "subpixel", "density", "seed", "report", "radius-cap", "line-radius",
                            "line-radius-px", "merge-nodes", "device"}) {
    specs.push_back({value, true});
  }
  auto args = parse_args(argv, specs, "render");
  if (!args.ok()) return report_failure(args.status().message);
  auto options = scene_options(*args);
  if (!options.ok()) return report_failure(options.status().message);
  const std::string mode = args->get("mode").value_or("node");
  if (mode != "node") return report_failure(core::cat("--mode ", mode, ": only 'node' is available (the cell mode comes with issue 5)"));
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

  const auto setup_started = Clock::now();
  core::Mesh mesh = std::move(scene->loaded.mesh);
  core::ScalarField scalar = std::move(scene->scalar);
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
  const double particles_s = since(setup_started);
  const auto device_started = Clock::now();
  // Debug builds run with the validation layer (its messages are printed at the end).
#ifdef NDEBUG
  constexpr bool kValidation = false;
#else
  constexpr bool kValidation = true;
#endif
  auto device = vk::create_device({.selector = args->get("device").value_or(""), .validation = kValidation});
  if (!device.ok()) return report_failure(device.status().message);
  const double device_s = since(device_started);
  const auto upload_started = Clock::now();
  auto renderer = vk::NodeRenderer::create(**device, *particles);
  if (!renderer.ok()) return report_failure(renderer.status().message);
  report["setup"] = {{"node_particles_s", particles_s}, {"device_s", device_s}, {"mesh_upload_s", since(upload_started)},
                     {"device", (*device)->info.name}, {"nodes", particles->nodes.size()},
                     {"nodes_without_particle", particles->without_particle}};
  const bool terminal = isatty(STDOUT_FILENO) != 0;
  if (terminal) {
    render.progress = [](int done, int total) {
      std::printf("\rrepetitions %d/%d", done, total);
      std::fflush(stdout);
    };
  }
  for (std::size_t k = 0; k < scene->tfs.size(); ++k) {
    const auto tf_started = Clock::now();
    const core::TransferTable table = core::tabulate(scene->tfs[k]);
    if (auto s = (*renderer)->set_transfer_function(table); !s.ok()) return report_failure(s.message);
    const double upload_s = since(tf_started);
    vk::RenderStats stats;
    auto image = (*renderer)->render(scene->camera, render, &stats);
    if (terminal) std::printf("\r");
    if (!image.ok()) return report_failure(image.status().message);
    const auto out = numbered_output(options->output, k, scene->tfs.size());
    const auto write_started = Clock::now();
    if (auto s = core::write_image(*image, out, options->overwrite); !s.ok()) return report_failure(s.message);
    report["renders"].push_back({{"output", out.string()},
                                 {"transfer_function", scene->tfs[k].name},
                                 {"upload_s", upload_s + stats.upload_s},
                                 {"projection_s", stats.projection_s},
                                 {"device_projection_s", stats.device_projection_s},
                                 {"readback_s", stats.readback_s},
                                 {"write_s", since(write_started)},
                                 {"table_bytes", (*renderer)->last_upload_bytes()},
                                 {"particles_drawn", stats.drawn},
                                 {"particles_capped", stats.capped},
                                 {"particles_culled", stats.culled},
                                 {"particles_skipped_alpha_zero", stats.skipped_alpha},
                                 {"passes", stats.passes}});
    std::cout << "wrote " << out.string() << " (" << image->width << "x" << image->height << ", R=" << render.repetitions
              << ", " << stats.drawn << " particles, projection " << stats.projection_s << " s)\n";
    if (stats.capped > 0) std::cerr << "pbvr: " << stats.capped << " particles capped at " << render.radius_cap_pixels << " px radius (--radius-cap)\n";
  }
  report["options"] = {{"mode", mode}, {"density", density_name}, {"repetitions", render.repetitions},
                       {"subpixel", render.subpixel_level}, {"seed", render.seed}, {"dt", render.dt},
                       {"size", {scene->camera.width, scene->camera.height}}};
  for (const auto& message : (*device)->validation_log()) std::cerr << "pbvr: validation: " << message << "\n";
  if (auto path = args->get("report")) {
    if (auto s = core::io::write_file_atomically(*path, report.dump(2) + "\n", options->overwrite); !s.ok()) return report_failure(s.message);
  }
  return 0;
}

}  // namespace pbvr::cli
