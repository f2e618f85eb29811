// Process 1 (node particles) on the device: initial draw, TF change, particles per second and
// PSNR against the reference integrator, on bluntfin (187,395 tets) and the 384,000-tet box at
// 512 x 512 for R = 1, 4, 16, 64; plus the splat phase against a plain multithreaded C++ splat
// loop over the same particles (core::NodeKernel, the same shared sources).
//   pbvr_bench_node [REPORT.json|-] [--force] [--quick]
#include <atomic>
#include <chrono>
#include <iostream>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/mesh/merge.h"
#include "core/particles/node_particles.h"
#include "core/particles/splat_cpu.h"
#include "core/reference/reference.h"
#include "examples/bench/bench_util.h"
#include "vk/node_renderer.h"

namespace {

using namespace pbvr;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json run_scene(vk::Device& device, const std::string& name, core::Mesh mesh, const std::string& field, bool quick) {
  std::cerr << name << ":\n";
  if (auto merged = bench::must(core::merge_if_coincident(mesh.view(), core::default_merge_tolerance(mesh.view())), "merge")) {
    mesh = std::move(merged->mesh);
  }
  const core::MeshView view = mesh.view();
  const core::ScalarField scalar = *core::select_scalar(view, {field, core::FieldSelector::kMagnitude});
  const core::TransferFunction tf_a = core::builtin_preset("viridis")->rescaled(scalar.min, scalar.max);
  // The TF change: another colour map with the same opacity ramp (a node-mode TF change costs the
  // same whatever the opacity: a table upload and a projection).
  core::TransferFunction tf_b = core::builtin_preset("cool to warm")->rescaled(scalar.min, scalar.max);
  tf_b.opacity = tf_a.opacity;
  const core::Camera camera = core::default_camera(core::bounds(view), 512, 512);
  const double dt = core::mean_edge_length(view);
  nlohmann::json out = {{"scene", name}, {"cells", mesh.cell_count()}, {"nodes", mesh.node_count()}, {"size", "512x512"}};

  const auto ref_started = Clock::now();
  auto scene = core::ReferenceScene::build(view, scalar);
  core::ReferenceOptions ro;
  ro.dt = dt;
  const core::Image reference = *scene->render(tf_a, camera, ro);
  out["reference_s"] = since(ref_started);

  for (core::NodeVolume density : {core::NodeVolume::dual, core::NodeVolume::claim}) {
    const std::string dname = density == core::NodeVolume::dual ? "dual" : "claim";
    const auto setup_started = Clock::now();
    auto particles = core::build_node_particles(view, scalar, density, false);
    const double setup_s = since(setup_started);
    const auto upload_started = Clock::now();
    auto renderer = vk::NodeRenderer::create(device, *particles);
    const double upload_s = since(upload_started);
    const core::TransferTable table_a = core::tabulate(tf_a), table_b = core::tabulate(tf_b);
    for (int r : {1, 4, 16, 64}) {
      if (quick && r == 64) continue;
      vk::RenderOptions o;
      o.repetitions = r;
      o.dt = dt;
      vk::RenderStats stats;
      const auto first_started = Clock::now();
      (void)(*renderer)->set_transfer_function(table_a);
      const core::Image image = *(*renderer)->render(camera, o, &stats);
      const double initial_s = setup_s + upload_s + since(first_started);
      const double psnr = core::compare_rgb(image, reference)->psnr;
      // TF change: table upload and projection, alternating the two TFs.
      bool flip = false;
      const bench::Timing change = bench::time_runs(1, quick ? 3 : 9, [&] {
        flip = !flip;
        (void)(*renderer)->set_transfer_function(flip ? table_b : table_a);
        (void)(*renderer)->render(camera, o, &stats);
      });
      nlohmann::json row = {{"density", dname}, {"repetitions", r}, {"psnr_db", psnr}, {"initial_draw_s", initial_s},
                            {"tf_change", change.to_json()}, {"particles", stats.drawn},
                            {"particles_per_s", static_cast<double>(stats.drawn) / change.median()},
                            {"samples_tested", stats.samples_tested},
                            {"samples_tested_per_s", static_cast<double>(stats.samples_tested) / change.median()}};
      std::cerr << "  " << dname << " R=" << r << ": PSNR " << psnr << " dB, initial " << initial_s << " s, TF change "
                << change.median() << " s\n";
      out["runs"].push_back(row);
    }
    if (density != core::NodeVolume::dual) continue;
    // Phases at R = 16, and the C++ baseline over the same particles.
    vk::RenderOptions o;
    o.repetitions = 16;
    o.dt = dt;
    o.profile_phases = true;
    vk::RenderStats stats;
    (void)(*renderer)->set_transfer_function(table_a);
    (void)(*renderer)->render(camera, o, &stats);
    // Medians over five profiled renders.
    std::vector<double> clear_s, splat_s, accumulate_s;
    for (int run = 0; run < 5; ++run) {
      (void)(*renderer)->render(camera, o, &stats);
      clear_s.push_back(stats.clear_s);
      splat_s.push_back(stats.splat_s);
      accumulate_s.push_back(stats.accumulate_s);
    }
    const gpu::RenderParams params = core::render_params(camera, table_a, o);
    const core::NodeKernel kernel(*particles, table_a.entries, params);
    std::vector<std::atomic<std::uint64_t>> samples(std::size_t{params.sample_count} * 16);
    const bench::Timing cpu = bench::time_runs(1, 3, [&] {
      for (auto& s : samples) s.store(~std::uint64_t{0}, std::memory_order_relaxed);
      tbb::parallel_for(tbb::blocked_range2d<std::uint32_t>(0, 16, 1, 0, static_cast<std::uint32_t>(particles->nodes.size()), 4096),
                        [&](const auto& range) {
                          for (std::uint32_t rep = range.rows().begin(); rep != range.rows().end(); ++rep) {
                            for (std::uint32_t n = range.cols().begin(); n != range.cols().end(); ++n) {
                              if (auto p = kernel.particle(n, rep)) {
                                kernel.splat(*p, 0u, samples.data() + std::size_t{rep} * params.sample_count);
                              }
                            }
                          }
                        });
    });
    const double clear = bench::Timing{clear_s}.median(), splat = bench::Timing{splat_s}.median(),
                 accumulate = bench::Timing{accumulate_s}.median();
    out["phases_r16"] = {{"clear_s", clear}, {"splat_s", splat}, {"accumulate_s", accumulate},
                         {"cpu_baseline_clear_and_splat", cpu.to_json()}};
    std::cerr << "  phases at R=16 (medians of 5): clear " << clear << " s, splat " << splat << " s, accumulate " << accumulate
              << " s; C++ baseline clear+splat " << cpu.median() << " s\n";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = bench::parse_args(argc, argv, "pbvr_bench_node [REPORT.json|-] [--force] [--quick]");
  if (!args) return 2;
  const bool quick = args->quick;
  auto device = vk::create_device({});
  if (!device.ok()) {
    std::cerr << "pbvr_bench_node: " << device.status().message << "\n";
    return 1;
  }
  nlohmann::json report = {{"benchmark", "node particles (process 1)"}, {"machine", bench::machine()}, {"device", (*device)->info.name}};
  auto bluntfin = core::io::read_mesh(std::string(PBVR_DATA_DIR) + "/vtk/bluntfin_tets.vtu");
  if (!bluntfin.ok()) {
    std::cerr << "pbvr_bench_node: " << bluntfin.status().message << "\n";
    return 1;
  }
  report["results"].push_back(run_scene(**device, "bluntfin_tets Density", std::move(bluntfin->mesh), "Density", quick));
  report["results"].push_back(run_scene(**device, "box 40^3 x 6 tets, blob", bench::benchmark_box(), "blob", quick));
  return bench::write_report(report, args->out, args->force);
}
