// The stability suite: where particle methods fail. Each case has a defined outcome,
// asserted for the reference integrator, node particles and cell particles alike: an image
// within a stated distance of the reference (PSNR over linear RGB, 96x96, R = 16; the bounds are
// the measured values on lavapipe less about 2 dB), or an error that says what is wrong. None may
// crash, hang or give a non-finite pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <iostream>
#include <string_view>
#include <tuple>

#include "core/geometry/geometry.h"
#include "core/particles/node_particles.h"
#include "core/reference/reference.h"
#include "examples/bench/stability_scenes.h"
#include "tests/vk/vk_test_util.h"
#include "vk/cell_renderer.h"
#include "vk/node_renderer.h"

namespace pbvr {
namespace {

using core::Code;
using test::VulkanTest;

constexpr int kPixels = 96;
constexpr int kRepetitions = 16;
constexpr double kOverCovers = -1.0;  // an expect_close() bound: the method's known failure

using Case = bench::StabilityScene;

// One of the shared scenes (examples/bench/stability_scenes.cpp) at the suite's size.
Case scene(std::string_view name) {
  auto s = bench::stability_scene(name, kPixels);
  EXPECT_TRUE(s.ok()) << s.status().message;
  return s.ok() ? std::move(s).value() : Case{};
}

// The bounds were measured over linear RGB (--color-space linear), as docs/accuracy.md's table
// is: every render and reference here composites in linear light.
core::TransferFunction linear_light(core::TransferFunction tf) {
  tf.convention = core::ColorConvention::linear;
  return tf;
}

// What one method gave: the image or the error, and the particle counts.
struct Outcome {
  core::Result<core::Image> image = core::error(Code::internal, "not run");
  vk::RenderStats stats;
};

bool finite(const core::Image& image) {
  for (const float v : image.rgba) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

class Stability : public VulkanTest {
 protected:
  static core::Result<core::ScalarField> scalar(const Case& c) {
    return core::select_scalar(c.mesh.view(), {"T", core::FieldSelector::kMagnitude});
  }
  static vk::RenderOptions options(const Case& c) {
    vk::RenderOptions o;
    o.repetitions = kRepetitions;
    o.dt = c.dt;
    return o;
  }
  static Outcome reference(const Case& c) {
    Outcome out;
    auto s = scalar(c);
    if (!s.ok()) return {s.status(), {}};
    auto scene = core::ReferenceScene::build(c.mesh.view(), *s);
    if (!scene.ok()) return {scene.status(), {}};
    core::ReferenceOptions o;
    o.dt = c.dt;
    out.image = scene->render(linear_light(c.tf), c.camera, o);
    return out;
  }
  // Node particles, the TF read at each particle (the default) or at its node.
  static Outcome node(const Case& c, bool tf_at_particle = true) {
    Outcome out;
    auto s = scalar(c);
    if (!s.ok()) return {s.status(), {}};
    auto particles = core::build_node_particles(c.mesh.view(), *s, core::NodeVolume::dual, false);
    if (!particles.ok()) return {particles.status(), {}};
    auto r = vk::NodeRenderer::create(device(), *particles);
    if (!r.ok()) return {r.status(), {}};
    if (auto st = (*r)->set_transfer_function(core::tabulate(linear_light(c.tf))); !st.ok()) return {st, {}};
    vk::RenderOptions o = options(c);
    o.node_tf_at_particle = tf_at_particle;
    out.image = (*r)->render(c.camera, o, &out.stats);
    return out;
  }
  static Outcome cell(const Case& c) {
    Outcome out;
    auto s = scalar(c);
    if (!s.ok()) return {s.status(), {}};
    auto particles = core::build_cell_particles(c.mesh.view(), *s);
    if (!particles.ok()) return {particles.status(), {}};
    auto r = vk::CellRenderer::create(device(), *particles);
    if (!r.ok()) return {r.status(), {}};
    if (auto st = (*r)->set_transfer_function(core::tabulate(linear_light(c.tf))); !st.ok()) return {st, {}};
    vk::CellSettings settings;
    vk::CellRenderStats stats;
    out.image = (*r)->render(c.camera, options(c), settings, &stats);
    out.stats = stats;
    return out;
  }

  // Both particle methods render within `node_db` / `cell_db` of the reference, and closer to it
  // than an empty image (the background alone) is; or, where a bound is kOverCovers, the method
  // is known to fail by over-covering: particles larger than the cells they stand for make the
  // image at least 1.3 times as opaque as the reference, on average over the pixels.
  static void expect_close(const Case& c, double node_db, double cell_db) {
    const Outcome ref = reference(c);
    ASSERT_TRUE(ref.image.ok()) << ref.image.status().message;
    ASSERT_TRUE(finite(*ref.image));
    const double empty = core::compare_rgb(core::Image::make(ref.image->width, ref.image->height, false), *ref.image)->psnr;
    const std::pair<const char*, Outcome> methods[] = {{"node", node(c)}, {"cell", cell(c)}};
    for (const auto& [name, out] : methods) {
      ASSERT_TRUE(out.image.ok()) << name << ": " << out.image.status().message;
      ASSERT_TRUE(finite(*out.image)) << name;
      const double psnr = core::compare_rgb(*out.image, *ref.image)->psnr;
      std::cout << "[ stability ] " << ::testing::UnitTest::GetInstance()->current_test_info()->name() << " " << name
                << ": " << psnr << " dB (an empty image: " << empty << " dB; mean opacity "
                << mean_alpha(*out.image) / mean_alpha(*ref.image) << " x the reference's)\n";
      const double bound = std::string(name) == "node" ? node_db : cell_db;
      if (bound == kOverCovers) {
        EXPECT_GE(mean_alpha(*out.image), 1.3 * mean_alpha(*ref.image)) << name;
        continue;
      }
      EXPECT_GE(psnr, bound) << name;
      if (std::isfinite(empty)) {
        EXPECT_GT(psnr, empty) << name << ": no closer to the reference than an empty image";
      }
    }
  }

  static double mean_alpha(const core::Image& img) {
    double sum = 0.0;
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) sum += img.rgba[i];
    return sum / static_cast<double>(img.rgba.size() / 4);
  }
};

// The baseline the other cases are read against.
TEST_F(Stability, SmoothBlob) { expect_close(scene("smooth_blob"), 38, 38); }

// alpha -> 1 over most of the volume: particles opaque, the clamp at 1 - 1e-4 in the radius.
TEST_F(Stability, OpacityNearOne) {
  expect_close(scene("opacity_near_one"), 31, 39);
}

// An opaque TF: opacity 0.85 per dt over most of the field's range, where one particle per share
// stops being a Poisson process (docs/method.md §3.4).
TEST_F(Stability, OpaqueTf) {
  expect_close(scene("opaque_tf"), 42, 42);  // measured 44.2 and 44.6 dB
}

// Three narrow peaks of opacity, 2 % of the range wide each: node values rarely hit them.
TEST_F(Stability, NarrowTfPeaks) {
  expect_close(scene("narrow_peaks"), 41, 40);  // measured 42.8 and 42.1 dB (the background alone: 39.7)
}

// A 256-point TF (as KVS's are): opacity and colour oscillating over the range.
TEST_F(Stability, TfOf256Points) {
  expect_close(scene("tf_256_points"), 30, 30);  // measured 32.4 and 32.3 dB
}

// dt a twentieth of the mean edge: each particle's opacity per dt is the same, so the extinction
// is 20 times higher (small particles stand for much optical depth).
TEST_F(Stability, DtMuchSmallerThanTheCells) {
  expect_close(scene("dt_much_smaller"), 45, 46);  // measured 47.1 and 48.1 dB
}

// alpha = 0 everywhere: no particle, the background, no NaN.
TEST_F(Stability, OpacityZeroEverywhere) {
  const Case c = scene("opacity_zero");
  expect_close(c, 200, 200);
  EXPECT_EQ(node(c).stats.drawn, 0u);
  EXPECT_EQ(cell(c).stats.drawn, 0u);
}

// Cell volumes over six orders of magnitude: spacing graded by 100 along each axis.
TEST_F(Stability, StronglyGradedMesh) {
  const Case c = scene("graded_mesh");
  const std::vector<double> v = core::cell_measures(c.mesh.view());
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  ASSERT_GT(*hi / *lo, 1e5);
  expect_close(c, 35, 37);
}

// Zero-volume cells (four nodes of one face) and slivers (a node 1e-9 above a face) added to
// the blob: they add no volume and no particles, and the reference sees through them.
TEST_F(Stability, SliversAndZeroVolumeCells) {
  const Case c = scene("slivers");
  expect_close(c, 38, 38);
}

// Every other cell in mirrored node order: |V| is used, so the image is that of the mesh as
// written correctly; the reference's is the same to round-off.
TEST_F(Stability, InvertedCells) {
  Case c = scene("smooth_blob");
  const Case upright = scene("smooth_blob");
  for (std::size_t e = 0; e < c.mesh.cell_types.size(); e += 2) {
    std::swap(c.mesh.connectivity[c.mesh.offsets[e]], c.mesh.connectivity[c.mesh.offsets[e] + 1]);
  }
  ASSERT_LT(core::cell_measures(c.mesh.view())[0], 0.0);
  EXPECT_LT(core::compare_rgb(*reference(c).image, *reference(upright).image)->max_abs, 1e-5);
  expect_close(c, 38, 38);
}

// NaN and Inf scalars at a tenth of the nodes: node mode skips those nodes, cell mode the cells
// touching them, the reference makes those cells transparent; no NaN reaches a pixel.
TEST_F(Stability, NonFiniteScalars) {
  const Case c = scene("non_finite_scalars");
  expect_close(c, 33, 38);
}

// The eye at the blob's centre, looking along +z with a 60 degree view.
TEST_F(Stability, CameraInsideTheVolume) {
  const Case c = scene("camera_inside");
  // The one case where reading the TF at each particle loses (22.4 dB; at the node: 28.2 dB).
  expect_close(c, 21, 21);
}

// Zoomed in 1000 times: a pixel is 1e-3 of a cell, particles are far above the radius cap.
TEST_F(Stability, ExtremeZoomIn) {
  expect_close(scene("zoom_in"), 23, 21);
}

// Zoomed out: the blob covers a few pixels, and a cell particle of the default 1-pixel radius is
// larger than the cells it is drawn in.
TEST_F(Stability, ExtremeZoomOut) {
  expect_close(scene("zoom_out"), 73, kOverCovers);
}

// One tetrahedron and one hexahedron.
TEST_F(Stability, OneCell) {
  // Node particles are one per node: a lone cell is their worst case (4 or 8 particles, each
  // about as large as the cell, carry the whole field; docs/method.md §5.6). With the TF read at
  // each particle they stay near the reference (19.2 and 26.2 dB); read at the node, they
  // over-cover.
  for (const auto& [name, node_db, cell_db] : {std::tuple{"one_hexahedron", 18.0, 21.0}, std::tuple{"one_tetrahedron", 24.0, 27.0}}) {
    const Case c = scene(name);
    expect_close(c, node_db, cell_db);
    const Outcome at_node = node(c, false);
    ASSERT_TRUE(at_node.image.ok()) << at_node.image.status().message;
    EXPECT_GE(mean_alpha(*at_node.image), 1.3 * mean_alpha(*reference(c).image)) << "the TF read at the node over-covers";
  }
}

// No cells, no nodes (an MPI rank's empty piece, say): the background, from every method.
TEST_F(Stability, EmptyMesh) {
  Case c;
  c.mesh.points = core::DataArray::make(core::ScalarType::float64, 3, 0);
  bench::finish_scene(c, bench::stability_blob, kPixels);
  for (const auto& [name, out] : {std::pair{"reference", reference(c)}, std::pair{"node", node(c)}, std::pair{"cell", cell(c)}}) {
    ASSERT_TRUE(out.image.ok()) << name << ": " << out.image.status().message;
    EXPECT_EQ(out.stats.drawn, 0u) << name;
    for (const float v : out.image->rgba) ASSERT_EQ(v, 0.0f) << name;
  }
}

// Surface or line cells only: node particles are slabs or rods (docs/method.md §5; their coverage
// is asserted analytically in NodeRenderer.SurfaceAndLineCells), the reference integral has no
// volume to integrate (transparent, documented), cell particles need solids and say so.
void expect_lower_dimensional(const Outcome& ref, const Outcome& node, const Outcome& cell) {
  ASSERT_TRUE(ref.image.ok() && node.image.ok()) << ref.image.status().message << node.image.status().message;
  for (const float v : ref.image->rgba) ASSERT_EQ(v, 0.0f);
  EXPECT_GT(node.stats.drawn, 0u);
  EXPECT_TRUE(finite(*node.image));
  ASSERT_FALSE(cell.image.ok());
  EXPECT_NE(cell.image.status().message.find("only surface or line cells"), std::string::npos) << cell.image.status().message;
}

// The (n + 1)^2 nodes of [0, 1]^2 in the plane z = 0.5, facing the camera; no cells yet.
Case plane_lattice(int n) {
  Case c;
  std::vector<double> points;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) points.insert(points.end(), {i / double(n), j / double(n), 0.5});
  }
  c.mesh.points = core::DataArray::from(points, 3);
  return c;
}

// Quads in the plane z = 0.5 facing the camera (node particles: the slab of docs/method.md §5).
TEST_F(Stability, SurfaceCellsOnly) {
  const int n = 16;
  Case c = plane_lattice(n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::int64_t a = i + (n + 1) * j;
      const std::int64_t quad[] = {a, a + 1, a + n + 2, a + n + 1};
      c.mesh.add_cell(core::CellType::quad, quad);
    }
  }
  bench::finish_scene(c, bench::stability_blob, kPixels);
  expect_lower_dimensional(reference(c), node(c), cell(c));
}

// Lines only: a grid of segments along x.
TEST_F(Stability, LineCellsOnly) {
  const int n = 8;
  Case c = plane_lattice(n);
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::int64_t a = i + (n + 1) * j;
      const std::int64_t line[] = {a, a + 1};
      c.mesh.add_cell(core::CellType::line, line);
    }
  }
  bench::finish_scene(c, bench::stability_blob, kPixels);
  expect_lower_dimensional(reference(c), node(c), cell(c));
}

}  // namespace
}  // namespace pbvr
