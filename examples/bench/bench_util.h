// Shared pieces of the benchmarks: timing with warm-up and medians, the machine description,
// the benchmark scenes.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh.h"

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
core::Mesh benchmark_box(int cells_per_side = 40);

// Writes `report` to `path` (refusing to overwrite unless `overwrite`) or stdout for "-".
int write_report(const nlohmann::json& report, const std::string& path, bool overwrite);

}  // namespace pbvr::bench
