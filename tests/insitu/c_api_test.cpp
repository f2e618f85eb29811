// The C ABI through libpbvr.so, as a solver calls it: plain arrays, status codes, last_error,
// pbvr_about's counters. 48x48 images, R = 2, validation on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh/generate.h"
#include "core/image/image.h"
#include "insitu/pbvr.hpp"
#include "tests/core/test_util.h"

namespace {

using pbvr::test::TempDir;

// A solver's arrays: the 2x2x2 box in tetrahedra, interleaved float64 coordinates, int64
// connectivity, a node field "T" it updates each step.
struct Solver {
  std::vector<double> xyz;
  std::vector<std::int64_t> tets;
  std::vector<double> t;

  Solver() {
    const pbvr::core::Mesh m = pbvr::core::box_mesh({2, 2, 2}, glm::dvec3(0.0), glm::dvec3(1.0), pbvr::core::BoxCells::tetrahedra);
    xyz.assign(m.points.data_as<double>(), m.points.data_as<double>() + 3 * m.node_count());
    tets = m.connectivity;
    advance(0);
  }
  std::int64_t nodes() const { return static_cast<std::int64_t>(xyz.size() / 3); }
  std::int64_t cells() const { return static_cast<std::int64_t>(tets.size() / 4); }
  void advance(int step) {
    t.resize(xyz.size() / 3);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.5 + 0.5 * std::sin(xyz[3 * i] * 3.0 + xyz[3 * i + 1] + 0.4 * step);
  }
  pbvr::Mesh mesh() {
    pbvr::Mesh m;
    m.interleaved_coords(xyz.data(), nodes()).cells(PBVR_SHAPE_TET, tets.data(), cells(), 4).node_field("T", t.data()).topology_version(1);
    return m;
  }
};

// Options writing into `dir`, which must outlive them (output_dir points at its text).
pbvr_options small_options(const std::string& dir) {
  pbvr_options o = PBVR_OPTIONS_INIT;
  o.output_dir = dir.c_str();
  o.width = o.height = 48;
  o.repetitions = 2;
  o.validation = 1;
  o.steering_interval_s = -1.0;
  return o;
}

nlohmann::json about(const pbvr::Adaptor& a) { return nlohmann::json::parse(a.about()); }

TEST(CApi, SolverLoopRendersEveryStepAndSetsTheMeshUpOnce) {
  TempDir dir;
  const std::string out = (dir / "run").string();
  pbvr::Adaptor adaptor(small_options(out));
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Solver solver;
  for (int step = 0; step < 3; ++step) {
    solver.advance(step);
    pbvr::Mesh mesh = solver.mesh();
    ASSERT_EQ(adaptor.execute(mesh, step, 0.1 * step, 0.02), PBVR_OK) << adaptor.last_error();
  }
  const auto stats = about(adaptor)["stats"];
  EXPECT_EQ(stats["renders"], 3);
  EXPECT_EQ(stats["mesh_setups"], 1);
  EXPECT_EQ(stats["scalar_updates"], 2);
  EXPECT_EQ(stats["validation_messages"], 0);
  EXPECT_FALSE(about(adaptor)["device"].get<std::string>().empty());
  EXPECT_TRUE(std::filesystem::exists(dir / "run/pbvr.cdb/image/pbvr_000002.png"));
  EXPECT_STREQ(pbvr_last_error(adaptor.get()), "");
}

TEST(CApi, AboutTheLibraryNeedsNoHandle) {
  const auto about = nlohmann::json::parse(pbvr_about(nullptr));
  EXPECT_EQ(about["abi_version"], PBVR_ABI_VERSION);
  EXPECT_EQ(about["mpi"], PBVR_TEST_BUILT_WITH_MPI != 0);
  EXPECT_EQ(about["shader_build_id"].get<std::string>().size(), 16u);
  EXPECT_FALSE(about.contains("stats"));
}

TEST(CApi, FailedInitializeStillGivesAHandleThatSaysWhy) {
  pbvr_options o = PBVR_OPTIONS_INIT;
  pbvr_handle* h = nullptr;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  ASSERT_NE(h, nullptr);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("output_dir"), std::string::npos) << pbvr_last_error(h);
  pbvr_state state = PBVR_STATE_INIT;
  pbvr_mesh mesh = PBVR_MESH_INIT;
  EXPECT_EQ(pbvr_execute(h, &mesh, &state), PBVR_INVALID_ARGUMENT);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  EXPECT_EQ(pbvr_initialize(nullptr, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  EXPECT_EQ(pbvr_initialize(&o, nullptr), PBVR_INVALID_ARGUMENT);
  EXPECT_EQ(pbvr_execute(nullptr, &mesh, &state), PBVR_INVALID_ARGUMENT);
  EXPECT_EQ(pbvr_finalize(nullptr), PBVR_OK);
}

// Solvers finalize twice (an error path and a destructor) and may call on after it: a finalized
// handle is refused by every call, never read (under ASan a read of the freed handle fails the
// test).
TEST(CApi, FinalizedHandleIsRefusedByEveryCall) {
  pbvr_options o = PBVR_OPTIONS_INIT;
  pbvr_handle* h = nullptr;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  EXPECT_EQ(pbvr_finalize(h), PBVR_INVALID_ARGUMENT);
  pbvr_state state = PBVR_STATE_INIT;
  pbvr_mesh mesh = PBVR_MESH_INIT;
  EXPECT_EQ(pbvr_execute(h, &mesh, &state), PBVR_INVALID_ARGUMENT);
  EXPECT_EQ(pbvr_steer(h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("not a live handle"), std::string::npos) << pbvr_last_error(h);
  EXPECT_STREQ(pbvr_about(h), pbvr_about(nullptr));
  int not_a_handle = 0;
  EXPECT_EQ(pbvr_finalize(reinterpret_cast<pbvr_handle*>(&not_a_handle)), PBVR_INVALID_ARGUMENT);
}

TEST(CApi, CellModeTakesItsOptionsAndTheNodeModeRefusesThem) {
  TempDir dir;
  {
    const std::string out = (dir / "node").string();
    pbvr_options o = small_options(out);
    o.max_particles = 1000;
    pbvr::Adaptor adaptor(o);
    EXPECT_EQ(adaptor.status(), PBVR_INVALID_ARGUMENT);
    EXPECT_NE(adaptor.last_error().find("options.max_particles applies to mode cell"), std::string::npos) << adaptor.last_error();
  }
  {
    const std::string out = (dir / "sampler").string();
    pbvr_options o = small_options(out);
    o.mode = PBVR_MODE_CELL;
    o.sampler = 7;
    pbvr::Adaptor adaptor(o);
    EXPECT_EQ(adaptor.status(), PBVR_INVALID_ARGUMENT);
    EXPECT_NE(adaptor.last_error().find("options.sampler 7"), std::string::npos) << adaptor.last_error();
  }
  const std::string out = (dir / "cell").string();
  pbvr_options o = small_options(out);
  o.mode = PBVR_MODE_CELL;
  o.sampler = PBVR_SAMPLER_METROPOLIS;
  o.cell_radius_pixels = 2.0;
  pbvr::Adaptor adaptor(o);
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Solver solver;
  for (int step = 0; step < 2; ++step) {
    solver.advance(step);
    pbvr::Mesh mesh = solver.mesh();
    ASSERT_EQ(adaptor.execute(mesh, step, 0.1 * step, 0.02), PBVR_OK) << adaptor.last_error();
  }
  const auto stats = about(adaptor)["stats"];
  EXPECT_EQ(stats["renders"], 2);
  EXPECT_EQ(stats["mesh_setups"], 1);
  EXPECT_EQ(stats["validation_messages"], 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "cell/pbvr.cdb/image/pbvr_000001.png"));
}

TEST(CApi, StructSizeDecidesWhatIsRead) {
  TempDir dir;
  const std::string out = (dir / "sizes").string();
  pbvr_options o = small_options(out);
  pbvr_handle* h = nullptr;
  o.struct_size = 8;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("struct_size"), std::string::npos);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  // A newer header's larger struct: accepted while its extra fields are zero.
  std::vector<unsigned char> bigger(sizeof(pbvr_options) + 16, 0);
  o.struct_size = static_cast<std::uint32_t>(bigger.size());
  std::memcpy(bigger.data(), &o, sizeof o);
  bigger[sizeof(pbvr_options) + 3] = 1;
  EXPECT_EQ(pbvr_initialize(reinterpret_cast<const pbvr_options*>(bigger.data()), &h), PBVR_UNSUPPORTED);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  bigger[sizeof(pbvr_options) + 3] = 0;
  EXPECT_EQ(pbvr_initialize(reinterpret_cast<const pbvr_options*>(bigger.data()), &h), PBVR_OK) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  // A solver built against ABI version 1: its smaller structs are read, the newer fields as 0
  // (here a communicator it never set: the bytes past its struct are not read).
  o.struct_size = static_cast<std::uint32_t>(offsetof(pbvr_options, use_communicator));
  o.use_communicator = 1;
  o.overwrite = 1;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_OK) << pbvr_last_error(h);
  Solver solver;
  pbvr::Mesh mesh = solver.mesh();
  pbvr_mesh version1 = *mesh.get();
  version1.struct_size = static_cast<std::uint32_t>(offsetof(pbvr_mesh, global_node_ids));
  pbvr_state state = PBVR_STATE_INIT;
  EXPECT_EQ(pbvr_execute(h, &version1, &state), PBVR_OK) << pbvr_last_error(h);
  EXPECT_EQ(nlohmann::json::parse(pbvr_about(h))["ranks"], 1);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  // Between the two versions' sizes: neither.
  o.struct_size = static_cast<std::uint32_t>(offsetof(pbvr_options, communicator));
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("ABI version 1"), std::string::npos) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
}

// The solver's first step through an adaptor with options `o`, written as EXR: the image's path.
std::filesystem::path first_step_exr(pbvr_options o) {
  o.outputs = PBVR_OUTPUT_EXR;
  pbvr::Adaptor adaptor(o);
  EXPECT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Solver solver;
  pbvr::Mesh mesh = solver.mesh();
  EXPECT_EQ(adaptor.execute(mesh, 0, 0.0), PBVR_OK) << adaptor.last_error();
  return std::filesystem::path(o.output_dir) / "pbvr.cdb/image/pbvr_000000.exr";
}

// node_tf_at_node reaches the renderer: the same step, read at the nodes, is another image.
TEST(CApi, NodeTfAtNodeChangesTheImage) {
  TempDir dir;
  std::string images[2];
  for (const int at_node : {0, 1}) {
    const std::string out = (dir / ("at_node" + std::to_string(at_node))).string();
    pbvr_options o = small_options(out);
    o.node_tf_at_node = at_node;
    images[at_node] = pbvr::test::read_text(first_step_exr(o));
  }
  EXPECT_FALSE(images[0].empty());
  EXPECT_NE(images[0], images[1]);
}

// linear_colors reaches the TF and the images: a semi-transparent region is darker in EXR when the
// colours are decoded from sRGB (every channel of viridis is below 1, so each value shrinks or
// stays), and the flag takes 0 or 1 only.
TEST(CApi, LinearColorsDecodesThePresetsColours) {
  TempDir dir;
  double sums[2] = {0.0, 0.0};
  for (const int linear : {0, 1}) {
    const std::string out = (dir / ("linear" + std::to_string(linear))).string();
    pbvr_options o = small_options(out);
    o.linear_colors = linear;
    const auto image = pbvr::core::read_exr(first_step_exr(o));
    ASSERT_TRUE(image.ok()) << image.status().message;
    for (std::size_t k = 0; k < image->rgba.size(); ++k) sums[linear] += k % 4 == 3 ? 0.0 : image->rgba[k];
  }
  EXPECT_GT(sums[0], 0.0);
  EXPECT_LT(sums[1], 0.8 * sums[0]);
  TempDir flag;
  const std::string out = (flag / "flag").string();
  pbvr_options o = small_options(out);
  o.linear_colors = 2;
  pbvr_handle* h = nullptr;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("options.linear_colors 2 is neither 0 nor 1"), std::string::npos) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
}

TEST(CApi, UseCommunicatorAndNodeTfAtNodeAreFlags) {
  TempDir dir;
  const std::string out = (dir / "flag").string();  // outlives o, which points at it
  pbvr_options o = small_options(out);
  pbvr_handle* h = nullptr;
  o.node_tf_at_node = 3;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("options.node_tf_at_node 3 is neither 0 nor 1"), std::string::npos) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  o.node_tf_at_node = 0;
  o.use_communicator = 2;
  EXPECT_EQ(pbvr_initialize(&o, &h), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(pbvr_last_error(h)).find("options.use_communicator 2 is neither 0 nor 1"), std::string::npos) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
  // Without MPI_Init (this test program never calls it), or in a build without MPI, a communicator
  // is refused with the reason.
  o.use_communicator = 1;
  const pbvr_status status = pbvr_initialize(&o, &h);
  EXPECT_TRUE(status == PBVR_INVALID_ARGUMENT || status == PBVR_UNSUPPORTED) << status;
  EXPECT_NE(std::string(pbvr_last_error(h)).find("MPI"), std::string::npos) << pbvr_last_error(h);
  EXPECT_EQ(pbvr_finalize(h), PBVR_OK);
}

TEST(CApi, BadDescriptionsFailStepsUntilRenderingIsDisabled) {
  TempDir dir;
  const std::string out = (dir / "bad").string();
  pbvr_options o = small_options(out);
  o.max_failures = 2;
  pbvr::Adaptor adaptor(o);
  ASSERT_EQ(adaptor.status(), PBVR_OK) << adaptor.last_error();
  Solver solver;
  pbvr::Mesh mesh = solver.mesh();
  ASSERT_EQ(adaptor.execute(mesh, 0, 0.0), PBVR_OK) << adaptor.last_error();
  pbvr_mesh broken = *mesh.get();
  broken.coords[1].data = nullptr;
  pbvr_state state = PBVR_STATE_INIT;
  state.cycle = 1;
  EXPECT_EQ(pbvr_execute(adaptor.get(), &broken, &state), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(adaptor.last_error().find("mesh.coords[1] (y)"), std::string::npos) << adaptor.last_error();
  EXPECT_NE(adaptor.last_error().find("step 1"), std::string::npos) << adaptor.last_error();
  broken = *mesh.get();
  broken.shape = 42;
  state.cycle = 2;
  EXPECT_EQ(pbvr_execute(adaptor.get(), &broken, &state), PBVR_INVALID_ARGUMENT);
  EXPECT_NE(adaptor.last_error().find("disabled"), std::string::npos) << adaptor.last_error();
  EXPECT_EQ(adaptor.execute(mesh, 3, 0.3), PBVR_DISABLED);
  EXPECT_EQ(adaptor.steer(), PBVR_DISABLED);
  EXPECT_EQ(about(adaptor)["stats"]["disabled"], true);
}

}  // namespace
