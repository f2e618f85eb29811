// Process 2's samplers and counts on single cells of every type, through the CPU compile of the
// shared sources (the device runs the same text): uniform sampling is uniform in physical volume
// (the exact centroid, also for a warped hexahedron where uniform parametric sampling is not),
// Metropolis and rejection follow rho(S(x)) (the exact rho-weighted mean of S), and the count
// pass integrates sigma exactly. References are independent high-order quadratures in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include <glm/geometric.hpp>

#include "core/geometry/cell_map.h"
#include "core/method.h"
#include "core/particles/cell_particles.h"
#include "core/particles/render_params.h"
#include "core/particles/splat_cpu.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

using glm::dvec3;

struct Case {
  const char* name;
  CellType type;
  std::vector<dvec3> points;
};

std::vector<Case> cases() {
  const std::vector<dvec3> hex = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::vector<dvec3> warped = hex;
  warped[6] += dvec3(0.3, 0.2, 1.0);  // three faces non-planar, the map far from affine
  return {{"tetra", CellType::tetra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
          {"hexahedron", CellType::hexahedron, hex},
          {"warped_hexahedron", CellType::hexahedron, warped},
          {"wedge", CellType::wedge, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1.2}, {0, 1, 1.0}, {1, 0, 0.8}}},
          {"pyramid", CellType::pyramid, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.3}, {0, 1, 0}, {0.4, 0.6, 1.0}}}};
}

// Integral of f over the cell in double: a 4^3 grid of sub-boxes of 8^3 Gauss points over the
// cube, mapped onto the parametric domain (with the mapping's Jacobian), times |det J|.
double integrate(const Case& c, const std::function<double(const dvec3&)>& f) {
  static const double x8[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                               0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
  static const double w8[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                               0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};
  double total = 0;
  const int n = 4;
  for (int bi = 0; bi < n; ++bi)
    for (int bj = 0; bj < n; ++bj)
      for (int bk = 0; bk < n; ++bk)
        for (int i = 0; i < 8; ++i)
          for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k) {
              const dvec3 q((bi + x8[i]) / n, (bj + x8[j]) / n, (bk + x8[k]) / n);
              dvec3 pc = q;
              double jac = 1;
              if (c.type == CellType::tetra) {
                pc = {q.x, q.y * (1 - q.x), q.z * (1 - q.x) * (1 - q.y)};
                jac = (1 - q.x) * (1 - q.x) * (1 - q.y);
              } else if (c.type == CellType::wedge) {
                pc = {q.x * (1 - q.y), q.x * q.y, q.z};
                jac = q.x;
              }
              const double det = std::abs(glm::determinant(jacobian(c.type, c.points, pc)));
              total += w8[i] * w8[j] * w8[k] / (n * n * n) * jac * det * f(map_to_world(c.type, c.points, pc));
            }
  return total;
}

// A cell with the scalar S = x, the TF alpha = 0.9 S over S in [0, 1.3] (so sigma = -ln(1 - alpha)
// / dt grows faster than linearly), dt = 0.5.
struct CellSetup {
  CellParticles mesh;
  TransferTable table;
  gpu::RenderParams params;
  double dt = 0.5;

  explicit CellSetup(const Case& c, std::uint32_t sampler) {
    Mesh m = test::single_cell(c.type, c.points);
    ScalarField s;
    for (const auto& p : c.points) s.values.push_back(p.x);
    mesh = *build_cell_particles(m.view(), s);
    TransferFunction tf;
    tf.colors = {{0, {1, 1, 1}}, {1.3, {1, 1, 1}}};
    tf.opacity = {{0, 0.0, 0.5, 0}, {1.3, 0.9, 0.5, 0}};
    table = tabulate(tf);
    ParticleSettings settings;
    settings.dt = dt;
    params = render_params(Camera{}, table, settings);
    params.sampler_kind = sampler;
    params.cell_radius = 0.01f;
    params.max_per_cell = 1u << 30;
  }
  double sigma(double x) const { return -std::log(1 - 0.9 * x / 1.3) / dt; }
};

// Mean of f over many particles (index over repetitions and particle indices: independent
// streams), with the standard error of the mean.
std::pair<double, double> sample_mean(const CellSetup& s, const std::function<double(const glm::vec3&, float)>& f, int n) {
  const CellKernel k(s.mesh, s.table.entries, s.params);
  const gpu::CellCount count = k.count(0);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto [x, scalar] = k.particle(count, 0, static_cast<std::uint32_t>(i / 64), static_cast<std::uint32_t>(i % 64));
    const double v = f(x, scalar);
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(sum2 / n - mean * mean, 0.0) / n)};
}

constexpr int kSamples = 200000;

TEST(CellSampling, UniformIsUniformInVolume) {
  for (const Case& c : cases()) {
    const CellSetup s(c, 0);
    const double volume = integrate(c, [](const dvec3&) { return 1.0; });
    for (int axis = 0; axis < 3; ++axis) {
      const double exact = integrate(c, [axis](const dvec3& x) { return x[axis]; }) / volume;
      const auto [mean, error] = sample_mean(s, [axis](const glm::vec3& x, float) { return x[axis]; }, kSamples);
      EXPECT_NEAR(mean, exact, 4.5 * error + 1e-6) << c.name << " axis " << axis;
    }
  }
}

// The test can tell: on the warped hexahedron, uniform parametric sampling has a centroid
// clearly off the exact one, so passing above is not by construction.
TEST(CellSampling, WarpedHexahedronNeedsTheJacobian) {
  const Case c = cases()[2];
  const double volume = integrate(c, [](const dvec3&) { return 1.0; });
  const double exact_z = integrate(c, [](const dvec3& x) { return x.z; }) / volume;
  double naive = 0;
  const int n = 64;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) naive += map_to_world(c.type, c.points, {(i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n}).z;
  naive /= n * n * n;
  EXPECT_GT(std::abs(naive - exact_z), 0.02);
}

class RhoSampler : public ::testing::TestWithParam<std::uint32_t> {};

// Metropolis (chain length from the count pass's burn-in) and rejection: the sample mean of S
// is the exact rho-weighted mean integral S sigma(S) / integral sigma(S).
TEST_P(RhoSampler, FollowsRho) {
  for (const Case& c : cases()) {
    const CellSetup s(c, GetParam());
    const double weight = integrate(c, [&](const dvec3& x) { return s.sigma(x.x); });
    const double exact = integrate(c, [&](const dvec3& x) { return x.x * s.sigma(x.x); }) / weight;
    const auto [mean, error] = sample_mean(s, [](const glm::vec3&, float scalar) { return scalar; }, kSamples);
    // Metropolis stops within 1e-3 total variation of its target: |bias| <= 1e-3 * range(S).
    const double bias = GetParam() == 1 ? 1e-3 * 1.3 : 0.0;
    EXPECT_NEAR(mean, exact, 4.5 * error + bias + 1e-6) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(CellSampling, RhoSampler, ::testing::Values(1u, 2u),
                         [](const auto& p) { return p.param == 1u ? "metropolis" : "rejection"; });

// KVS's case: S = x on the unit tetrahedron; its Metropolis gives 0.3645 where the exact
// rho-weighted mean is higher. Ours matches the exact value (here for this TF).
TEST(CellSampling, UnitTetMetropolisIsUnbiased) {
  const Case c = cases()[0];
  const CellSetup s(c, 1);
  const double weight = integrate(c, [&](const dvec3& x) { return s.sigma(x.x); });
  const double exact = integrate(c, [&](const dvec3& x) { return x.x * s.sigma(x.x); }) / weight;
  const auto [mean, error] = sample_mean(s, [](const glm::vec3&, float scalar) { return scalar; }, 400000);
  EXPECT_NEAR(mean, exact, 4.5 * error + 1.3e-3);
  EXPECT_GT(exact, 0.27);  // x's uniform mean on this tet is 0.25; the weighting pulls it up
}

TEST(CellSampling, CountIsTheIntegralOfSigma) {
  for (const Case& c : cases()) {
    const CellSetup s(c, 0);
    const CellKernel k(s.mesh, s.table.entries, s.params);
    const gpu::CellCount count = k.count(0);
    const double exact = integrate(c, [&](const dvec3& x) { return s.sigma(x.x); });
    // Tetrahedra: B-spline x Gauss, exact up to float; others: 2^3 x 3^3 Gauss (the stated
    // 1e-4 for the warped hexahedron, ~1e-5 for the others).
    const double tolerance = c.type == CellType::tetra ? 2e-6 : (std::string(c.name).find("warped") != std::string::npos ? 1e-4 : 2e-5);
    EXPECT_NEAR(count.sigma_volume / exact, 1.0, tolerance) << c.name;
    double top = 0;
    for (const auto& p : c.points) top = std::max(top, p.x);
    EXPECT_NEAR(count.sigma_max, s.sigma(top), 1e-4 * count.sigma_max) << c.name;
  }
}

// The count of a tetrahedron takes the whole table segments its scalar range covers from the sigma
// table's prefix sums and its maximum from the sparse levels (two reads each, whatever their
// number): against the integral and the maximum of the table's own sigma, for an oscillating TF
// tabulated at 2 to 8192 entries (so the cell spans 0 to 8000 whole segments), and for a
// scalar range narrower than one segment.
TEST(CellSampling, CountIsExactWhateverTheTableSize) {
  const Case tet = cases()[0];
  TransferFunction tf;
  tf.colors = {{0, {1, 1, 1}}, {1.3, {1, 1, 1}}};
  for (int k = 0; k <= 40; ++k) tf.opacity.push_back({1.3 * k / 40.0, 0.45 + 0.4 * std::sin(1.7 * k), 0.5, 0});
  for (const int size : {2, 64, 1024, 8192}) {
    for (const double width : {1.0, 0.01, 1e-4}) {
      CellSetup s(tet, 0);
      Case c = tet;
      for (auto& p : c.points) p *= width;
      s.mesh = *build_cell_particles(test::single_cell(c.type, c.points).view(), [&] {
        ScalarField f;
        for (const auto& p : c.points) f.values.push_back(0.3 + p.x);
        return f;
      }());
      s.table = tabulate(tf, size);
      ParticleSettings settings;
      settings.dt = s.dt;
      s.params = render_params(Camera{}, s.table, settings);
      const CellKernel k(s.mesh, s.table.entries, s.params);
      const gpu::CellCount count = k.count(0);
      const auto sigma = [&](double v) { return method::f64::sigma_from_alpha(s.table.lookup(v).a, s.dt); };
      // S = 0.3 + x on the tetrahedron of edge `width`: the volume fraction at x is 3 (1 - x /
      // width)^2 / width, integrated in double between table nodes (sigma is smooth there).
      static constexpr double kX[8] = {0.0198550717512319, 0.1016667612931866, 0.2372337950418355, 0.4082826787521751,
                                       0.5917173212478249, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681};
      static constexpr double kW[8] = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436, 0.1813418916891810,
                                       0.1813418916891810, 0.1568533229389436, 0.1111905172266872, 0.0506142681451881};
      std::vector<double> cuts = {0.0, width};
      for (int e = 0; e < size; ++e) {
        const double x = s.table.lo + (s.table.hi - s.table.lo) * e / (size - 1) - 0.3;
        if (x > 0 && x < width) cuts.push_back(x);
      }
      std::sort(cuts.begin(), cuts.end());
      double exact = 0;
      for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        for (int g = 0; g < 8; ++g) {
          const double x = cuts[i] + (cuts[i + 1] - cuts[i]) * kX[g];
          exact += kW[g] * (cuts[i + 1] - cuts[i]) * 3 * (1 - x / width) * (1 - x / width) / width * sigma(0.3 + x);
        }
      }
      exact *= width * width * width / 6;
      EXPECT_NEAR(count.sigma_volume / exact, 1.0, 2e-5) << size << " entries, width " << width;
      double top = std::max(sigma(0.3), sigma(0.3 + width));
      for (int e = 0; e < size; ++e) {
        const double at = s.table.lo + (s.table.hi - s.table.lo) * e / (size - 1);
        if (at >= 0.3 && at <= 0.3 + width) top = std::max(top, sigma(at));
      }
      EXPECT_NEAR(count.sigma_max, top, 1e-5 * top) << size << " entries, width " << width;
    }
  }
}

// Poisson counts: in every repetition a cell's count is Poisson with the expected count as mean
// (mean, variance and P(0) = e^-mean; above 64 the rounded normal law: mean and variance), drawn
// afresh per repetition, so a ray meeting each particle with probability q keeps the transmittance
// exp(-mean q) (checked for q = 0.8, where a fixed count would give (1 - q)^mean).
TEST(CellSampling, CountsArePoisson) {
  const Case c = cases()[1];
  CellSetup s(c, 0);
  const CellKernel k(s.mesh, s.table.entries, s.params);
  for (const double expected : {0.3, 2.37, 20.0, 150.0}) {
    gpu::CellCount count = k.count(0);
    count.sigma_volume = static_cast<float>(expected * M_PI * s.params.cell_radius * s.params.cell_radius);
    double total = 0, squares = 0, empty = 0, kept = 0;
    int changes = 0;
    std::uint32_t previous = 0;
    const int reps = 100000;
    for (int r = 0; r < reps; ++r) {
      const std::uint32_t n = k.particles(count, 0, static_cast<std::uint32_t>(r));
      if (r > 0 && n != previous) ++changes;
      previous = n;
      total += n;
      squares += double(n) * n;
      empty += n == 0;
      kept += std::pow(0.2, double(n));
    }
    const double mean = total / reps, variance = squares / reps - mean * mean;
    EXPECT_NEAR(mean, expected, 4.5 * std::sqrt(expected / reps)) << expected;
    EXPECT_NEAR(variance, expected, 0.03 * expected) << expected;
    if (expected < 64) {
      EXPECT_NEAR(empty / reps, std::exp(-expected), 4.5 * std::sqrt(std::exp(-expected) / reps) + 1e-4) << expected;
      EXPECT_NEAR(kept / reps, std::exp(-0.8 * expected), 0.02 * std::exp(-0.8 * expected) + 1e-4) << expected;
    }
    EXPECT_GT(changes, reps / 4) << expected;  // not frozen across repetitions (KVS's mistake)
  }
}

TEST(CellSampling, JacobianBoundHolds) {
  for (const Case& c : cases()) {
    const double bound = jacobian_bound(c.type, c.points);
    double worst = 0;
    const int n = 24;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
          dvec3 pc(double(i) / n, double(j) / n, double(k) / n);
          if (c.type == CellType::tetra && pc.x + pc.y + pc.z > 1) continue;
          if (c.type == CellType::wedge && pc.x + pc.y > 1) continue;
          double det = std::abs(glm::determinant(jacobian(c.type, c.points, pc)));
          if (c.type == CellType::pyramid) det = k == n ? 0 : det / ((1 - pc.z) * (1 - pc.z));
          worst = std::max(worst, det);
        }
    EXPECT_GE(bound, worst * (1 - 1e-12)) << c.name;
    EXPECT_LE(bound, 3 * worst) << c.name;  // and not so loose that rejection wastes most proposals
  }
}

}  // namespace
}  // namespace pbvr::core
