// How every phase grows with the mesh: generated tetrahedral boxes (n^3 cubes, 6 tetrahedra each,
// the field "blob") from 0.4M to 50M tetrahedra and hexahedral boxes, at 512 x 512, R = 16, the
// default camera: for each mesh and mode (node, cell uniform) the write and read of the mesh as a
// binary .vtu (with --read), the setup (particles) and upload, the first image, the TF change
// (median of 3 runs; 1 beyond 8M cells, where one run of the cell mode's count takes minutes),
// peak RSS and the renderer's device memory. Each (mesh, mode) runs in a child process of its
// own, so that its peak RSS is its own.
//   pbvr_bench_scale [REPORT.json|-] [--force] [--quick] [--read]
//   pbvr_bench_scale --case tet|hex N node|cell [--read]   (one case, JSON on stdout)
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/io/writers.h"
#include "core/particles/cell_particles.h"
#include "core/particles/node_particles.h"
#include "examples/bench/bench_util.h"
#include "examples/cli/huge_pages.h"
#include "vk/cell_renderer.h"
#include "vk/node_renderer.h"

namespace {

using namespace pbvr;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int kRepetitions = 16;

// Resident set now and at its peak, in bytes.
std::uint64_t rss_now() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}
std::uint64_t rss_peak() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;
}

// Exits with the error unless `s` is ok (as bench::must does for a result).
void check(const core::Status& s, const char* what) {
  if (!s.ok()) {
    std::cerr << what << ": " << s.message << "\n";
    std::exit(1);
  }
}

int run_case(const std::string& kind, int n, const std::string& mode, bool read) {
  const auto generate_started = Clock::now();
  core::Mesh mesh = bench::benchmark_box(n, kind == "hex" ? core::BoxCells::hexahedra : core::BoxCells::tetrahedra);
  nlohmann::json out = {{"kind", kind}, {"n", n}, {"mode", mode}, {"cells", mesh.cell_count()}, {"nodes", mesh.node_count()},
                        {"generate_s", since(generate_started)}};
  if (read) {
    const std::filesystem::path file = std::filesystem::temp_directory_path() / ("pbvr_scale_" + std::to_string(getpid()) + ".vtu");
    const auto write_started = Clock::now();
    check(core::io::write_vtu(mesh.view(), file), "write");
    out["write_s"] = since(write_started);
    out["file_bytes"] = std::filesystem::file_size(file);
    mesh = core::Mesh{};
    const auto read_started = Clock::now();
    auto loaded = core::io::read_mesh(file);
    std::filesystem::remove(file);
    mesh = std::move(bench::must(std::move(loaded), "read").mesh);
    out["read_s"] = since(read_started);
  }
  const std::uint64_t mesh_rss = rss_now();
  out["mesh_rss_bytes"] = mesh_rss;
  const core::MeshView view = mesh.view();
  const core::ScalarField scalar = *core::select_scalar(view, {"blob", core::FieldSelector::kMagnitude});
  const core::TransferTable table_a = core::tabulate(core::builtin_preset("viridis")->rescaled(scalar.min, scalar.max));
  core::TransferFunction tf_b = core::builtin_preset("cool to warm")->rescaled(scalar.min, scalar.max);
  tf_b.opacity = core::builtin_preset("viridis")->rescaled(scalar.min, scalar.max).opacity;
  const core::TransferTable table_b = core::tabulate(tf_b);
  const core::Camera camera = core::default_camera(core::bounds(view), 512, 512);
  vk::RenderOptions options;
  options.repetitions = kRepetitions;
  options.dt = core::mean_edge_length(view);
  auto device = bench::must(vk::create_device({}), "device");
  out["device"] = device->info.name;

  std::function<core::Status(const core::TransferTable&)> set_table;
  std::function<core::Result<core::Image>()> render;
  std::function<std::uint64_t()> device_bytes;
  std::unique_ptr<vk::NodeRenderer> node;
  std::unique_ptr<vk::CellRenderer> cell;
  vk::CellSettings cell_settings;  // uniform, 1-pixel radius, the automatic budget
  const auto setup_started = Clock::now();
  if (mode == "node") {
    auto particles = bench::must(core::build_node_particles(view, scalar, core::NodeVolume::dual, false), "node particles");
    out["setup_s"] = since(setup_started);
    const auto upload_started = Clock::now();
    node = bench::must(vk::NodeRenderer::create(*device, particles), "node renderer");
    out["upload_s"] = since(upload_started);
    set_table = [&](const core::TransferTable& t) { return node->set_transfer_function(t); };
    render = [&] { return node->render(camera, options); };
    device_bytes = [&] { return node->device_bytes(); };
  } else {
    auto particles = bench::must(core::build_cell_particles(view, scalar), "cell particles");
    out["setup_s"] = since(setup_started);
    const auto upload_started = Clock::now();
    cell = bench::must(vk::CellRenderer::create(*device, particles), "cell renderer");
    out["upload_s"] = since(upload_started);
    set_table = [&](const core::TransferTable& t) { return cell->set_transfer_function(t); };
    render = [&] { return cell->render(camera, options, cell_settings); };
    device_bytes = [&] { return cell->device_bytes(); };
  }
  const auto first_started = Clock::now();
  check(set_table(table_a), "table");
  bench::must(render(), "first image");
  out["first_image_s"] = since(first_started);
  const int runs = mesh.cell_count() > 8'000'000 ? 1 : 3;
  int k = 0;
  const bench::Timing change = bench::time_runs(0, runs, [&] {
    check(set_table(++k % 2 ? table_b : table_a), "table");
    bench::must(render(), "TF change");
  });
  out["tf_change"] = change.to_json();
  out["device_bytes"] = device_bytes();
  out["peak_rss_bytes"] = rss_peak();
  out["rss_beyond_mesh_per_cell"] = static_cast<double>(rss_peak() - mesh_rss) / static_cast<double>(mesh.cell_count());
  std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  pbvr::cli::prefer_huge_pages(argv);  // as the pbvr command does (its children inherit it)
  if (argc >= 5 && std::string(argv[1]) == "--case") {
    return run_case(argv[2], std::stoi(argv[3]), argv[4], argc > 5 && std::string(argv[5]) == "--read");
  }
  const auto args = bench::parse_args(argc, argv, "pbvr_bench_scale [REPORT.json|-] [--force] [--quick] [--read]", {"--read"});
  if (!args) return 2;
  const bool read = args->flags.count("--read") > 0;
  // (kind, n): tetrahedra 6 n^3 (0.38M, 1.3M, 6M, 24.6M, 50.2M), hexahedra n^3 (0.4M, 4.9M, 22M).
  std::vector<std::pair<std::string, int>> meshes = {{"tet", 40}, {"tet", 60}, {"tet", 100}, {"tet", 160}, {"tet", 203},
                                                     {"hex", 74}, {"hex", 170}, {"hex", 280}};
  if (args->quick) meshes = {{"tet", 20}, {"tet", 40}, {"hex", 40}};
  nlohmann::json report = {{"benchmark", "scale"}, {"machine", bench::machine()}, {"size", "512x512"},
                           {"repetitions", kRepetitions}, {"cases", nlohmann::json::array()}};
  for (const auto& [kind, n] : meshes) {
    for (const char* mode : {"node", "cell"}) {
      const std::string command = std::string(argv[0]) + " --case " + kind + " " + std::to_string(n) + " " + mode + (read ? " --read" : "");
      std::cerr << command << "\n";
      std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
      std::string text;
      char buffer[4096];
      while (pipe && fgets(buffer, sizeof buffer, pipe.get()) != nullptr) text += buffer;
      nlohmann::json row = nlohmann::json::parse(text, nullptr, false);
      if (row.is_discarded()) row = {{"kind", kind}, {"n", n}, {"mode", mode}, {"failed", true}};
      std::cerr << row.dump() << "\n";
      report["cases"].push_back(row);
    }
  }
  return bench::write_report(report, args->out, args->force);
}
