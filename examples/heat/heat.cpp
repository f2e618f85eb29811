// pbvr_heat: a small explicit heat solver on a tetrahedral mesh that renders every step in situ
// through pbvr, coupled the way a solver would couple it: its own plain arrays, the C ABI through
// the header-only wrapper (pbvr.hpp), nothing else of pbvr.
//
//   pbvr_heat [--out DIR] [--steps N] [--cells N] [--size WxH] [--repetitions R]
//             [--tf-change-at K] [--exr] [--save-data] [--force]
//   mpirun -np N pbvr_heat --mpi [the same options]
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
//
// With --mpi (a build with MPI) the box is split into slabs along z, one per rank: rank r owns the
// hexahedron layers [n r / N, n (r + 1) / N) and holds one more layer on each side as ghost cells,
// with their nodes. Each rank updates the nodes it owns (node layer k belongs to the owner of
// hexahedron layer min(k, n - 1)) and receives the others it holds from their owners after every
// solver step (the halo exchange). pbvr gets each rank's slab with its global node and cell ids,
// ghost cells and node owners, over MPI_COMM_WORLD: rank 0 writes one image per step, equal bit for
// bit to the serial run's. A rank with no layer (N > n) passes an empty mesh.
#include <algorithm>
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

#ifdef PBVR_HEAT_MPI
#include <mpi.h>
#endif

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
  bool exr = false;
  bool save_data = false;
  bool force = false;
  bool mpi = false;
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
    else if (flag == "--exr") a.exr = true;
#ifdef PBVR_HEAT_MPI
    else if (flag == "--mpi") a.mpi = true;
#endif
    else if (flag == "--force") a.force = true;
    else ok = false;
    if (!ok) {
      std::cerr << "pbvr_heat: bad argument '" << flag << "'\n"
                << "usage: pbvr_heat [--out DIR] [--steps N] [--cells N] [--size WxH] [--repetitions R] "
                   "[--tf-change-at K] [--exr] [--save-data] [--force]"
#ifdef PBVR_HEAT_MPI
                   " [--mpi]"
#endif
                   "\n";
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

// This rank's part of the box: hexahedron layers [k0, k1) are its own, [h0, h1) it holds (one
// ghost layer each side), node layers [h0, h1] with them. One rank holds the whole box.
struct Slab {
  int n = 0, ranks = 1, rank = 0;
  int k0 = 0, k1 = 0, h0 = 0, h1 = 0;
  Slab(int cells, int rank_count, int my_rank) : n(cells), ranks(rank_count), rank(my_rank) {
    k0 = static_cast<int>(static_cast<long long>(n) * rank / ranks);
    k1 = static_cast<int>(static_cast<long long>(n) * (rank + 1) / ranks);
    h0 = k0 == k1 ? k0 : std::max(k0 - 1, 0);
    h1 = k0 == k1 ? k0 : std::min(k1 + 1, n);
  }
  // The rank whose own layers hold hexahedron layer k.
  int owner_of_layer(int k) const { return static_cast<int>((static_cast<long long>(k + 1) * ranks - 1) / n); }
  int node_layer_owner(int k) const { return owner_of_layer(std::min(k, n - 1)); }
  bool empty() const { return k0 == k1; }
  int first_node_layer() const { return h0; }
  int node_layers() const { return empty() ? 0 : h1 - h0 + 1; }
};

struct Grid {
  int n = 0;  // cells per axis
  Slab slab;
  std::vector<double> x, y, z;
  std::vector<std::int32_t> tets;
  std::vector<std::int64_t> node_ids, cell_ids;  // global
  std::vector<std::uint8_t> ghosts;
  std::vector<std::int32_t> owners;

  explicit Grid(const Slab& part) : n(part.n), slab(part) {
    const int m = n + 1;
    for (int k = slab.h0; k < slab.h0 + slab.node_layers(); ++k) {
      for (int j = 0; j < m; ++j) {
        for (int i = 0; i < m; ++i) {
          x.push_back(static_cast<double>(i) / n);
          y.push_back(static_cast<double>(j) / n);
          z.push_back(static_cast<double>(k) / n);
          node_ids.push_back(i + static_cast<std::int64_t>(m) * (j + static_cast<std::int64_t>(m) * k));
          owners.push_back(slab.node_layer_owner(k));
        }
      }
    }
    // Kuhn's six tetrahedra: the paths from corner 0 to corner 7 along the cube's edges, one per
    // permutation of the axes; each positively oriented in VTK order for even permutations.
    const int axis_order[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    const int step[3] = {1, m, m * m};
    for (int k = slab.h0; k < (slab.empty() ? slab.h0 : slab.h1); ++k) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const int base = i + m * (j + m * (k - slab.h0));
          for (int p = 0; p < 6; ++p) {
            int node = base;
            std::int32_t tet[4] = {node, 0, 0, 0};
            for (int s = 0; s < 3; ++s) tet[s + 1] = node += step[axis_order[p][s]];
            if (p >= 3) std::swap(tet[2], tet[3]);
            tets.insert(tets.end(), tet, tet + 4);
            cell_ids.push_back(6 * (i + static_cast<std::int64_t>(n) * (j + static_cast<std::int64_t>(n) * k)) + p);
            ghosts.push_back(k < slab.k0 || k >= slab.k1 ? 1 : 0);
          }
        }
      }
    }
  }
  std::int64_t nodes() const { return static_cast<std::int64_t>(x.size()); }
  std::int64_t cells() const { return static_cast<std::int64_t>(tets.size() / 4); }
};

// One explicit Euler step of dT/dt = kappa laplace(T) + q(t) on the interior nodes this rank owns;
// boundary nodes stay 0.
void euler_step(const Grid& g, double t, double dt, std::vector<double>& temperature, std::vector<double>& next) {
  const int m = g.n + 1;
  const double h = 1.0 / g.n;
  const double cx = 0.5 + 0.25 * std::cos(2.0 * kPi * t), cy = 0.5 + 0.25 * std::sin(2.0 * kPi * t), cz = 0.5;
  for (int k = std::max(1, g.slab.h0); k < std::min(g.n, g.slab.h0 + g.slab.node_layers()); ++k) {
    if (g.slab.node_layer_owner(k) != g.slab.rank) continue;
    for (int j = 1; j < g.n; ++j) {
      for (int i = 1; i < g.n; ++i) {
        const int c = i + m * (j + m * (k - g.slab.h0));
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

#ifdef PBVR_HEAT_MPI
// The halo exchange: every node layer a rank holds but does not own, from its owner.
void exchange_halo(const Grid& g, std::vector<double>& temperature) {
  const int plane = (g.n + 1) * (g.n + 1);
  std::vector<MPI_Request> requests;
  for (int r = 0; r < g.slab.ranks; ++r) {
    const Slab other(g.n, g.slab.ranks, r);
    for (int k = other.first_node_layer(); k < other.first_node_layer() + other.node_layers(); ++k) {
      const int owner = g.slab.node_layer_owner(k);
      if (owner == r) continue;
      if (r == g.slab.rank) {
        requests.emplace_back();
        MPI_Irecv(temperature.data() + static_cast<std::size_t>(k - g.slab.h0) * plane, plane, MPI_DOUBLE, owner, k, MPI_COMM_WORLD,
                  &requests.back());
      } else if (owner == g.slab.rank) {
        requests.emplace_back();
        MPI_Isend(temperature.data() + static_cast<std::size_t>(k - g.slab.h0) * plane, plane, MPI_DOUBLE, r, k, MPI_COMM_WORLD,
                  &requests.back());
      }
    }
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}
#endif

int run(const Args& args, int rank, int ranks);

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) return 2;
  int rank = 0, ranks = 1;
#ifdef PBVR_HEAT_MPI
  if (args.mpi) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
#endif
  const int status = run(args, rank, ranks);
#ifdef PBVR_HEAT_MPI
  if (args.mpi) MPI_Finalize();
#endif
  return status;
}

namespace {

int run(const Args& args, int rank, int ranks) {
  std::error_code ec;
  if (rank == 0) std::filesystem::create_directories(args.out, ec);
  const std::filesystem::path tf_path = std::filesystem::path(args.out) / "heat_tf.json";
  const char* warm = "[0, 0.05, 0.02, 0.2, 0.4, 0.7, 0.1, 0.3, 0.8, 1.0, 0.6, 0.1, 1, 1.0, 1.0, 0.7]";
  const char* cool = "[0, 0.1, 0.2, 0.6, 0.5, 0.2, 0.8, 0.8, 1, 0.9, 1.0, 1.0]";
  // Rank 0 writes the TF file, as a user would; the others never read it (pbvr broadcasts it).
  if (rank == 0 && !write_file(tf_path, preset("heat", warm, 0.6))) {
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
  options.outputs = PBVR_OUTPUT_PNG | (args.exr ? PBVR_OUTPUT_EXR : 0);
  options.save_data = args.save_data ? 1 : 0;
  options.overwrite = args.force ? 1 : 0;
  options.camera_fields = PBVR_CAMERA_EYE | PBVR_CAMERA_TARGET;
  const double eye[3] = {2.2, 1.6, 2.6}, target[3] = {0.5, 0.5, 0.5};
  std::memcpy(options.eye, eye, sizeof eye);
  std::memcpy(options.target, target, sizeof target);
#ifdef PBVR_HEAT_MPI
  if (args.mpi) pbvr::use_communicator(options, MPI_COMM_WORLD);
#endif
  pbvr::Adaptor adaptor(options);
  int failures = 0;
  if (adaptor.status() != PBVR_OK) {
    // The solver would run on without pictures; this example has nothing else to show.
    std::cerr << "pbvr_heat: pbvr_initialize: " << adaptor.last_error() << "\n";
    return 1;
  }

  const Grid grid(Slab(args.cells, ranks, rank));
  std::vector<double> temperature(grid.x.size(), 0.0), next(grid.x.size(), 0.0);
  const double h = 1.0 / grid.n;
  const double dt = 0.9 * h * h / (6.0 * kKappa);
  pbvr::Mesh mesh;
  mesh.coords(grid.x.data(), grid.y.data(), grid.z.data(), grid.nodes())
      .cells(PBVR_SHAPE_TET, grid.tets.data(), grid.cells(), 4)
      .node_field("T", temperature.data())
      .topology_version(1);
  if (args.mpi) mesh.global_ids(grid.node_ids.data(), grid.cell_ids.data()).ghost_cells(grid.ghosts.data()).node_owner(grid.owners.data());
  double t = 0.0;
  for (int step = 0; step < args.steps; ++step) {
    const auto started = std::chrono::steady_clock::now();
    for (int s = 0; s < kSubsteps; ++s, t += dt) {
      euler_step(grid, t, dt, temperature, next);
#ifdef PBVR_HEAT_MPI
      if (args.mpi) exchange_halo(grid, temperature);
#endif
    }
    const double solver_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    // euler_step swaps the buffers: point the field at this step's values.
    mesh.clear_fields();
    mesh.node_field("T", temperature.data());
    if (adaptor.execute(mesh, step, t, solver_s) != PBVR_OK) {
      ++failures;
      // The ranks agree on every failure: rank 0 says it for all.
      if (rank == 0) std::cerr << "pbvr_heat: step " << step << ": " << adaptor.last_error() << "\n";
    }
    if (step == args.tf_change_at) {
      if (rank == 0 && !replace_atomically(tf_path, preset("heat (steered)", cool, 0.9))) {
        std::cerr << "pbvr_heat: cannot replace " << tf_path << "\n";
        return 1;
      }
      if (adaptor.steer() != PBVR_OK) {
        ++failures;
        if (rank == 0) std::cerr << "pbvr_heat: steer: " << adaptor.last_error() << "\n";
      }
    }
  }
  if (rank == 0) {
    std::cout << "pbvr_heat: " << args.steps << " steps, " << 6LL * grid.n * grid.n * grid.n << " tetrahedra"
              << (ranks > 1 ? " on " + std::to_string(ranks) + " ranks" : std::string()) << "; pbvr: " << adaptor.about() << "\noutput in "
              << args.out << "/pbvr.cdb (images, data.csv) and " << args.out << "/pbvr_log.jsonl\n";
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace
