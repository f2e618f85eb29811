#include "examples/bench/bench_util.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <thread>

#include <glm/geometric.hpp>

#include "core/io/writers.h"
#include "core/mesh/generate.h"

namespace pbvr::bench {

std::optional<Args> parse_args(int argc, char** argv, const std::string& usage, std::initializer_list<const char*> extra) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--force") args.force = true;
    else if (a == "--quick") args.quick = true;
    else if (std::find(extra.begin(), extra.end(), a) != extra.end()) args.flags.insert(a);
    else if (a.size() > 1 && a[0] == '-') {
      std::cerr << "unknown option " << a << "\nusage: " << usage << "\n";
      return std::nullopt;
    } else args.out = a;
  }
  return args;
}

double Timing::median() const {
  std::vector<double> s = seconds;
  std::sort(s.begin(), s.end());
  if (s.empty()) return 0.0;
  return s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
}
double Timing::min() const { return seconds.empty() ? 0.0 : *std::min_element(seconds.begin(), seconds.end()); }
double Timing::max() const { return seconds.empty() ? 0.0 : *std::max_element(seconds.begin(), seconds.end()); }

nlohmann::json Timing::to_json() const {
  return {{"median_s", median()}, {"min_s", min()}, {"max_s", max()}, {"runs", seconds}};
}

Timing time_runs(int warmups, int runs, const std::function<void()>& body) {
  for (int k = 0; k < warmups; ++k) body();
  Timing t;
  for (int k = 0; k < runs; ++k) {
    const auto start = std::chrono::steady_clock::now();
    body();
    t.seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return t;
}

nlohmann::json machine() {
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  return {{"cpu", cpu}, {"hardware_threads", std::thread::hardware_concurrency()}};
}

core::TransferFunction opaque_tf(core::TransferFunction base) {
  base.opacity = {{0.0, 0.0}, {0.2, 0.85}, {1.0, 0.85}};
  return base;
}

core::TransferFunction peaks_tf(core::TransferFunction base) {
  base.opacity = {{0.0, 0.0}};
  for (const double at : {0.3, 0.55, 0.8}) {
    base.opacity.push_back({at - 0.01, 0.0});
    base.opacity.push_back({at, 0.6});
    base.opacity.push_back({at + 0.01, 0.0});
  }
  base.opacity.push_back({1.0, 0.0});
  return base;
}

core::TransferFunction oscillating_tf() {
  core::TransferFunction tf;
  tf.name = "256 points";
  for (int k = 0; k < 256; ++k) {
    const double s = k / 255.0;
    tf.colors.push_back({s, glm::dvec3(0.5 + 0.5 * std::sin(20.0 * s), s, 1.0 - s)});
    tf.opacity.push_back({s, 0.3 * (0.5 + 0.5 * std::sin(31.0 * s)) * s});
  }
  return tf;
}

core::Mesh benchmark_box(int n, core::BoxCells kind) {
  core::Mesh m = core::box_mesh({n, n, n}, {-1, -1, -1}, {1, 1, 1}, kind);
  std::vector<double> blob(m.node_count());
  const core::MeshView v = m.view();
  for (std::int64_t i = 0; i < m.node_count(); ++i) {
    const glm::dvec3 p = v.point(i);
    const glm::dvec3 a = p - glm::dvec3(0.3, 0.2, 0.0), b = p + glm::dvec3(0.35, 0.25, 0.1);
    blob[i] = 0.9 * std::exp(-glm::dot(a, a) / 0.18) + 0.6 * std::exp(-glm::dot(b, b) / 0.08);
  }
  m.fields.push_back({"blob", core::Association::node, core::DataArray::from(blob)});
  return m;
}

int write_report(const nlohmann::json& report, const std::string& path, bool overwrite) {
  const std::string text = report.dump(2) + "\n";
  if (path == "-") {
    std::cout << text;
    return 0;
  }
  if (auto s = core::io::write_file_atomically(path, text, overwrite); !s.ok()) {
    std::cerr << "pbvr bench: " << s.message << "\n";
    return 1;
  }
  std::cerr << "report written to " << path << "\n";
  return 0;
}

}  // namespace pbvr::bench
