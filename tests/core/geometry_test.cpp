// Cell measures against hand-computed values (unit, rotated, warped and inverted cells of every
// type), against an independent quadrature of the Jacobian, and node-volume invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/geometry.h"
#include "core/mesh/generate.h"
#include "core/mesh/partition.h"
#include "core/io/readers.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

using glm::dvec3;
using Points = std::vector<dvec3>;

// A rigid motion: rotation by 0.7 rad about (1, 2, 3), then a translation.
Points moved(const Points& p) {
  const glm::dmat4 m = glm::rotate(glm::translate(glm::dmat4(1.0), dvec3(3.0, -2.0, 5.0)), 0.7, glm::normalize(dvec3(1, 2, 3)));
  Points out;
  for (const auto& q : p) out.push_back(dvec3(m * glm::dvec4(q, 1.0)));
  return out;
}

const Points kUnitTet = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const Points kUnitHex = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
// VTK's wedge: the base (0,1,2) has its right-hand normal pointing away from (3,4,5).
const Points kUnitWedge = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}};
const Points kUnitPyramid = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};

double volume(CellType type, const Points& p) { return signed_volume(type, p); }

TEST(Geometry, TetraVolume) {
  EXPECT_NEAR(volume(CellType::tetra, kUnitTet), 1.0 / 6.0, 1e-15);
  // Edges 2, 3, 4 along the axes: 2 * 3 * 4 / 6.
  EXPECT_NEAR(volume(CellType::tetra, {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 4}}), 4.0, 1e-14);
  EXPECT_NEAR(volume(CellType::tetra, moved(kUnitTet)), 1.0 / 6.0, 1e-14);
  EXPECT_NEAR(volume(CellType::tetra, {kUnitTet[0], kUnitTet[2], kUnitTet[1], kUnitTet[3]}), -1.0 / 6.0, 1e-15);
}

TEST(Geometry, HexahedronVolume) {
  EXPECT_NEAR(volume(CellType::hexahedron, kUnitHex), 1.0, 1e-15);
  EXPECT_NEAR(volume(CellType::hexahedron, moved(kUnitHex)), 1.0, 1e-14);
  // Node 6 raised by d: z = w + d u v w, det J = 1 + d u v, so V = 1 + d / 4. Three faces are
  // non-planar.
  for (double d : {0.3, -0.5, 1.7}) {
    Points p = kUnitHex;
    p[6].z += d;
    EXPECT_NEAR(volume(CellType::hexahedron, p), 1.0 + d / 4.0, 1e-14) << "d = " << d;
    EXPECT_NEAR(volume(CellType::hexahedron, moved(p)), 1.0 + d / 4.0, 1e-13) << "d = " << d;
  }
  // Mirrored (top and bottom swapped): inverted.
  const Points flipped = {kUnitHex[4], kUnitHex[5], kUnitHex[6], kUnitHex[7], kUnitHex[0], kUnitHex[1], kUnitHex[2], kUnitHex[3]};
  EXPECT_NEAR(volume(CellType::hexahedron, flipped), -1.0, 1e-15);
}

TEST(Geometry, WedgeVolume) {
  EXPECT_NEAR(volume(CellType::wedge, kUnitWedge), 0.5, 1e-15);
  EXPECT_NEAR(volume(CellType::wedge, moved(kUnitWedge)), 0.5, 1e-14);
  // Node 4 raised by d: with VTK's shape functions x = s, y = r, z = t + d r t, so
  // |det J| = 1 + d r and V = 1/2 + d * (integral of r over the triangle) = 1/2 + d / 6.
  for (double d : {0.4, -0.6}) {
    Points p = kUnitWedge;
    p[4].z += d;
    EXPECT_NEAR(volume(CellType::wedge, p), 0.5 + d / 6.0, 1e-14) << "d = " << d;
    EXPECT_NEAR(volume(CellType::wedge, moved(p)), 0.5 + d / 6.0, 1e-13) << "d = " << d;
  }
  const Points mirrored = {kUnitWedge[0], kUnitWedge[2], kUnitWedge[1], kUnitWedge[3], kUnitWedge[5], kUnitWedge[4]};
  EXPECT_NEAR(volume(CellType::wedge, mirrored), -0.5, 1e-15);
}

TEST(Geometry, PyramidVolume) {
  EXPECT_NEAR(volume(CellType::pyramid, kUnitPyramid), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(volume(CellType::pyramid, moved(kUnitPyramid)), 1.0 / 3.0, 1e-14);
  // Apex anywhere above a planar base: base area * height / 3.
  Points skew = kUnitPyramid;
  skew[4] = {3.0, -2.0, 2.5};
  EXPECT_NEAR(volume(CellType::pyramid, skew), 2.5 / 3.0, 1e-14);
  // Base corner 2 raised by h: base B(u,v) = (u, v, h u v), V = (1/3) |integral (B - a) . (B_u x B_v)|
  // = (1 - h/4) / 3.
  for (double h : {0.5, -0.8}) {
    Points p = kUnitPyramid;
    p[2].z += h;
    EXPECT_NEAR(volume(CellType::pyramid, p), (1.0 - h / 4.0) / 3.0, 1e-14) << "h = " << h;
    EXPECT_NEAR(volume(CellType::pyramid, moved(p)), (1.0 - h / 4.0) / 3.0, 1e-13) << "h = " << h;
  }
  const Points upside_down = {kUnitPyramid[0], kUnitPyramid[3], kUnitPyramid[2], kUnitPyramid[1], kUnitPyramid[4]};
  EXPECT_NEAR(volume(CellType::pyramid, upside_down), -1.0 / 3.0, 1e-15);
}

// Independent path: integrate det J of the cell's own map with 3x3x3 Gauss points (exact for
// trilinear hexes, whose det J has degree 2 per variable).
double hex_volume_by_jacobian(const Points& p) {
  const double x[3] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
  const double w[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
  double v = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) {
        const double r = x[i], s = x[j], t = x[k];
        const double n[8][3] = {{-(1 - s) * (1 - t), -(1 - r) * (1 - t), -(1 - r) * (1 - s)},
                                {(1 - s) * (1 - t), -r * (1 - t), -r * (1 - s)},
                                {s * (1 - t), r * (1 - t), -r * s},
                                {-s * (1 - t), (1 - r) * (1 - t), -(1 - r) * s},
                                {-(1 - s) * t, -(1 - r) * t, (1 - r) * (1 - s)},
                                {(1 - s) * t, -r * t, r * (1 - s)},
                                {s * t, r * t, r * s},
                                {-s * t, (1 - r) * t, (1 - r) * s}};
        dvec3 dr(0), ds(0), dt(0);
        for (int a = 0; a < 8; ++a) {
          dr += n[a][0] * p[a];
          ds += n[a][1] * p[a];
          dt += n[a][2] * p[a];
        }
        v += w[i] * w[j] * w[k] * glm::dot(dr, glm::cross(ds, dt));
      }
    }
  }
  return v;
}

TEST(Geometry, WarpedHexesAgreeWithJacobianQuadrature) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  for (int trial = 0; trial < 200; ++trial) {
    Points p = kUnitHex;
    for (auto& q : p) q += dvec3(jitter(rng), jitter(rng), jitter(rng));
    const double expected = hex_volume_by_jacobian(p);
    EXPECT_NEAR(volume(CellType::hexahedron, p), expected, 1e-13) << "trial " << trial;
  }
}

TEST(Geometry, DegenerateHexesMatchTheirCollapsedTypes) {
  // A hex with its top face collapsed to one point is a pyramid; with two edges collapsed, a wedge.
  const Points pyramid_as_hex = {kUnitPyramid[0], kUnitPyramid[1], kUnitPyramid[2], kUnitPyramid[3],
                                 kUnitPyramid[4], kUnitPyramid[4], kUnitPyramid[4], kUnitPyramid[4]};
  EXPECT_NEAR(volume(CellType::hexahedron, pyramid_as_hex), 1.0 / 3.0, 1e-15);
  Points warped = kUnitPyramid;
  warped[2].z += 0.5;
  EXPECT_NEAR(volume(CellType::hexahedron, {warped[0], warped[1], warped[2], warped[3], warped[4], warped[4], warped[4], warped[4]}),
              volume(CellType::pyramid, warped), 1e-15);
  // A tet repeated as a degenerate wedge (top triangle collapsed to the apex).
  EXPECT_NEAR(volume(CellType::wedge, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}}), 1.0 / 6.0, 1e-15);
}

TEST(Geometry, Areas) {
  EXPECT_NEAR(area(CellType::triangle, Points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), 0.5, 1e-15);
  EXPECT_NEAR(area(CellType::triangle, moved({{0, 0, 0}, {2, 0, 0}, {0, 3, 0}})), 3.0, 1e-14);
  EXPECT_NEAR(area(CellType::quad, Points{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}), 1.0, 1e-15);
  // Planar trapezoid with parallel sides 3 and 1, height 2: area 4.
  EXPECT_NEAR(area(CellType::quad, moved({{0, 0, 0}, {3, 0, 0}, {2, 2, 0}, {1, 2, 0}})), 4.0, 1e-13);
  // Saddle z = h u v over the unit square: area = integral of sqrt(1 + h^2 (u^2 + v^2)).
  // Reference by a 2000 x 2000 midpoint rule (error ~1e-8 for this smooth integrand).
  const double h = 1.5;
  double reference = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = (i + 0.5) / n, v = (j + 0.5) / n;
      reference += std::sqrt(1 + h * h * (u * u + v * v));
    }
  }
  reference /= double(n) * n;
  const Points saddle = {{0, 0, 0}, {1, 0, 0}, {1, 1, h}, {0, 1, 0}};
  EXPECT_NEAR(area(CellType::quad, saddle), reference, 1e-7);
  EXPECT_NEAR(area(CellType::quad, moved(saddle)), area(CellType::quad, saddle), 1e-12);
}

TEST(Geometry, LengthsAndMeasures) {
  EXPECT_NEAR(measure(CellType::line, Points{{1, 2, 3}, {4, 6, 3}}), 5.0, 1e-15);
  EXPECT_NEAR(measure(CellType::hexahedron, Points{kUnitHex[4], kUnitHex[5], kUnitHex[6], kUnitHex[7], kUnitHex[0], kUnitHex[1],
                                            kUnitHex[2], kUnitHex[3]}),
              1.0, 1e-15);
  EXPECT_NEAR(max_edge_length(CellType::tetra, kUnitTet), std::sqrt(2.0), 1e-15);
}

TEST(Geometry, BoundsAndMeanEdgeLength) {
  const Mesh cube = test::single_cell(CellType::hexahedron, moved(kUnitHex));
  EXPECT_NEAR(mean_edge_length(cube.view()), 1.0, 1e-14);
  const Mesh tet = test::single_cell(CellType::tetra, kUnitTet);
  EXPECT_NEAR(mean_edge_length(tet.view()), (3.0 + 3.0 * std::sqrt(2.0)) / 6.0, 1e-15);
  const Bounds b = bounds(tet.view());
  EXPECT_EQ(b.lo, dvec3(0, 0, 0));
  EXPECT_EQ(b.hi, dvec3(1, 1, 1));
  EXPECT_NEAR(b.diagonal(), std::sqrt(3.0), 1e-15);
}

// The mean edge length is an exact sum: the parts of a split mesh (their own cells; the ghost
// layer left out) add up to the whole mesh's mean, bit for bit, and so does the reversed order.
TEST(Geometry, MeanEdgeLengthDoesNotDependOnTheSplit) {
  const Mesh box = box_mesh({7, 5, 3}, dvec3(-0.3, 0.1, 0.0), dvec3(1.7, 1.3, 0.9), BoxCells::tetrahedra);
  const double whole = mean_edge_length(box.view());
  EXPECT_NEAR(whole, 0.3, 0.2);
  for (const int parts : {2, 3, 5}) {
    auto cell_part = spatial_partition(box.view(), parts);
    ASSERT_TRUE(cell_part.ok());
    std::vector<MeshPart> pieces;
    int exponent = -1000;
    for (int part = 0; part < parts; ++part) {
      auto piece = extract_part(box.view(), *cell_part, part);
      ASSERT_TRUE(piece.ok());
      exponent = std::max(exponent, longest_edge_exponent(piece->mesh.view()));
      pieces.push_back(std::move(piece).value());
    }
    EdgeLengthSum total;
    for (const MeshPart& piece : pieces) {
      const EdgeLengthSum s = edge_length_sum(piece.mesh.view(), exponent);
      for (std::size_t k = 0; k < s.limbs.size(); ++k) total.limbs[k] += s.limbs[k];
      total.edges += s.edges;
    }
    EXPECT_EQ(total.edges, static_cast<std::uint64_t>(6 * box.cell_count()));
    EXPECT_EQ(mean_edge_length(total, exponent), whole) << parts << " parts";
  }
  Mesh reversed;
  reversed.points = box.points;
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = box.cell_count() - 1; e >= 0; --e) {
    const int n = box.view().cell_nodes(e, ids);
    reversed.add_cell(box.view().cell_type(e), std::span<const std::int64_t>(ids.data(), n));
  }
  EXPECT_EQ(mean_edge_length(reversed.view()), whole);
}

// Two tets sharing the face (1, 2, 3): nodes 0 and 4 are in one cell each.
Mesh two_tets() {
  Mesh m;
  m.points = DataArray::from(std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1}, 3);
  m.add_cell(CellType::tetra, std::vector<std::int64_t>{0, 1, 2, 3});
  m.add_cell(CellType::tetra, std::vector<std::int64_t>{4, 3, 2, 1});
  return m;
}

// The Morton order of a 2 x 2 x 2 lattice is the Z curve: x fastest, then y, then z, whatever
// order the points come in; coincident points keep their index order; a box of no extent puts
// every point in one cell.
TEST(Geometry, MortonOrder) {
  std::vector<glm::dvec3> points;
  for (int z : {1, 0}) {
    for (int y : {1, 0}) {
      for (int x : {1, 0}) points.emplace_back(x, y, z);
    }
  }
  points.emplace_back(0, 0, 0);  // index 8, coincident with index 7
  core::Bounds box;
  for (const auto& p : points) box.extend(p);
  const auto order = core::morton_order(static_cast<std::int64_t>(points.size()), box, [&](std::int64_t i) { return points[i]; });
  const std::vector<std::uint32_t> expected = {7, 8, 6, 5, 4, 3, 2, 1, 0};
  EXPECT_EQ(order, expected);
  core::Bounds point;
  point.extend(glm::dvec3(1.0));
  const auto flat = core::morton_order(3, point, [](std::int64_t) { return glm::dvec3(1.0); });
  EXPECT_EQ(flat, (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(Geometry, NodeVolumesClaimAndDual) {
  const Mesh m = two_tets();
  const MeshView v = m.view();
  const std::vector<double> measures = cell_measures(v);
  const double v0 = 1.0 / 6.0, v1 = std::abs(measures[1]);
  ASSERT_NEAR(v1, 1.0 / 3.0, 1e-15);  // |det[(-1,-1,0), (-1,0,-1), (0,-1,-1)]| / 6 = 2/6
  const NodeMeasures around = node_measures(v, measures);
  const auto& claim = around.volumes(NodeVolume::claim);
  const auto& dual = around.volumes(NodeVolume::dual);
  EXPECT_NEAR(claim[0], v0, 1e-15);
  EXPECT_NEAR(claim[1], v0 + v1, 1e-15);
  EXPECT_NEAR(claim[4], v1, 1e-15);
  EXPECT_NEAR(dual[0], v0 / 4, 1e-15);
  EXPECT_NEAR(dual[2], (v0 + v1) / 4, 1e-15);
  EXPECT_NEAR(dual[4], v1 / 4, 1e-15);
  EXPECT_EQ(around.cells, (std::vector<std::uint32_t>{1, 2, 2, 2, 1}));
  EXPECT_EQ(around.dimension, (std::vector<std::uint8_t>{3, 3, 3, 3, 3}));
}

// Invariants on a real mixed mesh: sum of claim V_i = sum of k_E |V_E|; sum of dual V_i =
// mesh volume.
TEST(Geometry, NodeVolumeSumsOnMixedMesh) {
  auto loaded = io::read_mesh(test::data_file("mfem/fichera16/Cycle000000/data.pvtu"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message;
  const MeshView v = loaded->mesh.view();
  const auto measures = cell_measures(v);
  double volume_sum = 0, weighted = 0;
  for (std::int64_t e = 0; e < v.cell_count; ++e) {
    volume_sum += std::abs(measures[e]);
    weighted += nodes_per_cell(v.cell_type(e)) * std::abs(measures[e]);
  }
  const NodeMeasures around = node_measures(v, measures);
  double claim_sum = 0, dual_sum = 0;
  for (double x : around.claim) claim_sum += x;
  for (double x : around.dual) dual_sum += x;
  // Summation round-off over ~1e4 cells and ~5e4 nodes: ~1e5 * 1e-16 * 7.
  EXPECT_NEAR(volume_sum, 7.0, 1e-10);  // Fichera corner: the cube [-1,1]^3 minus one octant
  EXPECT_NEAR(dual_sum, volume_sum, 1e-10);
  EXPECT_NEAR(claim_sum, weighted, 1e-9);
}

// A node's measures come from its cells of its highest dimension only: nodes 0 and 1 lie on the
// quad and on a line, so they are surface nodes (the line does not count for them); node 4 lies
// on a line only; the zero-length line 4-5 is degenerate and counts for nobody.
TEST(Geometry, SurfaceAndLineNodeMeasures) {
  Mesh m;
  m.points = DataArray::from(std::vector<double>{0, 0, 0, 2, 0, 0, 2, 3, 0, 0, 3, 0, 5, 0, 0, 5, 0, 0}, 3);
  m.add_cell(CellType::quad, std::vector<std::int64_t>{0, 1, 2, 3});
  m.add_cell(CellType::line, std::vector<std::int64_t>{0, 1});
  m.add_cell(CellType::line, std::vector<std::int64_t>{1, 4});
  m.add_cell(CellType::line, std::vector<std::int64_t>{4, 5});
  const auto measures = cell_measures(m.view());
  EXPECT_NEAR(measures[0], 6.0, 1e-14);
  EXPECT_NEAR(measures[1], 2.0, 1e-15);
  const NodeMeasures around = node_measures(m.view(), measures);
  EXPECT_EQ(around.usable, (std::vector<std::uint8_t>{1, 1, 1, 0}));
  EXPECT_EQ(around.dimension, (std::vector<std::uint8_t>{2, 2, 2, 2, 1, 0}));
  EXPECT_NEAR(around.dual[0], 1.5, 1e-14);  // a quarter of the quad
  EXPECT_NEAR(around.claim[1], 6.0, 1e-14);
  EXPECT_NEAR(around.dual[4], 1.5, 1e-15);  // half of the 3-long line 1-4
  EXPECT_EQ(around.cells[4], 1u);
  EXPECT_EQ(around.dual[5], 0.0);
  EXPECT_EQ(around.cells[5], 0u);
}

// Degenerate by measure against the longest edge: a tetrahedron flattened to 1e-13 of its size
// is, one flattened to 1e-9 is not.
TEST(Geometry, ZeroMeasureIsRelativeToTheCellSize) {
  for (const double scale : {1e-3, 1.0, 1e3}) {
    const auto tet = [&](double h) {
      return std::vector<glm::dvec3>{{0, 0, 0}, {scale, 0, 0}, {0, scale, 0}, {0, 0, h * scale}};
    };
    for (const auto& [h, expected] : {std::pair{1e-13, true}, std::pair{1e-9, false}}) {
      const auto p = tet(h);
      EXPECT_EQ(zero_measure(CellType::tetra, signed_volume(CellType::tetra, p), p), expected) << scale << " " << h;
    }
  }
}

}  // namespace
}  // namespace pbvr::core
