// Speed against accuracy: every mode (node claim, node dual, cell uniform, cell
// Metropolis) at R = 1 ... 256 and L = 1 ... 3 on bluntfin, the 384,000-tet box and a mixed-cell
// MFEM step, 512 x 512: the time per image (a TF set and a render, so cell particles' count pass
// is in it; the particles' setup is not) and its RMSE / PSNR against the reference integrator.
// Writes CSV rows (one per image) and a JSON report; the chart is docs/bench/plot_sweep.py.
// (pbvr render --auto is measured through the CLI itself: examples/bench/auto_bench.py.)
//   pbvr_bench_sweep OUT_PREFIX [--force] [--quick] [--opaque | --peaks | --tf256 | --dt20]
// The TF is viridis over the field's range (a ramp) or one of the harder ones of the stability
// suite (bench_util.h): --opaque, --peaks, --tf256, or the ramp with --dt20 (dt a twentieth of the
// mean edge). The harder ones run at L = 1 only. Colours are composited in linear light.
// Times: the median of up to 3 runs after a warm-up per mode and scene; a configuration whose
// first run takes over 2 s is run once more only (the sweep stays under ~20 minutes on 2 cores).
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/io/writers.h"
#include "core/mesh/merge.h"
#include "core/particles/cell_particles.h"
#include "core/particles/node_particles.h"
#include "core/reference/reference.h"
#include "examples/bench/bench_util.h"
#include "vk/cell_renderer.h"
#include "vk/node_renderer.h"

namespace {

using namespace pbvr;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

using bench::must;

// One mode on one scene: set the TF and render with the options.
using Render = std::function<core::Result<core::Image>(const vk::RenderOptions&)>;

struct Scene {
  std::string name;
  core::Mesh mesh;     // merged for node particles (the cell modes take it too: same geometry)
  core::ScalarField scalar;
  core::TransferFunction tf;
  core::Camera camera;
  double dt = 0.0;
};

// The sweep's TF: the ramp or one of bench_util's harder ones (and dt / 20).
struct TfChoice {
  std::string name = "ramp";
  double dt_factor = 1.0;
};

Scene load(const std::string& name, core::Mesh mesh, const std::string& field, int pixels, const TfChoice& choice) {
  Scene s;
  s.name = name;
  if (auto merged = must(core::merge_if_coincident(mesh.view(), core::default_merge_tolerance(mesh.view())), "merge")) {
    mesh = std::move(merged->mesh);
  }
  s.mesh = std::move(mesh);
  s.scalar = must(core::select_scalar(s.mesh.view(), {field, core::FieldSelector::kMagnitude}), "field");
  const core::TransferFunction ramp = *core::builtin_preset("viridis");
  const core::TransferFunction tf = choice.name == "opaque" ? bench::opaque_tf(ramp)
                                    : choice.name == "peaks"  ? bench::peaks_tf(ramp)
                                    : choice.name == "tf256"  ? bench::oscillating_tf()
                                                              : ramp;
  s.tf = tf.rescaled(s.scalar.min, s.scalar.max);
  s.tf.convention = core::ColorConvention::linear;  // as every accuracy table in docs/ (--color-space linear)
  s.camera = core::default_camera(core::bounds(s.mesh.view()), pixels, pixels);
  s.dt = core::mean_edge_length(s.mesh.view()) * choice.dt_factor;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "pbvr_bench_sweep OUT_PREFIX [--force] [--quick] [--opaque | --peaks | --tf256 | --dt20]";
  const auto args = bench::parse_args(argc, argv, usage, {"--opaque", "--peaks", "--tf256", "--dt20"});
  if (!args) return 2;
  if (args->out == "-" || args->flags.size() > 1) {
    std::cerr << "usage: " << usage << "\n";
    return 2;
  }
  const std::string& prefix = args->out;
  const bool quick = args->quick, force = args->force;
  TfChoice choice;
  if (!args->flags.empty()) choice.name = args->flags.begin()->substr(2);
  if (choice.name == "dt20") choice.dt_factor = 1.0 / 20.0;
  const bool harder = choice.name != "ramp";
  const int pixels = quick ? 128 : 512;
  const std::vector<int> reps = quick ? std::vector<int>{1, 4} : std::vector<int>{1, 4, 16, 64, 256};
  const std::vector<int> levels = quick || harder ? std::vector<int>{1} : std::vector<int>{1, 2, 3};
  auto device = must(vk::create_device({}), "device");

  std::vector<Scene> scenes;
  scenes.push_back(load("bluntfin", must(core::io::read_mesh(std::string(PBVR_DATA_DIR) + "/vtk/bluntfin_tets.vtu"), "bluntfin").mesh,
                        "Density", pixels, choice));
  scenes.push_back(load("box384k", bench::benchmark_box(), "blob", pixels, choice));
  {
    auto series = must(core::io::read_series(std::string(PBVR_DATA_DIR) + "/mfem/fichera16/heat.pvd"), "fichera16");
    scenes.push_back(load("fichera16_step4", must(core::io::read_series_step(series, 4), "fichera16 step").mesh, "T", pixels, choice));
  }

  nlohmann::json report = {{"benchmark", "speed against accuracy: modes x R x L"},
                           {"tf", choice.name},
                           {"machine", bench::machine()},
                           {"device", device->info.name},
                           {"size", pixels}};
  std::string csv = "scene,mode,R,L,seconds,rmse,psnr_db\n";
  for (const Scene& scene : scenes) {
    std::cerr << scene.name << ": reference ...\n";
    const auto scene_ref = must(core::ReferenceScene::build(scene.mesh.view(), scene.scalar), "reference");
    core::ReferenceOptions ro;
    ro.dt = scene.dt;
    const auto ref_started = Clock::now();
    const core::Image reference = must(scene_ref.render(scene.tf, scene.camera, ro), "reference");
    nlohmann::json scene_report = {{"scene", scene.name}, {"cells", scene.mesh.cell_count()}, {"nodes", scene.mesh.node_count()},
                                   {"reference_s", since(ref_started)}};
    const core::TransferTable table = core::tabulate(scene.tf);

    // The four modes, each a TF upload and a render.
    std::vector<std::pair<std::string, Render>> modes;
    std::vector<std::unique_ptr<vk::NodeRenderer>> node_renderers;
    for (const auto density : {core::NodeVolume::claim, core::NodeVolume::dual}) {
      auto particles = must(core::build_node_particles(scene.mesh.view(), scene.scalar, density, false), "node particles");
      node_renderers.push_back(must(vk::NodeRenderer::create(*device, particles), "node renderer"));
      vk::NodeRenderer* r = node_renderers.back().get();
      modes.emplace_back(density == core::NodeVolume::claim ? "node claim" : "node dual", [r, &table, &scene](const vk::RenderOptions& o) {
        if (auto s = r->set_transfer_function(table); !s.ok()) return core::Result<core::Image>(s);
        return r->render(scene.camera, o);
      });
    }
    auto cell_particles = must(core::build_cell_particles(scene.mesh.view(), scene.scalar), "cell particles");
    auto cell_renderer = must(vk::CellRenderer::create(*device, cell_particles), "cell renderer");
    for (const auto sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
      vk::CellSettings settings;
      settings.sampler = sampler;
      modes.emplace_back(sampler == vk::Sampler::uniform ? "cell uniform" : "cell metropolis",
                         [r = cell_renderer.get(), settings, &table, &scene](const vk::RenderOptions& o) {
                           if (auto s = r->set_transfer_function(table); !s.ok()) return core::Result<core::Image>(s);
                           return r->render(scene.camera, o, settings);
                         });
    }

    for (const auto& [mode, render] : modes) {
      vk::RenderOptions o;
      o.dt = scene.dt;
      o.repetitions = 1;
      (void)must(render(o), "warm-up");
      for (const int level : levels) {
        for (const int r : reps) {
          o.repetitions = r;
          o.subpixel_level = level;
          bench::Timing timing;
          core::Image image;
          for (int run = 0; run < 3; ++run) {
            const auto started = Clock::now();
            image = must(render(o), "render");
            timing.seconds.push_back(since(started));
            if (timing.seconds.front() > 2.0 && run >= 1) break;
          }
          const core::ImageDistance d = must(core::compare_rgb(image, reference), "compare");
          std::cerr << "  " << mode << " R=" << r << " L=" << level << ": " << timing.median() << " s, " << d.psnr << " dB\n";
          csv += core::cat(scene.name, ",", mode, ",", r, ",", level, ",", timing.median(), ",", d.rmse, ",", d.psnr, "\n");
          scene_report["images"].push_back({{"mode", mode}, {"R", r}, {"L", level}, {"time", timing.to_json()}, {"rmse", d.rmse},
                                            {"psnr_db", d.psnr}});
        }
      }
    }

    report["scenes"].push_back(scene_report);
  }
  if (auto s = core::io::write_file_atomically(prefix + ".csv", csv, force); !s.ok()) {
    std::cerr << "pbvr_bench_sweep: " << s.message << "\n";
    return 1;
  }
  return bench::write_report(report, prefix + ".json", force);
}
