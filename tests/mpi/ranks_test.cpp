// Distributed rendering across MPI ranks (insitu/distributed.h), run under mpirun with 1, 2 and 4
// ranks: the composite is the element-wise minimum over the ranks, each rank keeps its rows; an
// error on one rank (a bad field, a failure inside a render) comes back on every rank, naming
// that rank, without a hang (CTest's TIMEOUT catches one).
#include <gtest/gtest.h>

#include <iostream>

#include "core/color/transfer_function.h"
#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/mesh/partition.h"
#include "core/particles/node_particles.h"
#include "insitu/distributed.h"
#include "tests/core/test_util.h"
#include "vk/device.h"
#include "vk/node_renderer.h"

namespace pbvr::insitu {
namespace {

// A fresh communicator state per test (a failure agreed on is sticky by design).
std::unique_ptr<Ranks> fresh_ranks() {
  auto r = Ranks::from_launcher();
  EXPECT_TRUE(r.ok()) << r.status().message;
  return std::move(r).value();
}

std::uint64_t sample_of(int rank, std::size_t i) {
  std::uint64_t x = (i + 1) * 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(rank + 1) * 0xbf58476d1ce4e5b9ull;
  x ^= x >> 31;
  return (i + static_cast<std::size_t>(rank)) % 5 == 0 ? vk::kEmptySample : x;  // some empty samples
}

TEST(Ranks, CompositeIsTheMinimumOverRanksInEachRanksRows) {
  // In its rows a rank gets the minimum over all ranks; elsewhere it keeps its own samples. Both
  // methods; the rectangles of dense samples span the whole image, so they send what a
  // reduce-scatter would less this rank's own rows.
  for (const CompositeMethod method : {CompositeMethod::rectangles, CompositeMethod::reduce_scatter, CompositeMethod::adaptive}) {
    auto ranks = fresh_ranks();
    ranks->set_composite_method(method);
    const std::uint32_t w = 13, h = 11, l = 2, k = 3;  // rows do not split evenly over 2 or 4 ranks
    const std::size_t per_repetition = std::size_t{w} * l * h * l;
    std::vector<std::uint64_t> samples(per_repetition * k);
    for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = sample_of(ranks->rank(), i);
    ASSERT_TRUE(ranks->composite(core::Status::success(), {samples, w, h, l, k}).ok());
    const auto [first, last] = Ranks::rows(ranks->rank(), ranks->size(), static_cast<int>(h));
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto row = static_cast<int>(i / k / (std::size_t{w} * l) / l);  // repetitions interleaved
      std::uint64_t expected = sample_of(ranks->rank(), i);
      if (row >= first && row < last) {
        for (int r = 0; r < ranks->size(); ++r) expected = std::min(expected, sample_of(r, i));
      }
      ASSERT_EQ(samples[i], expected) << "sample " << i << " (pixel row " << row << ") on rank " << ranks->rank();
    }
    if (ranks->size() > 1) {
      const std::size_t own = static_cast<std::size_t>(last - first) * w * l * l * k;
      // Dense rectangles: the adaptive method takes the reduce-scatter.
      EXPECT_EQ(ranks->stats().sample_bytes, (samples.size() - (method == CompositeMethod::rectangles ? own : 0)) * 8);
    }
  }
}

TEST(Ranks, RectanglesSendOnlyWhatARankCovers) {
  // Rank r hits samples in one small rectangle only: columns [2r, 2r + 3), sample rows [r, r + 5)
  // of a 16 x 16 grid (L = 1, 2 repetitions); it sends those of its rows that lie in the other
  // ranks' slices, and every rank's slice ends up the minimum over all ranks (the default,
  // adaptive method: small rectangles are sent as rectangles).
  auto ranks = fresh_ranks();
  const std::uint32_t w = 16, h = 16, k = 2;
  const auto hit = [](int rank, std::uint32_t x, std::uint32_t y, std::uint32_t rep) -> std::uint64_t {
    const bool inside = x >= 2u * rank && x < 2u * rank + 3 && y >= static_cast<std::uint32_t>(rank) && y < static_cast<std::uint32_t>(rank) + 5;
    return inside ? (std::uint64_t{y} << 40) + (std::uint64_t{x} << 8) + 16 * rep + static_cast<std::uint64_t>(rank) : vk::kEmptySample;
  };
  std::vector<std::uint64_t> samples(std::size_t{w} * h * k);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x)
      for (std::uint32_t rep = 0; rep < k; ++rep) samples[(y * w + x) * k + rep] = hit(ranks->rank(), x, y, rep);
  ASSERT_TRUE(ranks->composite(core::Status::success(), {samples, w, h, 1, k}).ok());
  const auto [first, last] = Ranks::rows(ranks->rank(), ranks->size(), static_cast<int>(h));
  for (std::uint32_t y = static_cast<std::uint32_t>(first); y < static_cast<std::uint32_t>(last); ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      for (std::uint32_t rep = 0; rep < k; ++rep) {
        std::uint64_t expected = vk::kEmptySample;
        for (int r = 0; r < ranks->size(); ++r) expected = std::min(expected, hit(r, x, y, rep));
        ASSERT_EQ(samples[(y * w + x) * k + rep], expected) << "x " << x << " y " << y << " on rank " << ranks->rank();
      }
    }
  }
  if (ranks->size() > 1) {
    std::size_t sent_rows = 0;
    for (int y = ranks->rank(); y < ranks->rank() + 5; ++y) sent_rows += y < first || y >= last;
    EXPECT_EQ(ranks->stats().sample_bytes, sent_rows * 3 * k * 8);
  }
}

TEST(Ranks, RowsCoverTheImageOnceInRankOrder) {
  for (const int size : {1, 2, 3, 4, 7}) {
    for (const int height : {1, 5, 128}) {
      int next = 0;
      for (int r = 0; r < size; ++r) {
        const auto [first, last] = Ranks::rows(r, size, height);
        EXPECT_EQ(first, next);
        EXPECT_LE(first, last);
        next = last;
      }
      EXPECT_EQ(next, height);
    }
  }
}

TEST(Ranks, AnErrorOnTheLastRankComesBackOnEveryRank) {
  auto ranks = fresh_ranks();
  const int last = ranks->size() - 1;
  const core::Status local = ranks->rank() == last ? core::error(core::Code::io_error, "disk full") : core::Status::success();
  const core::Status agreed = ranks->agree(local);
  EXPECT_EQ(agreed.code, core::Code::io_error);
  if (ranks->size() > 1) {
    EXPECT_EQ(agreed.message, core::cat("rank ", last, ": disk full"));
  }
  // Sticky: later collectives return it at once (no rank waits for another).
  EXPECT_EQ(ranks->agree(core::Status::success()).message, agreed.message);
  std::vector<std::uint64_t> samples(4, 0);
  EXPECT_FALSE(ranks->composite(core::Status::success(), {samples, 2, 2, 1, 1}).ok());
  EXPECT_FALSE(ranks->sum(core::Status::success(), std::uint64_t{1}).ok());
}

// bluntfin's smaller sibling: post.vtk (2,288 nodes, 8,750 tetrahedra), split among the ranks.
struct RankScene {
  core::Mesh mesh;
  core::MeshPart part;
};

RankScene load_part(const Ranks& ranks) {
  auto loaded = core::io::read_mesh(test::data_file("vtk/post.vtk"));
  EXPECT_TRUE(loaded.ok()) << loaded.status().message;
  RankScene s{std::move(loaded->mesh), {}};
  auto cell_part = core::spatial_partition(s.mesh.view(), ranks.size());
  EXPECT_TRUE(cell_part.ok());
  auto part = core::extract_part(s.mesh.view(), *cell_part, ranks.rank());
  EXPECT_TRUE(part.ok());
  s.part = std::move(part).value();
  return s;
}

TEST(Ranks, ABadFieldOnOneRankFailsEveryRank) {
  auto ranks = fresh_ranks();
  const RankScene scene = load_part(*ranks);
  const bool bad = ranks->rank() == ranks->size() - 1;
  auto scalar = core::select_scalar(scene.mesh.view(), {bad ? "NoSuchField" : "Pressure", core::FieldSelector::kMagnitude});
  core::Status local = scalar.ok() ? core::Status::success() : scalar.status();
  if (scalar.ok()) {
    const core::ScalarField mine = core::restrict_scalar(*scalar, scene.part);
    local = core::build_node_particles(scene.part.mesh.view(), mine, core::NodeVolume::dual, false).status();
  }
  const core::Status agreed = ranks->agree(local);
  EXPECT_EQ(agreed.code, core::Code::invalid_argument);
  EXPECT_NE(agreed.message.find("NoSuchField"), std::string::npos) << agreed.message;
}

TEST(Ranks, AFailureInsideARenderEndsItOnEveryRank) {
  auto ranks = fresh_ranks();
  auto device = vk::create_device({});
  // Every rank has the same device kinds; all skip alike, before any collective.
  if (!device.ok()) GTEST_SKIP() << "no Vulkan device: " << device.status().message;
  RankScene scene = load_part(*ranks);
  core::Mesh& whole = scene.mesh;
  auto full = core::select_scalar(whole.view(), {"Pressure", core::FieldSelector::kMagnitude});
  ASSERT_TRUE(full.ok());
  auto particles = core::build_node_particles(scene.part.mesh.view(), core::restrict_scalar(*full, scene.part), core::NodeVolume::dual, false);
  ASSERT_TRUE(particles.ok());
  ASSERT_TRUE(core::set_part_ownership(*particles, scene.part.global_nodes, scene.part.owned_nodes).ok());
  auto renderer = vk::NodeRenderer::create(**device, *particles);
  ASSERT_TRUE(renderer.ok()) << renderer.status().message;
  auto tf = core::builtin_preset("viridis");
  ASSERT_TRUE(tf.ok());
  ASSERT_TRUE((*renderer)->set_transfer_function(core::tabulate(tf->rescaled(full->min, full->max))).ok());
  const core::Camera camera = core::default_camera(core::bounds(whole.view()), 32, 32);
  vk::RenderOptions options;
  options.repetitions = 2;
  options.dt = core::mean_edge_length(whole.view());
  // The last rank's splat "fails": it hands the hook its error instead of samples.
  const bool failing = ranks->rank() == ranks->size() - 1;
  ranks->attach(options, camera.height);
  options.composite = [&](const core::Status& local, const vk::SamplePass& pass) {
    return ranks->composite(failing ? core::error(core::Code::device_error, "device lost") : local, pass);
  };
  auto image = ranks->gather((*renderer)->render(camera, options));
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.status().code, core::Code::device_error);
  EXPECT_NE(image.status().message.find("device lost"), std::string::npos) << image.status().message;
}

}  // namespace
}  // namespace pbvr::insitu

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  // MPI_Init here (under mpirun), MPI_Finalize when it goes, after every test.
  auto world = pbvr::insitu::Ranks::from_launcher();
  if (!world.ok()) {
    std::cerr << world.status().message << "\n";
    return 1;
  }
  return RUN_ALL_TESTS();
}
