// Merging coincident nodes: exact merges, tolerance, field averaging and discrepancy, and the
// MFEM outputs (no node shared between elements) becoming a conforming mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "core/geometry/geometry.h"
#include "core/io/readers.h"
#include "core/mesh/merge.h"
#include "core/mesh/validate.h"
#include "tests/core/test_util.h"

namespace pbvr::core {
namespace {

// Two unit hexes side by side, each with its own 8 nodes (4 pairs coincide on x = 1).
Mesh unshared_hexes(double gap) {
  Mesh m;
  std::vector<double> xyz;
  for (int c = 0; c < 2; ++c) {
    const double x0 = c == 0 ? 0.0 : 1.0 + gap;
    const double corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (const auto& p : corner) xyz.insert(xyz.end(), {x0 + p[0], p[1], p[2]});
  }
  m.points = DataArray::from(xyz, 3);
  m.add_cell(CellType::hexahedron, std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
  m.add_cell(CellType::hexahedron, std::vector<std::int64_t>{8, 9, 10, 11, 12, 13, 14, 15});
  std::vector<double> t(16);
  for (int i = 0; i < 16; ++i) t[i] = xyz[3 * i];  // T = x: continuous
  m.fields.push_back({"T", Association::node, DataArray::from(t)});
  std::vector<double> owner(16);
  for (int i = 0; i < 16; ++i) owner[i] = i < 8 ? 0.0 : 1.0;  // discontinuous across the face
  m.fields.push_back({"owner", Association::node, DataArray::from(owner)});
  m.fields.push_back({"id", Association::cell, DataArray::from(std::vector<std::int32_t>{10, 20})});
  return m;
}

TEST(Merge, CoincidentNodesBecomeShared) {
  const Mesh m = unshared_hexes(0.0);
  auto merged = merge_coincident_nodes(m.view(), 1e-9);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(merged->merged_nodes, 4);
  const Mesh& out = merged->mesh;
  EXPECT_EQ(out.node_count(), 12);
  // Second cell's x = 1 face (its nodes 0, 3, 4, 7) now uses the first cell's x = 1 nodes.
  const std::vector<std::int64_t> second(out.connectivity.begin() + 8, out.connectivity.end());
  EXPECT_EQ(second, (std::vector<std::int64_t>{1, 8, 9, 2, 5, 10, 11, 6}));
  // Node volumes now see both cells at the shared face.
  const auto measures = cell_measures(out.view());
  EXPECT_DOUBLE_EQ(node_measures(out.view(), measures).claim[1], 2.0);
  ASSERT_EQ(merged->discrepancies.size(), 1u);
  EXPECT_EQ(merged->discrepancies[0].name, "owner");
  EXPECT_DOUBLE_EQ(merged->discrepancies[0].max_abs, 0.5);
  EXPECT_DOUBLE_EQ(out.find_field("owner")->data.get(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(out.find_field("T")->data.get(8, 0), 2.0);
  const Field* id = out.find_field("id");
  EXPECT_EQ(id->data.type, ScalarType::int32);
  EXPECT_EQ(id->data.get(1, 0), 20);
}

TEST(Merge, ToleranceDecides) {
  const Mesh m = unshared_hexes(1e-7);
  EXPECT_EQ(merge_coincident_nodes(m.view(), 1e-8)->merged_nodes, 0);
  EXPECT_EQ(merge_coincident_nodes(m.view(), 2e-7)->merged_nodes, 4);
  EXPECT_EQ(merge_coincident_nodes(m.view(), 0.0)->merged_nodes, 0);
  EXPECT_FALSE(merge_coincident_nodes(m.view(), -1.0).ok());
  EXPECT_FALSE(merge_coincident_nodes(m.view(), NAN).ok());
}

// The map equals that of a brute-force greedy merge (each node in order joins the first earlier
// representative within tolerance, else becomes one) on points made to test the grid: pairs just
// inside and just outside the tolerance, along every axis and diagonally, chains of nodes each
// within tolerance of the next (so which one represents matters), and exact copies, scattered
// over cells of the grid and their borders. Both the grid that fits 21 bits per axis (the default
// tolerance) and one that does not (a tolerance of 1e-9 of the box) are checked.
TEST(Merge, MatchesABruteForceGreedyMerge) {
  for (const double relative : {1e-6, 1e-9}) {
    std::vector<double> xyz;
    std::uint64_t state = 12345;
    const auto uniform = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(state >> 11) / 9007199254740992.0;
    };
    const double tol = relative * std::sqrt(3.0);  // the box is [0, 1]^3: the diagonal is sqrt 3
    for (int c = 0; c < 400; ++c) {
      const glm::dvec3 p(uniform(), uniform(), uniform());
      xyz.insert(xyz.end(), {p.x, p.y, p.z});
      const glm::dvec3 dir = glm::normalize(glm::dvec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5));
      const double step = (c % 4 == 0 ? 1.1 : c % 4 == 1 ? 0.9 : c % 4 == 2 ? 0.0 : 0.6) * tol;
      for (int k = 1; k <= (c % 5) + 1; ++k) {  // a chain (or copies) from p
        const glm::dvec3 q = p + dir * (step * k);
        xyz.insert(xyz.end(), {q.x, q.y, q.z});
      }
    }
    xyz.insert(xyz.end(), {0, 0, 0, 1, 1, 1});  // the box's corners
    Mesh m;
    m.points = DataArray::from(xyz, 3);
    const MeshView v = m.view();
    const NodeMap map = find_coincident_nodes(v, tol);
    std::vector<std::int64_t> expected(v.node_count);
    std::vector<std::int64_t> reps;  // node index of each representative
    for (std::int64_t i = 0; i < v.node_count; ++i) {
      std::int64_t found = -1;
      for (std::size_t r = 0; r < reps.size() && found < 0; ++r) {
        if (glm::length(v.point(reps[r]) - v.point(i)) <= tol) found = static_cast<std::int64_t>(r);
      }
      if (found < 0) {
        found = static_cast<std::int64_t>(reps.size());
        reps.push_back(i);
      }
      expected[i] = found;
    }
    EXPECT_EQ(map.new_id, expected) << "tolerance " << relative << " of the diagonal";
    EXPECT_EQ(map.unique_count, static_cast<std::int64_t>(reps.size()));
    EXPECT_LT(map.unique_count, v.node_count);  // some merged
    EXPECT_GT(map.unique_count, 400);           // not all
  }
}

// merge_if_coincident: nothing when no node coincides; else what merge_coincident_nodes gives,
// with the map that sends the second cell's x = 1 face to the first cell's nodes.
TEST(Merge, OnlyWhenNeeded) {
  const Mesh apart = unshared_hexes(1e-7);
  auto none = merge_if_coincident(apart.view(), 1e-8);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  const Mesh touching = unshared_hexes(0.0);
  auto some = merge_if_coincident(touching.view(), 1e-9);
  ASSERT_TRUE(some.ok() && some->has_value());
  const MergeResult& merged = **some;
  EXPECT_EQ(merged.mesh.connectivity, merge_coincident_nodes(touching.view(), 1e-9)->mesh.connectivity);
  EXPECT_EQ(merged.map.unique_count, 12);
  EXPECT_EQ(merged.map.new_id[8], 1);
  EXPECT_FALSE(merge_if_coincident(touching.view(), -1.0).ok());
}

TEST(Merge, MfemOutputBecomesConforming) {
  auto loaded = io::read_mesh(test::data_file("mfem/tinyzoo/Cycle000010/data.pvtu"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message;
  const MeshView before = loaded->mesh.view();
  auto merged = merge_coincident_nodes(before, default_merge_tolerance(before));
  ASSERT_TRUE(merged.ok());
  const MeshView after = merged->mesh.view();
  EXPECT_LT(after.node_count, before.node_count / 5);
  // Nothing left to merge, nothing collapsed, the volume unchanged.
  EXPECT_EQ(find_coincident_nodes(after, default_merge_tolerance(after)).unique_count, after.node_count);
  auto report = validate(after);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->zero_measure_cells.count, 0);
  EXPECT_EQ(report->unused_nodes.count, 0);
  EXPECT_NEAR(report->volume, 2.0, 1e-12);
  // The H1 temperature is continuous: its copies agree to round-off.
  for (const auto& d : merged->discrepancies) EXPECT_LT(d.max_abs, 1e-12) << d.name;
  // Conforming: faces seen once are exactly the boundary of [0,2] x [0,1] x [0,1], area 10, and
  // no face is shared by more than two cells.
  struct FaceUse {
    int count = 0;
    double area = 0;
  };
  std::map<std::vector<std::int64_t>, FaceUse> faces;
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < after.cell_count; ++e) {
    after.cell_nodes(e, ids);
    for (const Face& f : cell_faces(after.cell_type(e))) {
      std::vector<std::int64_t> key;
      std::vector<glm::dvec3> p;
      for (int k = 0; k < f.count; ++k) {
        key.push_back(ids[f.nodes[k]]);
        p.push_back(after.point(ids[f.nodes[k]]));
      }
      std::sort(key.begin(), key.end());
      FaceUse& use = faces[key];
      ++use.count;
      use.area = area(f.count == 3 ? CellType::triangle : CellType::quad, p);
    }
  }
  double boundary = 0;
  for (const auto& [key, use] : faces) {
    ASSERT_LE(use.count, 2);
    if (use.count == 1) boundary += use.area;
  }
  EXPECT_NEAR(boundary, 10.0, 1e-12);
}

TEST(Merge, DeterministicNumbering) {
  const Mesh m = unshared_hexes(0.0);
  const auto a = find_coincident_nodes(m.view(), 1e-9), b = find_coincident_nodes(m.view(), 1e-9);
  EXPECT_EQ(a.new_id, b.new_id);
  for (std::int64_t i = 0; i < 8; ++i) EXPECT_EQ(a.new_id[i], i);  // first occurrences keep their order
}

}  // namespace
}  // namespace pbvr::core
