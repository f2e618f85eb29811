// Shared pieces of the benchmarks: timing with warm-up and medians, the machine description,
// the benchmark scenes.
#pragma once

#include <cstdlib>
#include <functional>
#include <iostream>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/color/transfer_function.h"
#include "core/mesh/generate.h"
#include "core/mesh/mesh.h"
#include "core/status.h"

namespace pbvr::bench {

struct Timing {
  std::vector<double> seconds;  // measured runs (after the warm-up)
  double median() const;
  double min() const;
  double max() const;
  nlohmann::json to_json() const;
};

// Runs `body` warmups + runs times and times the last `runs`.
Timing time_runs(int warmups, int runs, const std::function<void()>& body);

// CPU model, core count, OS: what the numbers were measured on.
nlohmann::json machine();

// The generated benchmark box: 40^3 hexahedra split into 384,000 tetrahedra (68,921 nodes) on
// [-1, 1]^3, with the smooth node field "blob" (a sum of two Gaussians, in [0, 1]).
// With BoxCells::hexahedra, the n^3 hexahedra themselves.
core::Mesh benchmark_box(int cells_per_side = 40, core::BoxCells kind = core::BoxCells::tetrahedra);

// The TFs of the scenes where the methods fail (docs/accuracy.md), over [0, 1] (rescale them to
// the data), shared by the stability suite and pbvr_bench_sweep: `base` with its opacity replaced
// by 0.85 per dt from 0.2 of the range on (opaque), or by three peaks of 0.6, 2 % of the range wide
// each (peaks); and a 256-point TF whose colour and opacity oscillate (as KVS's TFs are tabulated).
core::TransferFunction opaque_tf(core::TransferFunction base);
core::TransferFunction peaks_tf(core::TransferFunction base);
core::TransferFunction oscillating_tf();

// A benchmark's command line: [OUT] [--force] [--quick] (OUT: what it writes, "-" for stdout
// unless the benchmark needs a file). An unknown option prints the usage and gives nothing.
struct Args {
  std::string out = "-";
  bool force = false, quick = false;
  std::set<std::string> flags;  // of the benchmark's own flags (`extra`), those given
};
std::optional<Args> parse_args(int argc, char** argv, const std::string& usage, std::initializer_list<const char*> extra = {});

// A result the benchmark cannot go on without: its value, or `what` and the error on stderr and
// exit status 1 (benchmarks are tools run by hand, not library code).
template <typename T>
T must(core::Result<T> r, const char* what) {
  if (!r.ok()) {
    std::cerr << what << ": " << r.status().message << "\n";
    std::exit(1);
  }
  return std::move(r).value();
}

// Writes `report` to `path` (refusing to overwrite unless `overwrite`) or stdout for "-".
int write_report(const nlohmann::json& report, const std::string& path, bool overwrite);

}  // namespace pbvr::bench
