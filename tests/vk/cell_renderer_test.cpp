// Process 2 on the device: convergence to the reference integral without a floor, determinism,
// the TF change, the particle budget, cell fields, mixed cell types.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/mesh/generate.h"
#include "core/particles/cell_particles.h"
#include "core/particles/splat_cpu.h"
#include "core/reference/reference.h"
#include "tests/core/test_util.h"
#include "tests/vk/vk_test_util.h"
#include "vk/cell_renderer.h"

namespace pbvr {
namespace {

using test::VulkanTest;

// A smooth blob in a slab seen orthographically from above, the view inside the slab's extent so
// no silhouette (where particles overhang the mesh by their radius) enters the comparison.
struct Scene {
  core::Mesh mesh;
  core::ScalarField scalar;
  core::TransferFunction tf;
  core::Camera camera;
  double dt = 0.2;

  Scene() {
    mesh = core::box_mesh({10, 10, 4}, {-1, -1, -0.4}, {1, 1, 0.4}, core::BoxCells::tetrahedra);
    const core::MeshView v = mesh.view();
    for (std::int64_t i = 0; i < mesh.node_count(); ++i) {
      const glm::dvec3 p = v.point(i) - glm::dvec3(0.15, -0.1, 0.0);
      scalar.values.push_back(std::exp(-glm::dot(p, p) / 0.25));
    }
    scalar.min = 0;
    scalar.max = 1;
    tf = *core::builtin_preset("viridis");
    tf.convention = core::ColorConvention::linear;  // the bounds were measured in linear light
    for (auto& o : tf.opacity) o.alpha = 0.05 + 0.5 * o.alpha;
    camera.projection = core::Projection::orthographic;
    camera.eye = {0, 0, 3};
    camera.target = {0, 0, 0};
    camera.ortho_height = 1.4;
    camera.width = camera.height = 48;
  }

  core::Image reference() const {
    auto scene = core::ReferenceScene::build(mesh.view(), scalar);
    core::ReferenceOptions o;
    o.dt = dt;
    return *scene->render(tf, camera, o);
  }
};

class CellRenderer : public VulkanTest {
 protected:
  std::unique_ptr<vk::CellRenderer> renderer(const core::Mesh& mesh, const core::ScalarField& scalar, const core::TransferFunction& tf) {
    auto particles = core::build_cell_particles(mesh.view(), scalar);
    EXPECT_TRUE(particles.ok()) << particles.status().message;
    auto r = vk::CellRenderer::create(device(), *particles);
    EXPECT_TRUE(r.ok()) << r.status().message;
    EXPECT_TRUE((*r)->set_transfer_function(core::tabulate(tf)).ok());
    return std::move(r).value();
  }
  static vk::RenderOptions options(double dt, int repetitions) {
    vk::RenderOptions o;
    o.dt = dt;
    o.repetitions = repetitions;
    return o;
  }
  static vk::CellSettings cells(vk::Sampler sampler, double radius_pixels = 0.6) {
    vk::CellSettings c;
    c.sampler = sampler;
    c.radius_pixels = radius_pixels;
    return c;
  }
};

// The error falls as 1/sqrt(R) with no floor up to R = 256: the fitted slope of log RMSE against
// log R is near -1/2, and R = 256 still improves on R = 64 by most of the ideal factor 2.
TEST_F(CellRenderer, ConvergesAsOneOverSqrtRWithoutFloor) {
  const Scene s;
  const core::Image reference = s.reference();
  auto r = renderer(s.mesh, s.scalar, s.tf);
  for (vk::Sampler sampler : {vk::Sampler::rejection, vk::Sampler::metropolis}) {
    std::vector<double> log_r, log_e;
    double e64 = 0, e256 = 0;
    for (int reps : {4, 16, 64, 256}) {
      const double e = core::compare_rgb(*r->render(s.camera, options(s.dt, reps), cells(sampler)), reference)->rmse;
      log_r.push_back(std::log(reps));
      log_e.push_back(std::log(e));
      if (reps == 64) e64 = e;
      if (reps == 256) e256 = e;
    }
    const double mx = (log_r[0] + log_r[1] + log_r[2] + log_r[3]) / 4, my = (log_e[0] + log_e[1] + log_e[2] + log_e[3]) / 4;
    double sxy = 0, sxx = 0;
    for (int k = 0; k < 4; ++k) {
      sxy += (log_r[k] - mx) * (log_e[k] - my);
      sxx += (log_r[k] - mx) * (log_r[k] - mx);
    }
    const double slope = sxy / sxx;
    EXPECT_NEAR(slope, -0.5, 0.12) << "sampler " << static_cast<int>(sampler);
    EXPECT_GT(e64 / e256, 1.6) << "sampler " << static_cast<int>(sampler);
  }
}

TEST_F(CellRenderer, DeterministicAndTheTfChangeMatchesAFreshRender) {
  const Scene s;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  const auto c = cells(vk::Sampler::metropolis);
  const core::Image a = *r->render(s.camera, options(s.dt, 4), c);
  EXPECT_EQ(a.rgba, r->render(s.camera, options(s.dt, 4), c)->rgba);
  core::TransferFunction other = *core::builtin_preset("inferno");
  ASSERT_TRUE(r->set_transfer_function(core::tabulate(other)).ok());
  vk::CellRenderStats stats;
  const core::Image changed = *r->render(s.camera, options(s.dt, 4), c, &stats);
  EXPECT_GT(stats.count_s, 0.0);  // the TF change re-ran the count pass (the cost node mode avoids)
  auto fresh = renderer(s.mesh, s.scalar, other);
  EXPECT_EQ(changed.rgba, fresh->render(s.camera, options(s.dt, 4), c)->rgba);
  vk::RenderOptions seeded = options(s.dt, 4);
  seeded.seed = 3;
  EXPECT_NE(r->render(s.camera, seeded, c)->rgba, changed.rgba);
}

// The passes specialised for a mesh of tetrahedra and the general ones (forced by an unusable
// record of another type, which has no particles) draw the same image, with either sampler.
TEST_F(CellRenderer, SpecialisationChangesNoImage) {
  const Scene s;
  auto particles = core::build_cell_particles(s.mesh.view(), s.scalar);
  ASSERT_TRUE(particles.ok());
  core::CellParticles general = *particles;
  general.cells.push_back({static_cast<std::uint32_t>(core::vtk_id(core::CellType::line)), 0u, 0.0f, 0.0f, 0.0f, 0u});
  general.keys.push_back(static_cast<std::uint32_t>(general.keys.size()));
  general.solid.push_back(0);
  auto image = [&](const core::CellParticles& p, vk::Sampler sampler) {
    auto r = vk::CellRenderer::create(device(), p);
    EXPECT_TRUE(r.ok()) << r.status().message;
    EXPECT_TRUE((*r)->set_transfer_function(core::tabulate(s.tf)).ok());
    return *(*r)->render(s.camera, options(s.dt, 4), cells(sampler));
  };
  for (vk::Sampler sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
    const core::Image specialised = image(*particles, sampler), unspecialised = image(general, sampler);
    EXPECT_EQ(specialised.rgba, unspecialised.rgba) << "sampler " << static_cast<int>(sampler);
    EXPECT_EQ(specialised.depth, unspecialised.depth);
  }
}

// Arrays split into 256-byte segments (vk/array.h) give the image of unsplit arrays, for both
// samplers: the count, the per-repetition prefixes and run offsets, and the generation all read
// and write them.
TEST_F(CellRenderer, SplitArraysRenderTheSameImage) {
  const Scene s;
  auto image = [&](vk::Sampler sampler) {
    auto r = renderer(s.mesh, s.scalar, s.tf);
    return *r->render(s.camera, options(s.dt, 4), cells(sampler));
  };
  for (vk::Sampler sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
    const core::Image whole = image(sampler);
    core::Image split;
    {
      const test::Lowered lowered(device().caps.segment_log2, 8u);
      split = image(sampler);
    }
    EXPECT_EQ(whole.rgba, split.rgba) << "sampler " << static_cast<int>(sampler);
    EXPECT_EQ(whole.depth, split.depth);
  }
}

// Bands of rows (vk::pass_layout) give the image and the counters of whole passes, for both
// samplers: every band regenerates the repetition's particles and keeps the samples of its rows.
TEST_F(CellRenderer, BandsOfRowsRenderTheSameImage) {
  const Scene s;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  for (vk::Sampler sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
    vk::CellRenderStats whole_stats, band_stats;
    const core::Image whole = *r->render(s.camera, options(s.dt, 3), cells(sampler), &whole_stats);
    core::Image banded;
    {
      const test::Lowered lowered(device().caps.pass_sample_bytes, vk::sample_buffer_bytes(48, 5, 1));
      auto img = r->render(s.camera, options(s.dt, 3), cells(sampler), &band_stats);
      ASSERT_TRUE(img.ok()) << img.status().message;
      banded = *img;
    }
    EXPECT_EQ(band_stats.bands, 10) << "sampler " << static_cast<int>(sampler);
    EXPECT_EQ(whole.rgba, banded.rgba) << "sampler " << static_cast<int>(sampler);
    EXPECT_EQ(whole.depth, banded.depth);
    EXPECT_EQ(whole_stats.drawn, band_stats.drawn);
    EXPECT_EQ(whole_stats.capped, band_stats.capped);
    EXPECT_EQ(whole_stats.culled, band_stats.culled);
  }
}

// One renderer's particle bound is checked before any work.
TEST_F(CellRenderer, TooManyParticlesPerRepetitionIsAnError) {
  const Scene s;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  vk::CellSettings c = cells(vk::Sampler::uniform);
  c.max_particles = vk::kMaxCellParticles + 1;
  auto img = r->render(s.camera, options(s.dt, 1), c);
  ASSERT_FALSE(img.ok());
  EXPECT_NE(img.status().message.find("--max-particles 2147483649"), std::string::npos) << img.status().message;
}

// The budget: fewer, larger particles with the same sigma; the image stays close.
TEST_F(CellRenderer, ParticleBudget) {
  const Scene s;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  vk::CellRenderStats free_stats, capped_stats;
  auto c = cells(vk::Sampler::uniform, 0.4);
  const core::Image free = *r->render(s.camera, options(s.dt, 64), c, &free_stats);
  EXPECT_FALSE(free_stats.budget_applied);
  c.max_particles = static_cast<std::uint64_t>(free_stats.expected_particles / 4);
  const core::Image capped = *r->render(s.camera, options(s.dt, 64), c, &capped_stats);
  EXPECT_TRUE(capped_stats.budget_applied);
  // The particles the device generated (each drawn or culled) per repetition: the budget, not
  // the free count, within the random rounding of the per-cell counts.
  const auto generated = [](const vk::CellRenderStats& st) { return static_cast<double>(st.drawn + st.culled) / 64; };
  EXPECT_NEAR(generated(capped_stats), static_cast<double>(c.max_particles), 0.05 * static_cast<double>(c.max_particles));
  EXPECT_NEAR(generated(free_stats), 4.0 * static_cast<double>(c.max_particles), 0.2 * static_cast<double>(c.max_particles));
  // Fewer, larger particles keep the coverage: the same mean opacity and the same image, to noise.
  const auto mean_alpha = [](const core::Image& img) {
    double sum = 0.0;
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) sum += img.rgba[i];
    return sum / static_cast<double>(img.rgba.size() / 4);
  };
  EXPECT_NEAR(mean_alpha(capped), mean_alpha(free), 0.02 * mean_alpha(free));
  EXPECT_GT(core::compare_rgb(free, capped)->psnr, 28.0);
}

TEST_F(CellRenderer, ZeroOpacityCostsNothing) {
  Scene s;
  for (auto& o : s.tf.opacity) o.alpha = 0.0;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  vk::CellRenderStats stats;
  const core::Image img = *r->render(s.camera, options(s.dt, 2), cells(vk::Sampler::uniform), &stats);
  EXPECT_EQ(stats.drawn, 0u);
  EXPECT_EQ(stats.expected_particles, 0.0);
  for (std::size_t i = 3; i < img.rgba.size(); i += 4) ASSERT_EQ(img.rgba[i], 0.0f);
}

// MFEM's mixed mesh (hexahedra, wedges, pyramids, tetrahedra) with a constant field: each
// vertical ray crosses thickness 1, coverage 1 - exp(-sigma).
TEST_F(CellRenderer, MixedCellTypesHomogeneous) {
  auto loaded = core::io::read_mesh(test::data_file("mfem/tinyzoo/Cycle000000/data.pvtu"));
  ASSERT_TRUE(loaded.ok());
  core::ScalarField s;
  s.values.assign(loaded->mesh.node_count(), 0.5);
  core::TransferFunction tf;
  tf.colors = {{0, {1, 1, 1}}, {1, {1, 1, 1}}};
  tf.opacity = {{0, 0.3, 0.5, 0}, {1, 0.3, 0.5, 0}};
  auto r = renderer(loaded->mesh, s, tf);
  core::Camera c;
  c.projection = core::Projection::orthographic;
  c.eye = {1, 0.5, 3};
  c.target = {1, 0.5, 0};
  c.ortho_height = 0.8;
  c.width = 64;
  c.height = 32;
  const double expected = 1 - std::exp(std::log(0.7) / 0.25 * 1.0);
  for (vk::Sampler sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
    const core::Image img = *r->render(c, options(0.25, 32), cells(sampler, 0.7));
    double mean = 0;
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) mean += img.rgba[i] / (64 * 32);
    EXPECT_NEAR(mean, expected, 0.01) << static_cast<int>(sampler);
  }
}

// Renders the tinyzoo mesh (tets, hexes, wedges, pyramids) on the device and with the C++
// compile of the same shared sources (core::CellKernel), and counts what differs.
struct TwinComparison {
  int differing = 0;  // pixels whose coverage differs
  std::uint64_t drawn = 0;
  std::uint64_t samples_tested = 0;
  double sigma_volume = 0.0;
  vk::CellRenderStats stats;
  double device_sigma_volume = 0.0;
};

TwinComparison compare_tinyzoo_with_cpu_twin(vk::Device& device, const core::Camera& c, const vk::RenderOptions& o,
                                             const vk::CellSettings& settings) {
  TwinComparison out;
  auto loaded = core::io::read_mesh(test::data_file("mfem/tinyzoo/Cycle000000/data.pvtu"));
  EXPECT_TRUE(loaded.ok());
  const core::MeshView v = loaded->mesh.view();
  core::ScalarField s;
  for (std::int64_t i = 0; i < v.node_count; ++i) s.values.push_back(0.5 + 0.4 * std::sin(3 * v.point(i).x + 2 * v.point(i).y));
  s.min = 0.1;
  s.max = 0.9;
  core::TransferFunction tf = core::builtin_preset("viridis")->rescaled(0.1, 0.9);
  auto particles = core::build_cell_particles(v, s);
  auto r = vk::CellRenderer::create(device, *particles);
  const core::TransferTable table = core::tabulate(tf);
  EXPECT_TRUE((*r)->set_transfer_function(table).ok());
  const core::Image gpu = *(*r)->render(c, o, settings, &out.stats);
  out.device_sigma_volume = (*r)->sigma_volume();
  gpu::RenderParams p = core::render_params(c, table, o);
  p.sampler_kind = static_cast<std::uint32_t>(settings.sampler);
  p.max_per_cell = settings.max_per_cell;
  p.cell_radius = static_cast<float>(out.stats.radius);
  const core::CellKernel kernel(*particles, table.entries, p);
  std::vector<double> alpha(static_cast<std::size_t>(c.width) * c.height, 0.0);
  std::vector<std::atomic<std::uint64_t>> samples(alpha.size());
  for (int rep = 0; rep < o.repetitions; ++rep) {
    for (auto& x : samples) x.store(~std::uint64_t{0});
    for (std::uint32_t e = 0; e < particles->cells.size(); ++e) {
      const gpu::CellCount count = kernel.count(e);
      if (rep == 0) out.sigma_volume += count.sigma_volume;
      if (!(count.sigma_volume > 0)) continue;
      const std::uint32_t n = kernel.particles(count, e, static_cast<std::uint32_t>(rep));
      for (std::uint32_t k = 0; k < n; ++k) {
        const auto [center, scalar] = kernel.particle(count, e, static_cast<std::uint32_t>(rep), k);
        if (const auto tested = kernel.splat(center, scalar, samples.data())) {
          ++out.drawn;
          out.samples_tested += *tested;
        }
      }
    }
    for (std::size_t i = 0; i < samples.size(); ++i) alpha[i] += samples[i].load() != ~std::uint64_t{0} ? 1.0 / o.repetitions : 0.0;
  }
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    if (std::abs(alpha[i] - gpu.rgba[4 * i + 3]) > 1e-6) ++out.differing;
  }
  return out;
}

core::Camera tinyzoo_camera(int width, int height) {
  core::Camera c;
  c.projection = core::Projection::orthographic;
  c.eye = {1, 0.5, 3};
  c.target = {1, 0.5, 0};
  c.ortho_height = 1.2;
  c.width = width;
  c.height = height;
  return c;
}

// The device and its CPU twin agree on a mesh of every solid type: the same counts, the same
// particles in the same cells (the per-repetition run prefixes and the search that maps a thread
// to its cell), the same samples. Only samples whose coverage test sits within float round-off of
// the boundary may differ.
TEST_F(CellRenderer, AgreesWithItsCpuTwin) {
  for (vk::Sampler sampler : {vk::Sampler::uniform, vk::Sampler::metropolis}) {
    const TwinComparison t = compare_tinyzoo_with_cpu_twin(device(), tinyzoo_camera(96, 64), options(0.25, 3), cells(sampler, 0.8));
    EXPECT_NEAR(t.device_sigma_volume, t.sigma_volume, 1e-5 * t.sigma_volume);
    EXPECT_EQ(t.stats.drawn, t.drawn);
    EXPECT_EQ(t.stats.samples_tested, t.samples_tested);
    ASSERT_GT(t.drawn, 1000u);
    EXPECT_EQ(t.stats.large, 0u);
    EXPECT_LE(t.differing, 6) << "of 96x64 pixels, sampler " << static_cast<int>(sampler);
  }
}

// Particles of 200 pixels radius: one footprint is more loop iterations than llvmpipe runs in
// one invocation (65535, then every loop stops silently); they go through the queue of large
// particles and none may lose part of its footprint.
TEST_F(CellRenderer, LargeParticlesAgreeWithTheCpuTwin) {
  vk::RenderOptions o = options(0.25, 2);
  o.radius_cap_pixels = 1000;
  const TwinComparison t = compare_tinyzoo_with_cpu_twin(device(), tinyzoo_camera(480, 320), o, cells(vk::Sampler::uniform, 200.0));
  EXPECT_EQ(t.stats.drawn, t.drawn);
  ASSERT_GT(t.drawn, 0u);
  EXPECT_GT(t.stats.large, 0u);
  EXPECT_LE(t.differing, 6) << "of 480x320 pixels";
}

// A cell field (one scalar per cell) against the reference with the same cell field.
TEST_F(CellRenderer, CellFieldAgainstReference) {
  const Scene base;
  core::ScalarField cell;
  cell.association = core::Association::cell;
  const core::MeshView v = base.mesh.view();
  std::array<std::int64_t, core::kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < v.cell_count; ++e) {
    v.cell_nodes(e, ids);
    cell.values.push_back((base.scalar.values[ids[0]] + base.scalar.values[ids[1]] + base.scalar.values[ids[2]] + base.scalar.values[ids[3]]) / 4);
  }
  auto scene = core::ReferenceScene::build(v, cell);
  core::ReferenceOptions ro;
  ro.dt = base.dt;
  const core::Image reference = *scene->render(base.tf, base.camera, ro);
  auto r = renderer(base.mesh, cell, base.tf);
  const core::Image img = *r->render(base.camera, options(base.dt, 64), cells(vk::Sampler::uniform));
  EXPECT_GT(core::compare_rgb(img, reference)->psnr, 38.0);
}

TEST_F(CellRenderer, BadSettingsAreErrors) {
  const Scene s;
  auto r = renderer(s.mesh, s.scalar, s.tf);
  auto c = cells(vk::Sampler::uniform, 0.0);
  EXPECT_NE(r->render(s.camera, options(s.dt, 1), c).status().message.find("radius"), std::string::npos);
  vk::RenderOptions shaded = options(s.dt, 1);
  shaded.shading = true;
  EXPECT_FALSE(r->render(s.camera, shaded, cells(vk::Sampler::uniform)).ok());
}

}  // namespace
}  // namespace pbvr
