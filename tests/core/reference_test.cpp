// The reference integrator against closed forms (docs/method.md §1). Every expected value is derived
// in a comment; the integrator's stated accuracy is tolerance * (path length / scene diagonal),
// so with tolerance 1e-6 every check here holds to 1e-5.
#include <gtest/gtest.h>

#include <cmath>

#include "core/io/readers.h"
#include "core/mesh/generate.h"
#include "core/reference/reference.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

using glm::dvec3;

constexpr double kTol = 1e-5;

// A constant-colour TF with opacity alpha_lo at s = 0 rising linearly to alpha_hi at s = 1.
TransferFunction ramp_tf(const dvec3& srgb, double alpha_lo, double alpha_hi) {
  TransferFunction tf;
  tf.colors = {{0.0, srgb}, {1.0, srgb}};
  tf.opacity = {{0.0, alpha_lo, 0.5, 0.0}, {1.0, alpha_hi, 0.5, 0.0}};
  return tf;
}

ScalarField constant_field(const Mesh& m, double value) {
  ScalarField f;
  f.values.assign(m.node_count(), value);
  f.min = f.max = value;
  return f;
}

ScalarField node_function(const Mesh& m, double (*fn)(const dvec3&)) {
  ScalarField f;
  for (std::int64_t i = 0; i < m.node_count(); ++i) f.values.push_back(fn(m.view().point(i)));
  return f;
}

Image render(const Mesh& m, const ScalarField& s, const TransferFunction& tf, const Camera& cam, double dt) {
  auto scene = ReferenceScene::build(m.view(), s);
  EXPECT_TRUE(scene.ok()) << scene.status().message;
  ReferenceOptions options;
  options.dt = dt;
  options.tolerance = 1e-6;
  auto image = scene->render(tf, cam, options);
  EXPECT_TRUE(image.ok()) << image.status().message;
  return std::move(image).value();
}

// Orthographic camera looking down -z at the square [x0, x1] x [y0, y1] (pixel centres inside).
Camera looking_down(double x0, double x1, double y0, double y1, double z_eye, int n) {
  Camera c;
  c.projection = Projection::orthographic;
  c.eye = {(x0 + x1) / 2, (y0 + y1) / 2, z_eye};
  c.target = {c.eye.x, c.eye.y, 0.0};
  c.up = {0, 1, 0};
  c.ortho_height = y1 - y0;
  c.width = static_cast<int>(std::lround(n * (x1 - x0) / (y1 - y0)));
  c.height = n;
  return c;
}

// One orthographic pixel whose ray runs along +x at y = 0.2, z = 0.1.
Camera ray_along_x() {
  Camera c;
  c.projection = Projection::orthographic;
  c.eye = {-1, 0.2, 0.1};
  c.target = {0, 0.2, 0.1};
  c.up = {0, 0, 1};
  c.ortho_height = 1e-3;
  c.width = c.height = 1;
  return c;
}

class Slab : public ::testing::TestWithParam<BoxCells> {};

// Homogeneous slab of thickness L: I = c (1 - exp(-sigma L)), sigma = -ln(1 - alpha) / dt,
// alpha = 1 - exp(-sigma L); expected first-hit depth below the top z_top:
// z_top + 1/sigma - L e^(-sigma L) / (1 - e^(-sigma L)).
TEST_P(Slab, OrthographicClosedForm) {
  const double L = 1.5, dt = 0.25, a = 0.3;
  const Mesh m = box_mesh({4, 4, 6}, {0, 0, 0}, {1, 1, L}, GetParam());
  const dvec3 srgb(1.0, 0.5, 0.25);
  for (const ColorConvention colors : {ColorConvention::preset, ColorConvention::linear}) {
    TransferFunction tf = ramp_tf(srgb, a, a);
    tf.convention = colors;
    const Image img = render(m, constant_field(m, 0.5), tf, looking_down(0.05, 0.95, 0.05, 0.95, 3.0, 12), dt);
    const double sigma = -std::log(1 - a) / dt, absorbed = 1 - std::exp(-sigma * L);
    // Composited as given, or decoded from sRGB first.
    const dvec3 c = colors == ColorConvention::preset ? srgb : dvec3(1.0, 0.21404114048223255, 0.05087608817155679);
    const double depth = (3.0 - L) + 1 / sigma - L * std::exp(-sigma * L) / absorbed;
    for (int j = 0; j < img.height; ++j) {
      for (int i = 0; i < img.width; ++i) {
        const glm::vec4 p = img.pixel(i, j);
        ASSERT_NEAR(p.r, c.x * absorbed, kTol) << i << "," << j;
        ASSERT_NEAR(p.g, c.y * absorbed, kTol);
        ASSERT_NEAR(p.b, c.z * absorbed, kTol);
        ASSERT_NEAR(p.a, absorbed, kTol);
        ASSERT_NEAR(img.depth[img.index(i, j)], depth, 1e-4);
      }
    }
  }
}

// Perspective rays cross the slab along L / cos(theta).
TEST_P(Slab, PerspectivePathLengths) {
  const double L = 1.0, dt = 0.5, a = 0.5;
  const Mesh m = box_mesh({3, 3, 3}, {-2, -2, 0}, {2, 2, L}, GetParam());
  Camera cam;
  cam.eye = {0.1, 0.2, 3.0};
  cam.target = {0.1, 0.2, 0.0};
  cam.fovy_degrees = 40;
  cam.width = cam.height = 9;
  const Image img = render(m, constant_field(m, 0.0), ramp_tf({1, 1, 1}, a, a), cam, dt);
  const double sigma = -std::log(1 - a) / dt;
  for (int j = 0; j < cam.height; ++j) {
    for (int i = 0; i < cam.width; ++i) {
      const Ray r = cam.ray(i + 0.5, j + 0.5);
      const double path = L / -r.direction.z;  // every ray exits through the bottom inside |x|,|y| < 2
      ASSERT_NEAR(img.pixel(i, j).a, 1 - std::exp(-sigma * path), kTol) << i << "," << j;
    }
  }
}

// Edge cases on the same slab: rays exactly along internal faces (the Kuhn split's diagonal
// planes x = y contain the view direction) and through vertices (pixel centres on lattice
// nodes) must see the slab once, neither twice nor not at all.
TEST_P(Slab, RaysAlongFacesAndThroughVertices) {
  const double dt = 0.5, a = 0.4, L = 1.0;
  const Mesh m = box_mesh({4, 4, 4}, {0, 0, 0}, {1, 1, L}, GetParam());
  // 4 x 4 pixels over [0, 1]^2 centred on 1/8 + k/4: on the diagonal x = y when i = j; lattice
  // nodes are at multiples of 1/4, so shift the view by 1/8 to put centres on them.
  const double expected = 1 - std::exp(std::log(1 - a) / dt * L);
  for (double shift : {0.0, 0.125}) {
    Camera cam = looking_down(shift, 1 + shift, shift, 1 + shift, 2.0, 4);
    const Image img = render(m, constant_field(m, 0.0), ramp_tf({1, 1, 1}, a, a), cam, dt);
    for (int k = 0; k < 3; ++k) {
      // i = k, j = 3 - k is the pixel at (x, y) = (1/8 + k/4 + shift, 1/8 + k/4 + shift).
      EXPECT_NEAR(img.pixel(k, 3 - k).a, expected, kTol) << "shift " << shift << " k " << k;
    }
  }
}

// A perspective eye inside the slab: rays start at the eye, so the central ray crosses
// only the 0.3 below it.
TEST_P(Slab, CameraInsideTheVolume) {
  const double dt = 1.0, a = 0.6;
  const Mesh m = box_mesh({4, 4, 4}, {0, 0, 0}, {1, 1, 1}, GetParam());
  Camera cam;
  cam.eye = {0.5, 0.5, 0.3};
  cam.target = {0.5, 0.5, 0.0};
  cam.fovy_degrees = 60;
  cam.width = cam.height = 5;
  const Image img = render(m, constant_field(m, 0.0), ramp_tf({1, 1, 1}, a, a), cam, dt);
  const double sigma = -std::log(1 - a) / dt;
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 5; ++i) {
      const Ray r = cam.ray(i + 0.5, j + 0.5);
      const double path = 0.3 / -r.direction.z;  // exits through the bottom within 60 degrees
      EXPECT_NEAR(img.pixel(i, j).a, 1 - std::exp(-sigma * path), kTol) << i << "," << j;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Reference, Slab, ::testing::Values(BoxCells::hexahedra, BoxCells::tetrahedra),
                         [](const auto& p) { return p.param == BoxCells::hexahedra ? "hexahedra" : "tetrahedra"; });

// One tetrahedron with S = x and alpha = a S: along the ray y = 0.2, z = 0.1 (inside for
// 0 <= x <= 0.7) tau = (1/dt) integral_0^X -ln(1 - a x) dx = (1/dt) [(1 - aX) ln(1 - aX) / a + X].
TEST(Reference, LinearRampThroughOneTet) {
  const Mesh m = test::single_cell(CellType::tetra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  const double a = 0.8, dt = 0.1, X = 0.7;
  const Camera cam = ray_along_x();
  const Image img = render(m, node_function(m, [](const dvec3& p) { return p.x; }), ramp_tf({0.2, 0.6, 1.0}, 0.0, a), cam, dt);
  const double tau = ((1 - a * X) * std::log(1 - a * X) / a + X) / dt;
  EXPECT_NEAR(img.pixel(0, 0).a, 1 - std::exp(-tau), kTol);
  EXPECT_NEAR(img.pixel(0, 0).b, dvec3(0.2, 0.6, 1.0).z * (1 - std::exp(-tau)), kTol);
}

// A colour ramp along the same ray, against an independent midpoint-rule integral.
TEST(Reference, ColourRampAgreesWithQuadrature) {
  const Mesh m = test::single_cell(CellType::tetra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  TransferFunction tf;
  tf.colors = {{0.0, {0, 0, 1}}, {0.3, {1, 0, 0}}, {1.0, {1, 1, 0}}};
  tf.opacity = {{0.0, 0.1, 0.5, 0.0}, {0.5, 0.9, 0.5, 0.0}, {1.0, 0.2, 0.5, 0.0}};
  const double dt = 0.2;
  const Camera cam = ray_along_x();
  const Image img = render(m, node_function(m, [](const dvec3& p) { return p.x; }), tf, cam, dt);
  const int n = 200000;
  const double X = 0.7, h = X / n;
  double tau = 0;
  dvec3 radiance(0);
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) * h;
    const double sigma = -std::log(1 - tf.alpha(x)) / dt;
    radiance += tf.color(x) * sigma * std::exp(-(tau + 0.5 * sigma * h)) * h;
    tau += sigma * h;
  }
  EXPECT_NEAR(img.pixel(0, 0).r, radiance.x, 2e-5);
  EXPECT_NEAR(img.pixel(0, 0).g, radiance.y, 2e-5);
  EXPECT_NEAR(img.pixel(0, 0).b, radiance.z, 2e-5);
  EXPECT_NEAR(img.pixel(0, 0).a, 1 - std::exp(-tau), 2e-5);
}

// Two boxes touching at z = 1 without sharing nodes, S = 0.25 below and 0.75 above: seen from
// above, I = c2 (1 - e^-s2) + e^-s2 c1 (1 - e^-s1) with unit thickness each.
TEST(Reference, TwoTouchingBoxes) {
  Mesh below = box_mesh({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, BoxCells::hexahedra);
  const Mesh above = box_mesh({3, 3, 2}, {0, 0, 1}, {1, 1, 2}, BoxCells::tetrahedra);
  ScalarField s = constant_field(below, 0.25);
  const std::int64_t base = below.node_count();
  std::vector<double> xyz(below.points.data_as<double>(), below.points.data_as<double>() + 3 * base);
  xyz.insert(xyz.end(), above.points.data_as<double>(), above.points.data_as<double>() + 3 * above.node_count());
  below.points = DataArray::from(xyz, 3);
  for (std::int64_t e = 0; e < above.cell_count(); ++e) {
    std::vector<std::int64_t> ids(above.connectivity.begin() + above.offsets[e], above.connectivity.begin() + above.offsets[e + 1]);
    for (auto& id : ids) id += base;
    below.add_cell(above.cell_types[e], ids);
  }
  s.values.resize(below.node_count(), 0.75);
  TransferFunction tf;
  tf.colors = {{0.25, {1, 0, 0}}, {0.75, {0, 0, 1}}};
  tf.opacity = {{0.25, 0.3, 0.5, 0.0}, {0.75, 0.6, 0.5, 0.0}};
  const double dt = 1.0;
  const Image img = render(below, s, tf, looking_down(0.1, 0.9, 0.1, 0.9, 5.0, 4), dt);
  const double s1 = -std::log(0.7), s2 = -std::log(0.4);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      const glm::vec4 p = img.pixel(i, j);
      EXPECT_NEAR(p.b, 1 - std::exp(-s2), kTol);
      EXPECT_NEAR(p.r, std::exp(-s2) * (1 - std::exp(-s1)), kTol);
      EXPECT_NEAR(p.a, 1 - std::exp(-s1 - s2), kTol);
    }
  }
}

// A U-shaped (non-convex) mesh: two unit slabs at z in [0, 1] and [2, 3] joined by a wall at
// x in [2, 3]. A ray down at x < 1 leaves the mesh at z = 2 and re-enters at z = 1.
TEST(Reference, NonConvexMeshLeftAndReentered) {
  for (BoxCells kind : {BoxCells::hexahedra, BoxCells::tetrahedra}) {
    // 3 x 1 x 3 blocks of unit cubes, the middle row missing where x < 2.
    Mesh m = box_mesh({3, 1, 3}, {0, 0, 0}, {3, 1, 3}, BoxCells::hexahedra);
    Mesh u;
    u.points = m.points;
    for (std::int64_t e = 0; e < m.cell_count(); ++e) {
      const std::int64_t i = e % 3, k = e / 3;
      if (k == 1 && i < 2) continue;
      u.add_cell(CellType::hexahedron, std::span(m.connectivity).subspan(m.offsets[e], 8));
    }
    if (kind == BoxCells::tetrahedra) {
      // Split each kept cube the same way box_mesh does, by rebuilding from a tet box and
      // dropping the tets whose centroid lies in the hole.
      const Mesh t = box_mesh({3, 1, 3}, {0, 0, 0}, {3, 1, 3}, BoxCells::tetrahedra);
      u = Mesh{};
      u.points = t.points;
      for (std::int64_t e = 0; e < t.cell_count(); ++e) {
        dvec3 c(0);
        for (int k = 0; k < 4; ++k) c += t.view().point(t.connectivity[4 * e + k]) / 4.0;
        if (c.z > 1 && c.z < 2 && c.x < 2) continue;
        u.add_cell(CellType::tetra, std::span(t.connectivity).subspan(4 * e, 4));
      }
    }
    const double a = 0.5, dt = 1.0;
    const Image img = render(u, constant_field(u, 0.0), ramp_tf({1, 1, 1}, a, a), looking_down(0.1, 1.9, 0.1, 0.9, 5.0, 4), dt);
    const double one = 1 - a;  // transmittance of one unit slab
    for (int i = 0; i < img.width; ++i) {
      EXPECT_NEAR(img.pixel(i, 1).a, 1 - one * one, kTol) << (kind == BoxCells::hexahedra ? "hex" : "tet") << " pixel " << i;
    }
  }
}

// A hexahedron whose top node 6 is raised by d: the top face is the bilinear patch
// z = 1 + d x y, so a vertical ray at (x, y) crosses 1 + d x y.
TEST(Reference, WarpedHexahedronPath) {
  const double d = 0.6;
  const Mesh m = test::single_cell(CellType::hexahedron,
                                   {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1 + d}, {0, 1, 1}});
  const double a = 0.5, dt = 1.0, sigma = -std::log(1 - a) / dt;
  const Camera cam = looking_down(0.0, 1.0, 0.0, 1.0, 5.0, 8);
  const Image img = render(m, constant_field(m, 0.0), ramp_tf({1, 1, 1}, a, a), cam, dt);
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) {
      const double x = (i + 0.5) / 8, y = 1 - (j + 0.5) / 8;
      EXPECT_NEAR(img.pixel(i, j).a, 1 - std::exp(-sigma * (1 + d * x * y)), kTol) << i << "," << j;
    }
  }
}

// Trilinear interpolation inside a hexahedron: S = x y z on the unit cube (exactly trilinear),
// alpha = 0.9 S; along the vertical ray at (x, y): tau = integral_0^1 -ln(1 - 0.9 x y z) dz / dt.
TEST(Reference, TrilinearScalarInHexahedron) {
  const Mesh m = test::single_cell(CellType::hexahedron,
                                   {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
  const double dt = 0.3;
  const Camera cam = looking_down(0.0, 1.0, 0.0, 1.0, 5.0, 4);
  const Image img = render(m, node_function(m, [](const dvec3& p) { return p.x * p.y * p.z; }), ramp_tf({1, 1, 1}, 0.0, 0.9), cam, dt);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      const double x = (i + 0.5) / 4, y = 1 - (j + 0.5) / 4, k = 0.9 * x * y;
      const double tau = ((1 - k) * std::log(1 - k) / k + 1) / dt;
      EXPECT_NEAR(img.pixel(i, j).a, 1 - std::exp(-tau), kTol) << i << "," << j;
    }
  }
}

// A narrow opacity peak inside a hexahedron: S = x y z, alpha a triangle of height 0.6 over
// S in [0.48, 0.52] (0 elsewhere). Along the vertical ray at (x, y) with k = x y, S = k z crosses
// the peak over z in [0.48, 0.52] / k, a few per cent of the cell: an adaptive step over the
// whole cell sees none of it (every stage lands outside), so the pieces are split where S crosses
// the control points. tau = (1 / (k dt)) integral over the peak of -ln(1 - alpha(s)) ds, which
// for a triangle rising from 0 to h over width w is w ((1 - h) ln(1 - h) / h + 1) / dt per side.
TEST(Reference, NarrowPeakInsideAHexahedron) {
  const Mesh m = test::single_cell(CellType::hexahedron,
                                   {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
  const double dt = 0.3, h = 0.6, w = 0.02;
  TransferFunction tf;
  tf.colors = {{0.0, {1, 1, 1}}, {1.0, {1, 1, 1}}};
  tf.opacity = {{0.0, 0.0, 0.5, 0.0}, {0.5 - w, 0.0, 0.5, 0.0}, {0.5, h, 0.5, 0.0}, {0.5 + w, 0.0, 0.5, 0.0}, {1.0, 0.0, 0.5, 0.0}};
  const Camera cam = looking_down(0.0, 1.0, 0.0, 1.0, 5.0, 8);
  const Image img = render(m, node_function(m, [](const dvec3& p) { return p.x * p.y * p.z; }), tf, cam, dt);
  int crossed = 0;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) {
      const double x = (i + 0.5) / 8, y = 1 - (j + 0.5) / 8, k = x * y;
      const double tau = k >= 0.5 + w ? 2.0 * w * ((1 - h) * std::log(1 - h) / h + 1) / (k * dt) : -1.0;
      if (tau < 0) continue;  // the peak lies partly or wholly above the cell's top for this ray
      ++crossed;
      EXPECT_NEAR(img.pixel(i, j).a, 1 - std::exp(-tau), kTol) << i << "," << j;
    }
  }
  EXPECT_EQ(crossed, 10);
}

// MFEM's mixed mesh (hexahedra, wedges, pyramids, tetrahedra) of the box [0,2] x [0,1] x [0,1]
// with a constant scalar: every vertical ray crosses exactly 1, so no cell interface may leave
// a gap or count twice.
TEST(Reference, MixedCellTypesConform) {
  auto loaded = io::read_mesh(test::data_file("mfem/tinyzoo/Cycle000000/data.pvtu"));
  ASSERT_TRUE(loaded.ok());
  const double a = 0.5, dt = 1.0;
  const Image img = render(loaded->mesh, constant_field(loaded->mesh, 0.0), ramp_tf({1, 1, 1}, a, a),
                           looking_down(0.013, 1.987, 0.011, 0.989, 3.0, 24), dt);
  for (int j = 0; j < img.height; ++j) {
    for (int i = 0; i < img.width; ++i) ASSERT_NEAR(img.pixel(i, j).a, a, kTol) << i << "," << j;
  }
}

TEST(Reference, BadOptionsAreErrors) {
  const Mesh m = box_mesh({1, 1, 1}, {0, 0, 0}, {1, 1, 1}, BoxCells::hexahedra);
  auto scene = ReferenceScene::build(m.view(), constant_field(m, 0.0));
  ASSERT_TRUE(scene.ok());
  ReferenceOptions options;
  EXPECT_FALSE(scene->render(ramp_tf({1, 1, 1}, 0.5, 0.5), Camera{}, options).ok());  // dt = 0
  options.dt = 1;
  Camera bad;
  bad.up = {0, 0, 1};  // parallel to the view
  EXPECT_NE(scene->render(ramp_tf({1, 1, 1}, 0.5, 0.5), bad, options).status().message.find("parallel"), std::string::npos);
  ScalarField wrong;
  wrong.values = {1.0};
  EXPECT_FALSE(ReferenceScene::build(m.view(), wrong).ok());
}

}  // namespace
}  // namespace pbvr::core
