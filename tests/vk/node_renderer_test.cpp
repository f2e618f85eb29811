// Process 1 on the device against the reference integrator, against its CPU twin, and its
// invariants: determinism, the TF change, counts, background, caps.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/geometry/geometry.h"
#include "core/mesh/generate.h"
#include "core/particles/convergence.h"
#include "core/particles/splat_cpu.h"
#include "core/reference/reference.h"
#include "tests/core/test_util.h"
#include "tests/vk/vk_test_util.h"
#include "vk/node_renderer.h"

namespace pbvr {
namespace {

using test::VulkanTest;

// A smooth blob on [-1, 1]^3 split into tetrahedra.
struct Scene {
  core::Mesh mesh;
  core::ScalarField scalar;
  core::TransferFunction tf;
  core::Camera camera;
  double dt = 0;

  explicit Scene(int n, int pixels) {
    mesh = core::box_mesh({n, n, n}, {-1, -1, -1}, {1, 1, 1}, core::BoxCells::tetrahedra);
    const core::MeshView v = mesh.view();
    for (std::int64_t i = 0; i < mesh.node_count(); ++i) {
      const glm::dvec3 p = v.point(i) - glm::dvec3(0.2, 0.1, 0.0);
      scalar.values.push_back(std::exp(-glm::dot(p, p) / 0.3));
    }
    scalar.min = 0;
    scalar.max = 1;
    tf = *core::builtin_preset("viridis");
    tf.convention = core::ColorConvention::linear;  // the bounds were measured in linear light
    for (auto& o : tf.opacity) o.alpha *= 0.6;
    camera = core::default_camera(core::bounds(v), pixels, pixels);
    dt = core::mean_edge_length(v);
  }

  core::Image reference() const {
    auto scene = core::ReferenceScene::build(mesh.view(), scalar);
    core::ReferenceOptions o;
    o.dt = dt;
    return *scene->render(tf, camera, o);
  }
};

class NodeRenderer : public VulkanTest {
 protected:
  std::unique_ptr<vk::NodeRenderer> renderer(const Scene& s, core::NodeVolume density = core::NodeVolume::dual) {
    auto particles = core::build_node_particles(s.mesh.view(), s.scalar, density, false);
    EXPECT_TRUE(particles.ok()) << particles.status().message;
    auto r = vk::NodeRenderer::create(device(), *particles);
    EXPECT_TRUE(r.ok()) << r.status().message;
    EXPECT_TRUE((*r)->set_transfer_function(core::tabulate(s.tf)).ok());
    return std::move(r).value();
  }
  static vk::RenderOptions options(const Scene& s, int repetitions) {
    vk::RenderOptions o;
    o.repetitions = repetitions;
    o.dt = s.dt;
    return o;
  }
  static double rmse(const core::Image& a, const core::Image& b) { return core::compare_rgb(a, b)->rmse; }
};

// The node image converges towards the integral as R grows, until its bias floor (the node
// scalar carried to a jittered position, and the per-share Poisson approximation, docs/method.md
// §3). Measured on this scene (12^3 x 6 tets, 96^2, lavapipe): PSNR 27.3, 33.4, 38.6 and 42.2 dB
// at R = 1, 4, 16, 64 (6 dB per 4x R while noise dominates); the thresholds leave ~1.5 dB.
TEST_F(NodeRenderer, ConvergesTowardsTheReference) {
  const Scene s(12, 96);
  const core::Image reference = s.reference();
  auto r = renderer(s);
  double previous = 1e9;
  std::vector<double> errors;
  for (int reps : {1, 4, 16, 64}) {
    const double e = rmse(*r->render(s.camera, options(s, reps)), reference);
    errors.push_back(e);
    EXPECT_LT(e, previous) << "R = " << reps;
    previous = e;
  }
  EXPECT_GT(20 * std::log10(1 / errors.front()), 25.8);
  EXPECT_GT(20 * std::log10(1 / errors.back()), 40.5);
  // Noise falls as 1/sqrt(R) while it dominates: R 1 -> 16 should give at least 2.5x of the ideal 4x.
  EXPECT_GT(errors[0] / errors[2], 2.5);
}

// Claim 6 exactly (rho = 1 / sum of the volumes of the node's cells) counts each cell once per
// node: the particles are ~k times denser than rho says, so the image is too opaque and stays
// biased; the dual density does not.
TEST_F(NodeRenderer, ClaimDensityIsBiasedDualIsNot) {
  const Scene s(12, 96);
  const core::Image reference = s.reference();
  auto claim = renderer(s, core::NodeVolume::claim);
  auto dual = renderer(s, core::NodeVolume::dual);
  const double e_claim = rmse(*claim->render(s.camera, options(s, 64)), reference);
  const double e_dual = rmse(*dual->render(s.camera, options(s, 64)), reference);
  EXPECT_GT(e_claim, 2 * e_dual);
  // Too opaque: the claim image is brighter on average (emission over black).
  const core::Image c = *claim->render(s.camera, options(s, 16)), d = *dual->render(s.camera, options(s, 16));
  double sum_c = 0, sum_d = 0;
  for (std::size_t i = 3; i < c.rgba.size(); i += 4) {
    sum_c += c.rgba[i];
    sum_d += d.rgba[i];
  }
  EXPECT_GT(sum_c, 1.2 * sum_d);
}

TEST_F(NodeRenderer, DeterministicAndTheTfChangeMatchesAFreshRender) {
  const Scene s(8, 64);
  core::TransferFunction other = *core::builtin_preset("cool to warm");
  auto r = renderer(s);
  const core::Image a1 = *r->render(s.camera, options(s, 8));
  const core::Image a2 = *r->render(s.camera, options(s, 8));
  EXPECT_EQ(a1.rgba, a2.rgba);
  EXPECT_EQ(a1.depth, a2.depth);
  ASSERT_TRUE(r->set_transfer_function(core::tabulate(other)).ok());
  EXPECT_EQ(r->last_upload_bytes(), core::TransferTable::kDefaultSize * sizeof(glm::vec4));  // the table, nothing else
  const core::Image changed = *r->render(s.camera, options(s, 8));
  Scene fresh_scene(8, 64);
  fresh_scene.tf = other;
  auto fresh = renderer(fresh_scene);
  const core::Image expected = *fresh->render(s.camera, options(s, 8));
  EXPECT_EQ(changed.rgba, expected.rgba);
  EXPECT_EQ(changed.depth, expected.depth);
  // Another seed is another ensemble.
  vk::RenderOptions seeded = options(s, 8);
  seeded.seed = 7;
  EXPECT_NE(r->render(s.camera, seeded)->rgba, changed.rgba);
}

// Two ways of drawing the same particles give the same image: another visit order (the pass
// walks the nodes along a Morton curve, core::NodeParticles::order; each particle depends only on
// its node's key, and the depth test not on the order particles land in), and the general shader
// instead of the one specialised for a mesh of tetrahedra (forced by a record of another type
// that no node uses).
TEST_F(NodeRenderer, VisitOrderAndSpecialisationChangeNoImage) {
  const Scene s(8, 64);
  auto particles = core::build_node_particles(s.mesh.view(), s.scalar, core::NodeVolume::dual, false);
  ASSERT_TRUE(particles.ok());
  std::vector<std::uint32_t> lattice(particles->order.size());
  std::iota(lattice.begin(), lattice.end(), 0u);
  EXPECT_NE(particles->order, lattice);  // the Morton order is not the lattice's
  auto image = [&](const core::NodeParticles& p) {
    auto r = vk::NodeRenderer::create(device(), p);
    EXPECT_TRUE(r.ok()) << r.status().message;
    EXPECT_TRUE((*r)->set_transfer_function(core::tabulate(s.tf)).ok());
    return *(*r)->render(s.camera, options(s, 8));
  };
  const core::Image morton = image(*particles);
  core::NodeParticles reordered = *particles;
  std::reverse(reordered.order.begin(), reordered.order.end());
  const core::Image reversed = image(reordered);
  EXPECT_EQ(morton.rgba, reversed.rgba);
  EXPECT_EQ(morton.depth, reversed.depth);
  core::NodeParticles general = *particles;
  general.cells.push_back({static_cast<std::uint32_t>(core::vtk_id(core::CellType::line)), 0u});
  const core::Image unspecialised = image(general);
  EXPECT_EQ(morton.rgba, unspecialised.rgba);
  EXPECT_EQ(morton.depth, unspecialised.depth);
}

// Arrays split into segments (as a mesh beyond one allocation is, vk/array.h) give the image of
// unsplit arrays: 256-byte segments split every array of this mesh many times, with every slot
// in use (the cell records, by an unspecialised mesh, and the gradients, by shading).
TEST_F(NodeRenderer, SplitArraysRenderTheSameImage) {
  const Scene s(8, 64);
  auto particles = core::build_node_particles(s.mesh.view(), s.scalar, core::NodeVolume::dual, true);
  ASSERT_TRUE(particles.ok());
  particles->cells.push_back({static_cast<std::uint32_t>(core::vtk_id(core::CellType::line)), 0u});
  vk::RenderOptions o = options(s, 8);
  o.shading = true;
  auto image = [&] {
    auto r = vk::NodeRenderer::create(device(), *particles);
    EXPECT_TRUE(r.ok()) << r.status().message;
    EXPECT_TRUE((*r)->set_transfer_function(core::tabulate(s.tf)).ok());
    auto img = (*r)->render(s.camera, o);
    EXPECT_TRUE(img.ok()) << img.status().message;
    return *img;
  };
  const core::Image whole = image();
  core::Image split;
  {
    const test::Lowered lowered(device().caps.segment_log2, 8u);
    split = image();
  }
  int covered = 0;
  for (std::size_t i = 3; i < whole.rgba.size(); i += 4) covered += whole.rgba[i] > 0.0f ? 1 : 0;
  EXPECT_GT(covered, 500);
  EXPECT_EQ(whole.rgba, split.rgba);
  EXPECT_EQ(whole.depth, split.depth);
}

// An image rendered in bands of rows (as one whose repetition exceeds the per-pass budget is)
// equals the image of whole passes of one repetition each (the order of the sums is then the
// same), bit for bit, and so do the counters: a budget of 3 rows of 64 pixels at L = 2 gives 22
// bands, the last one shorter.
TEST_F(NodeRenderer, BandsOfRowsRenderTheSameImage) {
  const Scene s(8, 64);
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 6);
  o.subpixel_level = 2;
  vk::RenderStats whole_stats, band_stats;
  const auto render = [&](std::uint32_t rows, vk::RenderStats& stats) {
    const test::Lowered lowered(device().caps.pass_sample_bytes, vk::sample_buffer_bytes(64, rows, 2));
    auto img = r->render(s.camera, o, &stats);
    EXPECT_TRUE(img.ok()) << img.status().message;
    return img.ok() ? *img : core::Image{};
  };
  const core::Image whole = render(64, whole_stats), banded = render(3, band_stats);
  EXPECT_EQ(whole_stats.bands, 1);
  EXPECT_EQ(whole_stats.reps_per_pass, 1);
  EXPECT_EQ(band_stats.bands, 22);
  EXPECT_EQ(band_stats.reps_per_pass, 1);
  EXPECT_EQ(whole.rgba, banded.rgba);
  EXPECT_EQ(whole.depth, banded.depth);
  EXPECT_EQ(whole_stats.drawn, band_stats.drawn);
  EXPECT_EQ(whole_stats.culled, band_stats.culled);
  EXPECT_EQ(whole_stats.skipped_alpha, band_stats.skipped_alpha);
  EXPECT_GT(whole_stats.drawn, 0u);
}

// A new time step on the same mesh (the in-situ path): new scalars through set_node_scalars and
// update_nodes give the image a fresh setup with those scalars gives.
TEST_F(NodeRenderer, FieldsOnlyStepMatchesAFreshSetup) {
  Scene s(8, 64);
  auto particles = core::build_node_particles(s.mesh.view(), s.scalar, core::NodeVolume::dual, false);
  auto r = vk::NodeRenderer::create(device(), *particles);
  ASSERT_TRUE((*r)->set_transfer_function(core::tabulate(s.tf)).ok());
  ASSERT_TRUE((*r)->render(s.camera, options(s, 4)).ok());
  for (double& v : s.scalar.values) v = 1.0 - v;
  s.scalar.values[3] = NAN;
  ASSERT_TRUE(core::set_node_scalars(*particles, s.scalar).ok());
  EXPECT_EQ(particles->nonfinite_scalar, 1);
  ASSERT_TRUE((*r)->update_nodes(*particles).ok());
  const core::Image stepped = *(*r)->render(s.camera, options(s, 4));
  auto fresh = renderer(s);
  EXPECT_EQ(stepped.rgba, fresh->render(s.camera, options(s, 4))->rgba);
}

// The device and the C++ compile of the same shared sources agree: same particles, same
// samples; only samples whose coverage test sits within float round-off of the boundary may
// differ (transcendentals differ by ulps between the two).
// Pixels whose coverage differs between the device and core::NodeKernel (the same
// RenderParams, splatted on the CPU) over R repetitions at L = 1; `tested` gets the twin's
// footprint samples.
int differing_from_cpu_twin(vk::Device& device, const Scene& s, const vk::RenderOptions& o, vk::RenderStats* stats,
                            std::uint64_t* tested) {
  auto particles = core::build_node_particles(s.mesh.view(), s.scalar, core::NodeVolume::dual, false);
  auto r = vk::NodeRenderer::create(device, *particles);
  const core::TransferTable table = core::tabulate(s.tf);
  EXPECT_TRUE((*r)->set_transfer_function(table).ok());
  const core::Image gpu = *(*r)->render(s.camera, o, stats);
  const gpu::RenderParams p = core::render_params(s.camera, table, o);
  const core::NodeKernel kernel(*particles, table.entries, p);
  const std::size_t pixels = static_cast<std::size_t>(s.camera.width) * s.camera.height;
  std::vector<double> alpha(pixels, 0.0);
  std::vector<std::atomic<std::uint64_t>> samples(pixels);
  for (int rep = 0; rep < o.repetitions; ++rep) {
    for (auto& v : samples) v.store(~std::uint64_t{0});
    for (std::uint32_t n = 0; n < particles->nodes.size(); ++n) {
      if (auto q = kernel.particle(n, static_cast<std::uint32_t>(rep))) *tested += kernel.splat(*q, n, samples.data()).value_or(0);
    }
    for (std::size_t i = 0; i < pixels; ++i) alpha[i] += samples[i].load() != ~std::uint64_t{0} ? 1.0 / o.repetitions : 0.0;
  }
  int differing = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    if (std::abs(alpha[i] - gpu.rgba[4 * i + 3]) > 1e-6) ++differing;
  }
  return differing;
}

TEST_F(NodeRenderer, AgreesWithItsCpuTwin) {
  const Scene s(8, 64);
  vk::RenderStats stats;
  std::uint64_t tested = 0;
  EXPECT_LE(differing_from_cpu_twin(device(), s, options(s, 4), &stats, &tested), 4) << "of 64^2 pixels";
  EXPECT_EQ(stats.large, 0u);
  EXPECT_EQ(stats.samples_tested, tested);  // the splat's work, counted per subgroup
  EXPECT_GT(tested, stats.drawn);
}

// Particles hundreds of pixels wide, many per thread: more loop iterations than llvmpipe runs
// in one invocation (65535, then every loop stops silently), so they go through the queue of
// large particles; none may lose part of its footprint.
TEST_F(NodeRenderer, LargeParticlesAgreeWithTheCpuTwin) {
  Scene s(2, 256);
  for (auto& o : s.tf.opacity) o.alpha = 0.9;
  vk::RenderOptions o = options(s, 8);
  o.radius_cap_pixels = 1000;
  vk::RenderStats stats;
  std::uint64_t tested = 0;
  EXPECT_LE(differing_from_cpu_twin(device(), s, o, &stats, &tested), 8) << "of 256^2 pixels";
  EXPECT_GT(stats.large, 0u);
  // Large particles are counted when queued; a subgroup's sum is a float (exact to 2^24).
  EXPECT_NEAR(static_cast<double>(stats.samples_tested), static_cast<double>(tested), 1e-6 * static_cast<double>(tested));
}

// Batches of repetitions (first_repetition) are the image's own repetitions: two batches of 4
// average to the R = 8 image. And the spread of batches estimates the noise honestly: against a
// R = 512 image (the same bias, a fraction of the noise) the true error of the R the estimate
// stopped at is within 30 % of the estimate.
TEST_F(NodeRenderer, BatchesAverageToTheImageAndEstimateItsNoise) {
  const Scene s(8, 64);
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 8);
  const core::Image whole = *r->render(s.camera, o);
  o.repetitions = 4;
  core::BatchStatistics batches;
  for (int first : {0, 4}) {
    o.first_repetition = first;
    ASSERT_TRUE(batches.add(*r->render(s.camera, o)).ok());
  }
  EXPECT_LT(core::compare_rgb(batches.mean(), whole)->max_abs, 1e-6);

  core::ErrorTarget target;
  target.rmse = 0.01;
  auto out = core::render_to_error(
      [&](int first, int count) {
        vk::RenderOptions b = options(s, count);
        b.first_repetition = 100000 + first;  // independent of the converged image's repetitions
        return r->render(s.camera, b);
      },
      target);
  ASSERT_TRUE(out.ok()) << out.status().message;
  ASSERT_TRUE(out->reached);
  const core::Image converged = *r->render(s.camera, options(s, 512));
  // The converged image's own noise is sqrt(R / 512) of the result's; remove it.
  const double measured = core::compare_rgb(out->image, converged)->rmse;
  const double noise = measured / std::sqrt(1.0 + out->repetitions / 512.0);
  EXPECT_NEAR(out->estimated_rmse / noise, 1.0, 0.3) << "R = " << out->repetitions;
}

// pbvr render --auto against the truth (pbvr reference) on a scene where the node mode's bias
// (about 0.10 here) and that of 1-pixel cell particles (0.04) exceed the target: each gives way to
// the next step, the report lists the attempts, and the image it keeps is within 1.25 times the
// target. A target below every step's bias is not reached: the command says so, and its estimate
// is within 25 % of the true error.
TEST_F(NodeRenderer, CliAutoMeetsTheTargetAgainstTheReference) {
  test::TempDir dir;
  const std::string mesh = test::data_file("vtk/tetraMesh.vtk").string();
  const auto ref = test::run_command(std::string(PBVR_CLI) + " reference " + mesh + " --size 64x64 -o " + (dir / "ref.exr").string());
  ASSERT_EQ(ref.status, 0) << ref.err;
  const std::string base = std::string(PBVR_CLI) + " render " + mesh + " --size 64x64 -o " + (dir / "auto.exr").string() +
                           " --force --report " + (dir / "report.json").string();
  for (const double target : {0.02, 0.005}) {
    const auto run = test::run_command(base + " --auto " + std::to_string(target));
    ASSERT_EQ(run.status, 0) << run.err;
    const auto report = nlohmann::json::parse(test::read_text(dir / "report.json"));
    const auto& a = report["renders"][0]["auto"];
    const double truth = core::compare_rgb(*core::read_exr(dir / "auto.exr"), *core::read_exr(dir / "ref.exr"))->rmse;
    const auto& attempts = a["attempts"];
    ASSERT_GE(attempts.size(), 2u) << a.dump();
    EXPECT_EQ(attempts[0]["mode"], target > 0.01 ? "node" : "cell");
    EXPECT_TRUE(attempts[0]["bias_limited"].get<bool>());
    EXPECT_EQ(a["mode"], "cell");
    EXPECT_GE(a["repetitions"].get<int>(), 16);
    EXPECT_NEAR(a["estimated_rmse"].get<double>() / truth, 1.0, 0.25) << a.dump();
    if (target > 0.01) {
      EXPECT_TRUE(a["reached"].get<bool>()) << a.dump();
      EXPECT_LE(truth, 1.25 * target);
    } else {
      EXPECT_FALSE(a["reached"].get<bool>()) << a.dump();
      EXPECT_NE(run.err.find("the bias limits it"), std::string::npos) << run.err;
    }
  }
}

TEST_F(NodeRenderer, CountsBackgroundAndZeroOpacity) {
  Scene s(6, 48);
  for (auto& o : s.tf.opacity) o.alpha = 0.5;
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 3);
  o.background = {0.25, 0.5, 0.75};
  vk::RenderStats stats;
  const core::Image img = *r->render(s.camera, o, &stats);
  EXPECT_EQ(stats.drawn, 3 * s.mesh.node_count());
  EXPECT_EQ(stats.skipped_alpha, 0u);
  // The corner pixel sees no particle: pure background, coverage 0, depth +inf.
  const glm::vec4 corner = img.pixel(0, 0);
  EXPECT_FLOAT_EQ(corner.r, 0.25f);
  EXPECT_FLOAT_EQ(corner.b, 0.75f);
  EXPECT_EQ(corner.a, 0.0f);
  EXPECT_TRUE(std::isinf(img.depth[0]));
  // alpha = 0 everywhere: nothing drawn, a clean background image, no NaN.
  for (auto& p : s.tf.opacity) p.alpha = 0.0;
  ASSERT_TRUE(r->set_transfer_function(core::tabulate(s.tf)).ok());
  const core::Image empty = *r->render(s.camera, o, &stats);
  EXPECT_EQ(stats.drawn, 0u);
  EXPECT_EQ(stats.skipped_alpha, 3 * s.mesh.node_count());
  for (std::size_t i = 0; i < empty.rgba.size(); i += 4) {
    ASSERT_FLOAT_EQ(empty.rgba[i + 1], 0.5f);
    ASSERT_EQ(empty.rgba[i + 3], 0.0f);
  }
}

TEST_F(NodeRenderer, RadiusCapIsReported) {
  Scene s(4, 64);
  for (auto& o : s.tf.opacity) o.alpha = 0.99;
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 2);
  o.radius_cap_pixels = 0.5;
  vk::RenderStats stats;
  ASSERT_TRUE(r->render(s.camera, o, &stats).ok());
  EXPECT_EQ(stats.capped, stats.drawn);
  o.radius_cap_pixels = 1000;
  ASSERT_TRUE(r->render(s.camera, o, &stats).ok());
  EXPECT_EQ(stats.capped, 0u);
}

// A homogeneous slab seen orthographically: coverage 1 - exp(-sigma L) up to the particle noise.
TEST_F(NodeRenderer, OrthographicSlab) {
  core::Mesh m = core::box_mesh({12, 12, 6}, {0, 0, 0}, {1, 1, 0.5}, core::BoxCells::tetrahedra);
  core::ScalarField s;
  s.values.assign(m.node_count(), 0.5);
  core::TransferFunction tf;
  tf.colors = {{0, {1, 1, 1}}, {1, {1, 1, 1}}};
  tf.opacity = {{0, 0.2, 0.5, 0}, {1, 0.2, 0.5, 0}};
  auto particles = core::build_node_particles(m.view(), s, core::NodeVolume::dual, false);
  auto r = vk::NodeRenderer::create(device(), *particles);
  ASSERT_TRUE((*r)->set_transfer_function(core::tabulate(tf)).ok());
  core::Camera c;
  c.projection = core::Projection::orthographic;
  c.eye = {0.5, 0.5, 2};
  c.target = {0.5, 0.5, 0};
  c.ortho_height = 0.6;
  c.width = c.height = 32;
  vk::RenderOptions o;
  o.dt = 0.1;
  o.repetitions = 64;
  const core::Image img = *(*r)->render(c, o);
  const double expected = 1 - std::exp(std::log(0.8) / 0.1 * 0.5);
  double mean = 0;
  for (std::size_t i = 3; i < img.rgba.size(); i += 4) mean += img.rgba[i] / (32 * 32);
  // 1024 pixels x 64 repetitions of Bernoulli coverage: the mean is within ~0.005 of its
  // expectation; the Poisson approximation per share adds a bias of a few per cent here.
  EXPECT_NEAR(mean, expected, 0.05);
}

TEST_F(NodeRenderer, SurfaceAndLineCells) {
  core::Mesh m;
  m.points = core::DataArray::from(std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 1, 0}, 3);
  m.add_cell(core::CellType::quad, std::vector<std::int64_t>{0, 1, 2, 3});
  m.add_cell(core::CellType::line, std::vector<std::int64_t>{4, 5});
  core::ScalarField s;
  s.values.assign(6, 1.0);
  core::TransferFunction tf;
  tf.colors = {{0, {1, 1, 1}}, {1, {1, 1, 1}}};
  tf.opacity = {{0, 0.5, 0.5, 0}, {1, 0.5, 0.5, 0}};
  auto particles = core::build_node_particles(m.view(), s, core::NodeVolume::dual, false);
  ASSERT_TRUE(particles.ok());
  EXPECT_EQ(particles->nodes[0].dimension, 2u);
  EXPECT_EQ(particles->nodes[4].dimension, 1u);
  EXPECT_NEAR(particles->nodes[0].measure, 0.25, 1e-6);  // a quarter of the unit quad
  auto r = vk::NodeRenderer::create(device(), *particles);
  ASSERT_TRUE((*r)->set_transfer_function(core::tabulate(tf)).ok());
  core::Camera c;
  c.projection = core::Projection::orthographic;
  c.eye = {1, 0.5, 3};
  c.target = {1, 0.5, 0};
  c.ortho_height = 1.2;
  c.width = 80;
  c.height = 40;
  vk::RenderOptions o;
  o.dt = 1.0;
  o.repetitions = 16;
  o.line_radius_pixels = 2;
  vk::RenderStats stats;
  const core::Image img = *(*r)->render(c, o, &stats);
  EXPECT_GT(stats.drawn, 0u);
  // Something of the quad (left half) and of the rod (x = 2, the right edge) shows.
  double quad = 0, rod = 0;
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 80; ++i) (i < 40 ? quad : rod) += img.pixel(i, j).a;
  }
  EXPECT_GT(quad, 1.0);
  EXPECT_GT(rod, 0.5);
}

// A time budget stops after the pass that spends it; the image averages the repetitions done.
TEST_F(NodeRenderer, TimeBudgetStopsEarly) {
  Scene s(8, 256);
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 4096);
  o.time_budget_s = 1e-9;
  vk::RenderStats stats;
  const core::Image img = *r->render(s.camera, o, &stats);
  EXPECT_EQ(stats.repetitions, stats.reps_per_pass);
  EXPECT_LT(stats.repetitions, 4096);
  vk::RenderOptions same = options(s, stats.repetitions);
  EXPECT_EQ(img.rgba, r->render(s.camera, same)->rgba);
}

TEST_F(NodeRenderer, BadOptionsAreErrors) {
  const Scene s(2, 16);
  auto r = renderer(s);
  vk::RenderOptions o = options(s, 1);
  o.dt = 0;
  EXPECT_FALSE(r->render(s.camera, o).ok());
  o = options(s, 0);
  EXPECT_FALSE(r->render(s.camera, o).ok());
  o = options(s, 1);
  o.shading = true;  // no gradients uploaded
  EXPECT_NE(r->render(s.camera, o).status().message.find("gradients"), std::string::npos);
}

}  // namespace
}  // namespace pbvr
