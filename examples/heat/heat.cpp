// pbvr_heat: a small explicit heat solver on a tetrahedral mesh that renders every step in situ
// through pbvr, coupled the way a solver would couple it: its own plain arrays, the C ABI through
// the header-only wrapper (pbvr.hpp), nothing else of pbvr.
//
//   pbvr_heat [--out DIR] [--steps N] [--cells N] [--size WxH] [--repetitions R]
//             [--tf-change-at K] [--save-data] [--force]
//
// The box [0,1]^3 is n^3 hexahedra on the (n+1)^3 node lattice, each split into 6 tetrahedra
// around its main diagonal (Kuhn's split, conforming across cells). The temperature T lives on the
// nodes: dT/dt = kappa * laplace(T) + q, with the 7-point finite-difference Laplacian on the
// lattice, explicit Euler at 0.9 of the stability limit, T = 0 on the boundary, and q a Gaussian
// heat source circling the box. Each pbvr step is `kSubsteps` solver steps.
//
// The transfer function is a ParaView preset file the solver writes into DIR (heat_tf.json). With
// --tf-change-at K it replaces the file after step K as a user would (write, then rename) and
// asks pbvr to apply it now (pbvr_steer): the latest step is re-rendered as NAME_tf1.png without
// waiting for the next step. The exit status is 1 when any pbvr call failed (the run goes on).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "pbvr.hpp"

namespace {

constexpr int kSubsteps = 10;
constexpr double kKappa = 0.05;
constexpr double kPi = 3.14159265358979323846;

struct Args {
  std::string out = "out/heat";
  int steps = 20;
  int cells = 16;
  int width = 256, height = 256;
  int repetitions = 16;
  int tf_change_at = -1;
  bool save_data = false;
  bool force = false;
};

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    auto number = [&](int& out) {
      if (value == nullptr) return false;
      out = std::atoi(value);
      ++i;
      return true;
    };
    bool ok = true;
    if (flag == "--out" && value != nullptr) a.out = argv[++i];
    else if (flag == "--steps") ok = number(a.steps) && a.steps > 0;
    else if (flag == "--cells") ok = number(a.cells) && a.cells >= 2 && a.cells <= 128;
    else if (flag == "--repetitions") ok = number(a.repetitions) && a.repetitions > 0;
    else if (flag == "--tf-change-at") ok = number(a.tf_change_at);
    else if (flag == "--size" && value != nullptr) ok = std::sscanf(argv[++i], "%dx%d", &a.width, &a.height) == 2;
    else if (flag == "--save-data") a.save_data = true;
    else if (flag == "--force") a.force = true;
    else ok = false;
    if (!ok) {
      std::cerr << "pbvr_heat: bad argument '" << flag << "'\n"
                << "usage: pbvr_heat [--out DIR] [--steps N] [--cells N] [--size WxH] [--repetitions R] "
                   "[--tf-change-at K] [--save-data] [--force]\n";
      return false;
    }
  }
  return true;
}

// A ParaView colour-map preset over T in [0, 1]: colours and opacity per unit ray length.
std::string preset(const char* name, const char* rgb_points, double max_alpha) {
  char points[128];
  std::snprintf(points, sizeof points, "[0, 0, 0.5, 0, 0.15, 0, 0.5, 0, 1, %g, 0.5, 0]", max_alpha);
  return std::string("[{\"Name\": \"") + name + "\", \"ColorSpace\": \"RGB\", \"RGBPoints\": " + rgb_points +
         ", \"Points\": " + points + "}]\n";
}

bool write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return static_cast<bool>(out.flush());
}

// The steering change as a user makes it: the new file is complete before it has the name.
bool replace_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".new";
  if (!write_file(tmp, text)) return false;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

struct Grid {
  int n = 0;  // cells per axis
  std::vector<double> x, y, z;
  std::vector<std::int32_t> tets;

  explicit Grid(int cells) : n(cells) {
    const int m = n + 1;
    for (int k = 0; k < m; ++k) {
      for (int j = 0; j < m; ++j) {
        for (int i = 0; i < m; ++i) {
          x.push_back(static_cast<double>(i) / n);
          y.push_back(static_cast<double>(j) / n);
          z.push_back(static_cast<double>(k) / n);
        }
      }
    }
    // Kuhn's six tetrahedra: the paths from corner 0 to corner 7 along the cube's edges, one per
    // permutation of the axes; each positively oriented in VTK order for even permutations.
    const int axis_order[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    const int step[3] = {1, m, m * m};
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const int base = i + m * (j + m * k);
          for (int p = 0; p < 6; ++p) {
            int node = base;
            std::int32_t tet[4] = {node, 0, 0, 0};
            for (int s = 0; s < 3; ++s) tet[s + 1] = node += step[axis_order[p][s]];
            if (p >= 3) std::swap(tet[2], tet[3]);
            tets.insert(tets.end(), tet, tet + 4);
          }
        }
      }
    }
  }
  std::int64_t nodes() const { return static_cast<std::int64_t>(x.size()); }
  std::int64_t cells() const { return static_cast<std::int64_t>(tets.size() / 4); }
};

// One explicit Euler step of dT/dt = kappa laplace(T) + q(t); boundary nodes stay 0.
void euler_step(const Grid& g, double t, double dt, std::vector<double>& temperature, std::vector<double>& next) {
  const int m = g.n + 1;
  const double h = 1.0 / g.n;
  const double cx = 0.5 + 0.25 * std::cos(2.0 * kPi * t), cy = 0.5 + 0.25 * std::sin(2.0 * kPi * t), cz = 0.5;
  for (int k = 1; k < g.n; ++k) {
    for (int j = 1; j < g.n; ++j) {
      for (int i = 1; i < g.n; ++i) {
        const int c = i + m * (j + m * k);
        const double laplace = (temperature[c - 1] + temperature[c + 1] + temperature[c - m] + temperature[c + m] +
                                temperature[c - m * m] + temperature[c + m * m] - 6.0 * temperature[c]) / (h * h);
        const double r2 = (g.x[c] - cx) * (g.x[c] - cx) + (g.y[c] - cy) * (g.y[c] - cy) + (g.z[c] - cz) * (g.z[c] - cz);
        const double q = 20.0 * std::exp(-r2 / (2.0 * 0.08 * 0.08));
        next[c] = temperature[c] + dt * (kKappa * laplace + q);
      }
    }
  }
  temperature.swap(next);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) return 2;
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  const std::filesystem::path tf_path = std::filesystem::path(args.out) / "heat_tf.json";
  const char* warm = "[0, 0.05, 0.02, 0.2, 0.4, 0.7, 0.1, 0.3, 0.8, 1.0, 0.6, 0.1, 1, 1.0, 1.0, 0.7]";
  const char* cool = "[0, 0.1, 0.2, 0.6, 0.5, 0.2, 0.8, 0.8, 1, 0.9, 1.0, 1.0]";
  if (!write_file(tf_path, preset("heat", warm, 0.6))) {
    std::cerr << "pbvr_heat: cannot write " << tf_path << "\n";
    return 1;
  }

  pbvr_options options = PBVR_OPTIONS_INIT;
  options.output_dir = args.out.c_str();
  options.field = "T";
  const std::string tf = tf_path.string();
  options.tf = tf.c_str();
  options.width = args.width;
  options.height = args.height;
  options.repetitions = args.repetitions;
  options.outputs = PBVR_OUTPUT_PNG;
  options.save_data = args.save_data ? 1 : 0;
  options.overwrite = args.force ? 1 : 0;
  options.camera_fields = PBVR_CAMERA_EYE | PBVR_CAMERA_TARGET;
  const double eye[3] = {2.2, 1.6, 2.6}, target[3] = {0.5, 0.5, 0.5};
  std::memcpy(options.eye, eye, sizeof eye);
  std::memcpy(options.target, target, sizeof target);
  pbvr::Adaptor adaptor(options);
  int failures = 0;
  if (adaptor.status() != PBVR_OK) {
    // The solver would run on without pictures; this example has nothing else to show.
    std::cerr << "pbvr_heat: pbvr_initialize: " << adaptor.last_error() << "\n";
    return 1;
  }

  const Grid grid(args.cells);
  std::vector<double> temperature(grid.x.size(), 0.0), next(grid.x.size(), 0.0);
  const double h = 1.0 / grid.n;
  const double dt = 0.9 * h * h / (6.0 * kKappa);
  pbvr::Mesh mesh;
  mesh.coords(grid.x.data(), grid.y.data(), grid.z.data(), grid.nodes())
      .cells(PBVR_SHAPE_TET, grid.tets.data(), grid.cells(), 4)
      .node_field("T", temperature.data())
      .topology_version(1);
  double t = 0.0;
  for (int step = 0; step < args.steps; ++step) {
    const auto started = std::chrono::steady_clock::now();
    for (int s = 0; s < kSubsteps; ++s, t += dt) euler_step(grid, t, dt, temperature, next);
    const double solver_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    // euler_step swaps the buffers: point the field at this step's values.
    mesh.clear_fields();
    mesh.node_field("T", temperature.data());
    if (adaptor.execute(mesh, step, t, solver_s) != PBVR_OK) {
      ++failures;
      std::cerr << "pbvr_heat: step " << step << ": " << adaptor.last_error() << "\n";
    }
    if (step == args.tf_change_at) {
      if (!replace_atomically(tf_path, preset("heat (steered)", cool, 0.9))) {
        std::cerr << "pbvr_heat: cannot replace " << tf_path << "\n";
        return 1;
      }
      if (adaptor.steer() != PBVR_OK) {
        ++failures;
        std::cerr << "pbvr_heat: steer: " << adaptor.last_error() << "\n";
      }
    }
  }
  std::cout << "pbvr_heat: " << args.steps << " steps, " << grid.cells() << " tetrahedra; pbvr: " << adaptor.about()
            << "\noutput in " << args.out << "/pbvr.cdb (images, data.csv) and " << args.out << "/pbvr_log.jsonl\n";
  return failures == 0 ? 0 : 1;
}
