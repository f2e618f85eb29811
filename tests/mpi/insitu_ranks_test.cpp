// The in-situ adaptor over a solver's communicator, run under mpirun with 1, 2 and 4 ranks and
// driven through the C ABI as a solver drives it: each rank passes its piece of one box (a
// spatial split with its ghost layer and global ids, core/mesh/partition.h), and rank 0 compares
// every image with the one a single process renders of the whole box, byte for byte. Also: an
// error on the last rank comes back on every rank (CTest's TIMEOUT catches a hang), failures and
// disabling stay in step, only rank 0 writes, a steered TF reaches every rank at the same step,
// an empty piece takes part, and a time budget ends every rank's render after the same pass.
#include <mpi.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh/generate.h"
#include "core/mesh/partition.h"
#include "pbvr.hpp"

namespace {

namespace core = pbvr::core;

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A fresh folder for one test, the same path on every rank (they share the file system).
std::filesystem::path work_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(PBVR_TEST_WORK) / ("np" + std::to_string(size())) / name;
  if (rank() == 0) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

// The whole box and its field, and this rank's piece of it as a solver would hold it.
struct Scene {
  core::Mesh whole = core::box_mesh({6, 5, 4}, glm::dvec3(0.0), glm::dvec3(1.2, 1.0, 0.8), core::BoxCells::tetrahedra);
  core::MeshPart part;  // empty on a rank without a piece
  std::vector<std::int32_t> owners;
  std::vector<double> t_whole, t_part;

  // Split over `parts` ranks (the ranks from `parts` on get an empty piece). The ghost layer is
  // pbvr render's (the cells around this rank's owned nodes), or with `full_layer` every cell
  // that shares a node with this rank's own cells, as solvers' ghost layers are.
  explicit Scene(int parts, bool full_layer = false) {
    auto cell_part = core::spatial_partition(whole.view(), parts);
    EXPECT_TRUE(cell_part.ok());
    if (rank() < parts && full_layer) {
      part = full_layer_part(*cell_part);
    } else if (rank() < parts) {
      auto p = core::extract_part(whole.view(), *cell_part, rank());
      EXPECT_TRUE(p.ok());
      part = std::move(p).value();
    } else {
      part.mesh.points = core::DataArray::make(core::ScalarType::float64, 3, 0);
    }
    const std::vector<std::int32_t> all = core::node_owners(whole.view(), *cell_part);
    for (const std::int64_t g : part.global_nodes) owners.push_back(all[static_cast<std::size_t>(g)]);
    advance(0);
  }
  core::MeshPart full_layer_part(const std::vector<std::int32_t>& cell_part) const {
    const auto cells = static_cast<std::size_t>(whole.cell_count());
    std::vector<std::uint8_t> touched(static_cast<std::size_t>(whole.node_count()), 0);
    for (std::size_t e = 0; e < cells; ++e) {
      if (cell_part[e] != rank()) continue;
      for (int c = 0; c < 4; ++c) touched[static_cast<std::size_t>(whole.connectivity[4 * e + c])] = 1;
    }
    core::MeshPart p;
    for (std::size_t e = 0; e < cells; ++e) {
      bool near = false;
      for (int c = 0; c < 4; ++c) near = near || touched[static_cast<std::size_t>(whole.connectivity[4 * e + c])];
      if (near) p.global_cells.push_back(static_cast<std::int64_t>(e));
    }
    std::vector<std::int64_t> local(touched.size(), -1);
    for (const std::int64_t e : p.global_cells) {
      for (int c = 0; c < 4; ++c) local[static_cast<std::size_t>(whole.connectivity[4 * e + c])] = 0;
    }
    const double* xyz = whole.points.data_as<double>();
    std::vector<double> points;
    for (std::size_t i = 0; i < local.size(); ++i) {
      if (local[i] < 0) continue;
      local[i] = static_cast<std::int64_t>(p.global_nodes.size());
      p.global_nodes.push_back(static_cast<std::int64_t>(i));
      points.insert(points.end(), xyz + 3 * i, xyz + 3 * i + 3);
    }
    p.mesh.points = core::DataArray::from(points, 3);
    for (const std::int64_t e : p.global_cells) {
      std::int64_t ids[4];
      for (int c = 0; c < 4; ++c) ids[c] = local[static_cast<std::size_t>(whole.connectivity[4 * e + c])];
      p.mesh.add_cell(core::CellType::tetra, ids);
      p.mesh.ghost_cells.push_back(cell_part[static_cast<std::size_t>(e)] == rank() ? 0 : 1);
    }
    return p;
  }
  void advance(int step) {
    const double* p = whole.points.data_as<double>();
    t_whole.resize(static_cast<std::size_t>(whole.node_count()));
    for (std::size_t i = 0; i < t_whole.size(); ++i) {
      t_whole[i] = 0.5 + 0.5 * std::sin(4.0 * p[3 * i] + 2.0 * p[3 * i + 1] - 3.0 * p[3 * i + 2] + 0.7 * step);
    }
    t_part.clear();
    for (const std::int64_t g : part.global_nodes) t_part.push_back(t_whole[static_cast<std::size_t>(g)]);
  }
  // The piece's cells in reverse order, as a solver may hold them (pbvr sorts them by global id).
  void reverse_cells() {
    core::Mesh& g = part.mesh;
    std::vector<std::int64_t> connectivity;
    for (std::int64_t e = g.cell_count() - 1; e >= 0; --e) {
      connectivity.insert(connectivity.end(), g.connectivity.begin() + 4 * e, g.connectivity.begin() + 4 * e + 4);
    }
    g.connectivity = std::move(connectivity);
    std::reverse(g.ghost_cells.begin(), g.ghost_cells.end());
    std::reverse(part.global_cells.begin(), part.global_cells.end());
  }
  // This rank's piece; with `owners` the solver says who draws each node, else pbvr decides.
  pbvr::Mesh piece(bool with_owners) const {
    pbvr::Mesh m;
    const core::Mesh& g = part.mesh;
    m.interleaved_coords(g.points.data_as<double>(), g.node_count())
        .cells(PBVR_SHAPE_TET, g.connectivity.data(), g.cell_count(), 4)
        .node_field("T", t_part.data())
        .cell_field("T_cell", t_cell_part().data())
        .topology_version(1);
    m.ghost_cells(g.ghost_cells.empty() ? nullptr : g.ghost_cells.data()).global_ids(part.global_nodes.data(), part.global_cells.data());
    if (with_owners) m.node_owner(owners.data());
    return m;
  }
  pbvr::Mesh one_rank() const {
    pbvr::Mesh m;
    m.interleaved_coords(whole.points.data_as<double>(), whole.node_count())
        .cells(PBVR_SHAPE_TET, whole.connectivity.data(), whole.cell_count(), 4)
        .node_field("T", t_whole.data())
        .cell_field("T_cell", t_cell_whole().data())
        .topology_version(1);
    return m;
  }
  // A cell field: the global cell id scaled (the cell mode's test field).
  const std::vector<double>& t_cell_whole() const {
    cell_whole.resize(static_cast<std::size_t>(whole.cell_count()));
    for (std::size_t e = 0; e < cell_whole.size(); ++e) cell_whole[e] = static_cast<double>(e % 97) / 96.0;
    return cell_whole;
  }
  const std::vector<double>& t_cell_part() const {
    cell_part_values.clear();
    for (const std::int64_t g : part.global_cells) cell_part_values.push_back(static_cast<double>(g % 97) / 96.0);
    return cell_part_values;
  }
  mutable std::vector<double> cell_whole, cell_part_values;
};

pbvr_options options_for(const std::string& dir, int mode, const char* field) {
  pbvr_options o = PBVR_OPTIONS_INIT;
  o.output_dir = dir.c_str();
  o.field = field;
  o.mode = mode;
  o.width = 64;
  o.height = 48;
  o.repetitions = 4;
  o.seed = 7;
  o.outputs = PBVR_OUTPUT_EXR;
  o.steering_interval_s = -1.0;
  return o;
}

// Rank 0: every image of `a` equals the same-named image of `b`, byte for byte.
void expect_same_images(const std::filesystem::path& a, const std::filesystem::path& b, std::size_t count) {
  if (rank() != 0) return;
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(a / "pbvr.cdb/image")) {
    const auto other = b / "pbvr.cdb/image" / entry.path().filename();
    ASSERT_TRUE(std::filesystem::exists(other)) << other;
    EXPECT_TRUE(read_bytes(entry.path()) == read_bytes(other)) << entry.path() << " differs from " << other;
    ++compared;
  }
  EXPECT_EQ(compared, count);
}

// The one-process reference: rank 0 renders the whole box without a communicator.
void render_one_rank(const std::filesystem::path& dir, int mode, const char* field, int steps) {
  if (rank() != 0) return;
  const std::string out = dir.string();
  pbvr::Adaptor adaptor(options_for(out, mode, field));
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Scene scene(1);
  for (int step = 0; step < steps; ++step) {
    scene.advance(step);
    pbvr::Mesh mesh = scene.one_rank();
    ASSERT_EQ(adaptor.execute(mesh, step, 0.5 * step), PBVR_OK) << adaptor.last_error();
  }
}

void render_ranks(const std::filesystem::path& dir, int mode, const char* field, int steps, bool with_owners, int parts,
                  bool full_layer = false, bool reversed = false) {
  const std::string out = dir.string();
  pbvr_options o = options_for(out, mode, field);
  pbvr::use_communicator(o, MPI_COMM_WORLD);
  pbvr::Adaptor adaptor(o);
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Scene scene(parts, full_layer);
  if (reversed) scene.reverse_cells();
  for (int step = 0; step < steps; ++step) {
    scene.advance(step);
    pbvr::Mesh mesh = scene.piece(with_owners);
    ASSERT_EQ(adaptor.execute(mesh, step, 0.5 * step), PBVR_OK) << adaptor.last_error();
  }
  EXPECT_EQ(nlohmann::json::parse(adaptor.about())["ranks"], size());
}

TEST(InsituRanks, NodeImagesEqualOneRankBitForBit) {
  const auto dir = work_dir("node");
  render_one_rank(dir / "one", PBVR_MODE_NODE, "T", 2);
  render_ranks(dir / "owners", PBVR_MODE_NODE, "T", 2, true, size());
  // Without node_owner, pbvr's rule (the rank whose own cell is the node's lowest-id cell draws
  // it) needs the solvers' kind of ghost layer.
  render_ranks(dir / "ids", PBVR_MODE_NODE, "T", 2, false, size(), true);
  // Each rank's cells in reverse global order.
  render_ranks(dir / "reversed", PBVR_MODE_NODE, "T", 2, true, size(), false, true);
  expect_same_images(dir / "one", dir / "owners", 2);
  expect_same_images(dir / "one", dir / "ids", 2);
  expect_same_images(dir / "one", dir / "reversed", 2);
}

TEST(InsituRanks, CellImagesEqualOneRankBitForBit) {
  const auto dir = work_dir("cell");
  render_one_rank(dir / "one", PBVR_MODE_CELL, "T", 2);
  render_ranks(dir / "ranks", PBVR_MODE_CELL, "T", 2, false, size());
  expect_same_images(dir / "one", dir / "ranks", 2);
  render_one_rank(dir / "one_cell_field", PBVR_MODE_CELL, "T_cell", 1);
  render_ranks(dir / "ranks_cell_field", PBVR_MODE_CELL, "T_cell", 1, false, size());
  expect_same_images(dir / "one_cell_field", dir / "ranks_cell_field", 1);
}

TEST(InsituRanks, AnEmptyPieceTakesPart) {
  // The last rank holds nothing; the others split the box.
  const auto dir = work_dir("empty");
  render_one_rank(dir / "one", PBVR_MODE_NODE, "T", 1);
  render_ranks(dir / "ranks", PBVR_MODE_NODE, "T", 1, true, std::max(size() - 1, 1));
  expect_same_images(dir / "one", dir / "ranks", 1);
}

TEST(InsituRanks, OnlyRankZeroWrites) {
  const auto dir = work_dir("writes");
  render_ranks(dir / "ranks", PBVR_MODE_NODE, "T", 3, false, size());
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank() != 0) return;
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir / "ranks")) {
    if (entry.is_regular_file()) files.insert(std::filesystem::relative(entry.path(), dir / "ranks").string());
  }
  EXPECT_EQ(files, (std::set<std::string>{"pbvr_log.jsonl", "pbvr.cdb/data.csv", "pbvr.cdb/image/pbvr_000000.exr",
                                           "pbvr.cdb/image/pbvr_000001.exr", "pbvr.cdb/image/pbvr_000002.exr"}));
  std::ifstream log(dir / "ranks/pbvr_log.jsonl");
  int steps = 0;
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["event"] != "step") continue;
    ++steps;
    EXPECT_GE(j["phases_s"]["render"].get<double>(), 0.0);
    if (size() > 1) {
      EXPECT_EQ(j["ranks"], size());
      EXPECT_LE(j["total_mean_s"].get<double>(), j["total_s"].get<double>());
    }
  }
  EXPECT_EQ(steps, 3);
}

TEST(InsituRanks, AnErrorOnTheLastRankComesBackOnEveryRankAndFailuresStayInStep) {
  const auto dir = work_dir("error");
  const std::string out = (dir / "ranks").string();
  pbvr_options o = options_for(out, PBVR_MODE_NODE, "T");
  o.max_failures = 2;
  pbvr::use_communicator(o, MPI_COMM_WORLD);
  pbvr::Adaptor adaptor(o);
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Scene scene(size());
  const bool last = rank() == size() - 1;
  pbvr::Mesh good = scene.piece(false);
  ASSERT_EQ(adaptor.execute(good, 0, 0.0), PBVR_OK) << adaptor.last_error();
  const auto expect_from_last_rank = [&](const std::string& what) {
    const std::string message = adaptor.last_error();
    if (size() > 1) {
      EXPECT_NE(message.find("rank " + std::to_string(size() - 1) + ": "), std::string::npos) << message;
    }
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  // Step 1: the last rank's description cannot even be read (the C ABI fails it before the
  // adaptor sees a mesh); the other ranks' steps fail with it.
  pbvr::Mesh readable = scene.piece(false);
  pbvr_mesh unreadable = *readable.get();
  if (last) unreadable.coords[1].data = nullptr;
  pbvr_state state = PBVR_STATE_INIT;
  state.cycle = 1;
  EXPECT_EQ(pbvr_execute(adaptor.get(), &unreadable, &state), PBVR_INVALID_ARGUMENT);
  expect_from_last_rank("mesh.coords[1] (y)");
  // Step 2: the last rank's piece names a node it does not have (a new topology version: checked).
  std::vector<std::int64_t> broken = scene.part.mesh.connectivity;
  if (last && !broken.empty()) broken[5] = scene.part.mesh.node_count() + 3;
  pbvr::Mesh mesh = scene.piece(false);
  mesh.cells(PBVR_SHAPE_TET, broken.data(), scene.part.mesh.cell_count(), 4).topology_version(2);
  EXPECT_EQ(adaptor.execute(mesh, 2, 1.0), PBVR_INVALID_ARGUMENT);
  expect_from_last_rank("node");
  // Two failures in a row: disabled on every rank at once.
  EXPECT_NE(adaptor.last_error().find("disabled"), std::string::npos) << adaptor.last_error();
  EXPECT_EQ(adaptor.execute(good, 3, 1.5), PBVR_DISABLED);
  EXPECT_EQ(nlohmann::json::parse(adaptor.about())["stats"]["disabled"], true);
}

TEST(InsituRanks, ASteeredTfReachesEveryRankAtTheSameStep) {
  // Rank 0 replaces the TF file between steps 0 and 1; the other ranks never read it. The step-1
  // image equals the one process's with the same change, so every piece used the new TF.
  const auto dir = work_dir("steer");
  const auto tf = [&](const std::string& name, double alpha) {
    return "[{\"Name\": \"" + name + "\", \"RGBPoints\": [0, 0, 0, 1, 1, 1, 0.5, 0], \"Points\": [0, 0, 0.5, 0, 1, " +
           std::to_string(alpha) + ", 0.5, 0]}]";
  };
  const auto run = [&](const std::filesystem::path& out_dir, bool collective) {
    const std::string out = out_dir.string(), file = (out_dir.string() + "_tf.json");
    if (rank() == 0) std::ofstream(file) << tf("before", 0.5);
    if (collective) MPI_Barrier(MPI_COMM_WORLD);
    pbvr_options o = options_for(out, PBVR_MODE_NODE, "T");
    o.tf = file.c_str();
    if (collective) pbvr::use_communicator(o, MPI_COMM_WORLD);
    pbvr::Adaptor adaptor(o);
    ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
    Scene scene(collective ? size() : 1);
    for (int step = 0; step < 2; ++step) {
      scene.advance(step);
      pbvr::Mesh mesh = collective ? scene.piece(true) : scene.one_rank();
      ASSERT_EQ(adaptor.execute(mesh, step, 0.5 * step), PBVR_OK) << adaptor.last_error();
      if (step == 0 && rank() == 0) {
        std::ofstream(file + ".new") << tf("after", 0.95);
        std::filesystem::rename(file + ".new", file);
      }
    }
  };
  if (rank() == 0) run(dir / "one", false);
  run(dir / "ranks", true);
  expect_same_images(dir / "one", dir / "ranks", 2);
  if (rank() == 0) {
    const std::string csv = read_bytes(dir / "ranks/pbvr.cdb/data.csv");
    EXPECT_NE(csv.find("after"), std::string::npos) << csv;
  }
}

TEST(InsituRanks, ATimeBudgetEndsEveryRanksRenderAfterTheSamePass) {
  // A budget too small for one pass: every rank stops after the first, whichever is slowest.
  const auto dir = work_dir("budget");
  const std::string out = (dir / "ranks").string();
  pbvr_options o = options_for(out, PBVR_MODE_NODE, "T");
  o.width = o.height = 512;  // 2 MiB of samples per repetition: 64 of them take more than one pass
  o.repetitions = 64;
  o.time_budget_s = 1e-9;
  pbvr::use_communicator(o, MPI_COMM_WORLD);
  pbvr::Adaptor adaptor(o);
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Scene scene(size());
  pbvr::Mesh mesh = scene.piece(false);
  ASSERT_EQ(adaptor.execute(mesh, 0, 0.0), PBVR_OK) << adaptor.last_error();
  if (rank() != 0) return;
  std::ifstream log(dir / "ranks/pbvr_log.jsonl");
  std::string line;
  std::getline(log, line);
  const int repetitions = nlohmann::json::parse(line)["repetitions"];
  EXPECT_GE(repetitions, 1);
  EXPECT_LT(repetitions, 64);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  testing::InitGoogleTest(&argc, argv);
  // Only rank 0 prints gtest's report; a failure on any rank still fails the exit status.
  if (rank() != 0) delete testing::UnitTest::GetInstance()->listeners().Release(testing::UnitTest::GetInstance()->listeners().default_result_printer());
  const int failed = RUN_ALL_TESTS();
  int any = failed;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
