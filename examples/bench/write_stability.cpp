// Writes the stability suite's scenes (examples/bench/stability_scenes.h) as files the pbvr
// command reads, for benchmarks that run it (auto_bench.py --stability): per scene NAME.vtu
// (node field "T") and NAME_tf.json (a ParaView preset over [0, 1]), and scenes.json, a list of
// {"name", "mesh", "tf", "args"} where args are the options giving the scene's camera and dt.
//   pbvr_bench_stability OUT_DIR [--force]
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "core/io/writers.h"
#include "examples/bench/bench_util.h"
#include "examples/bench/stability_scenes.h"

namespace {

std::string exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string vector3(glm::dvec3 v) { return exact(v.x) + "," + exact(v.y) + "," + exact(v.z); }

}  // namespace

int main(int argc, char** argv) {
  using namespace pbvr;
  constexpr const char* kUsage = "pbvr_bench_stability OUT_DIR [--force]";
  const auto args = bench::parse_args(argc, argv, kUsage);
  if (!args || args->out == "-") {
    std::cerr << "usage: " << kUsage << "\n";
    return 2;
  }
  const std::filesystem::path dir = args->out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "pbvr_bench_stability: cannot create " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  nlohmann::json manifest = nlohmann::json::array();
  for (const std::string& name : bench::stability_scene_names()) {
    const bench::StabilityScene s = bench::must(bench::stability_scene(name, 96), "pbvr_bench_stability");
    const std::string mesh = name + ".vtu", tf = name + "_tf.json";
    if (auto st = core::io::write_vtu(s.mesh.view(), (dir / mesh).string(), {.overwrite = args->force}); !st.ok()) {
      std::cerr << "pbvr_bench_stability: " << st.message << "\n";
      return 1;
    }
    if (auto st = core::io::write_file_atomically((dir / tf).string(), core::preset_json(s.tf), args->force); !st.ok()) {
      std::cerr << "pbvr_bench_stability: " << st.message << "\n";
      return 1;
    }
    const core::Camera& c = s.camera;
    manifest.push_back({{"name", name},
                        {"mesh", mesh},
                        {"tf", tf},
                        {"args", {"--field", "T", "--eye", vector3(c.eye), "--target", vector3(c.target), "--up",
                                  vector3(c.up), "--fovy", exact(c.fovy_degrees), "--dt", exact(s.dt)}}});
  }
  return bench::write_report(manifest, (dir / "scenes.json").string(), args->force);
}
