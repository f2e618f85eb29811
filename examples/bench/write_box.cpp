// Writes the benchmark box (bench::benchmark_box: 40^3 hexahedra split into 384,000 Kuhn
// tetrahedra, node field "blob") as an uncompressed .vtu, the form other renderers' harnesses
// read (the KVS side of kvs_side_by_side.py among them).
//   pbvr_bench_box OUT.vtu [--force] [--unit-cells]
// --unit-cells: coordinates on [0, n]^3 (cells of edge 1, as KVS's own test volumes) instead of
// [-1, 1]^3; the field is the same at each node.
#include <iostream>

#include "core/io/writers.h"
#include "examples/bench/bench_util.h"

int main(int argc, char** argv) {
  using namespace pbvr;
  const auto args = bench::parse_args(argc, argv, "pbvr_bench_box OUT.vtu [--force] [--unit-cells]", {"--unit-cells"});
  if (!args || args->out == "-") {
    std::cerr << "usage: pbvr_bench_box OUT.vtu [--force] [--unit-cells]\n";
    return 2;
  }
  constexpr int kCells = 40;
  core::Mesh box = bench::benchmark_box(kCells);
  if (args->flags.count("--unit-cells")) {
    auto* p = box.points.data_as<double>();
    for (std::int64_t i = 0; i < 3 * box.node_count(); ++i) p[i] = (p[i] + 1.0) * 0.5 * kCells;
  }
  if (auto s = core::io::write_vtu(box.view(), args->out, {.overwrite = args->force}); !s.ok()) {
    std::cerr << "pbvr_bench_box: " << s.message << "\n";
    return 1;
  }
  std::cerr << "wrote " << args->out << ": " << box.cell_count() << " tetrahedra, " << box.node_count() << " nodes\n";
  return 0;
}
