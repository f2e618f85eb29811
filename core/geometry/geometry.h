// Cell geometry: exact measures of every cell type, node volume sums (patent claim 6) and dual
// volumes (docs/method.md §3), bounds, and the mean edge length (the default dt, docs/method.md §1).
// Every function here expects a view that passed check_structure() (core/mesh/validate.h).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/mesh/cell_type.h"
#include "core/mesh/mesh.h"

namespace pbvr::core {

// Exact signed volume of a 3-D cell: positive in VTK's node order, negative when inverted.
// Quad faces are the bilinear patches of the cell's own (trilinear/collapsed) map, so hexes,
// wedges and pyramids with non-planar faces are exact too (divergence theorem, 2x2 Gauss per
// quad face, exact for the degree-(2,2) integrand).
double signed_volume(CellType type, std::span<const glm::dvec3> p);

// Area of a triangle or a (possibly non-planar, bilinear) quad, to 1e-12 relative.
double area(CellType type, std::span<const glm::dvec3> p);

// Volume (3-D, |signed volume|), area (2-D) or length (1-D): the cell's measure in its own
// dimension.
double measure(CellType type, std::span<const glm::dvec3> p);

// Longest edge of the cell (0 when all nodes coincide).
double max_edge_length(CellType type, std::span<const glm::dvec3> p);

// Node positions of one cell; returns the node count.
int gather_cell_points(const MeshView& mesh, std::int64_t cell, std::span<glm::dvec3, kMaxCellNodes> out);

// Signed volume for 3-D cells, area or length for 2-D/1-D cells, one per cell (TBB-parallel).
std::vector<double> cell_measures(const MeshView& mesh);

// Whether a cell is degenerate: its measure (volume, area or length in its own dimension) is at
// most 1e-12 of its longest edge to that power. Such cells hold no particle and no volume.
bool zero_measure(CellType type, double measure, std::span<const glm::dvec3> p);

enum class NodeVolume {
  claim,  // V_i = sum of the volumes of the cells that share node i (patent claim 6)
  dual,   // V_i = sum over those cells E of V_E / k_E, k_E = nodes of E (docs/method.md §3)
};

// What node particles know of the cells around each node. A node's dimension is the highest of
// its non-degenerate cells (3 solids, 2 surfaces, 1 lines, 0 none); its claim and dual measures
// and its cell count are over its cells of that dimension only, by absolute measure (inverted
// cells count with their true size).
struct NodeMeasures {
  std::vector<std::uint8_t> usable;     // per cell: 1 unless zero_measure()
  std::vector<std::uint8_t> dimension;  // per node
  std::vector<double> claim, dual;      // per node
  std::vector<std::uint32_t> cells;     // per node: how many cells the sums are over

  const std::vector<double>& volumes(NodeVolume kind) const { return kind == NodeVolume::claim ? claim : dual; }
};

// From the cells' measures (as from cell_measures()).
NodeMeasures node_measures(const MeshView& mesh, std::span<const double> measures);

struct Bounds {
  glm::dvec3 lo{0.0}, hi{0.0};
  bool empty = true;

  void extend(const glm::dvec3& p);
  glm::dvec3 center() const { return (lo + hi) * 0.5; }
  double diagonal() const;
};

// Bounds of all nodes.
Bounds bounds(const MeshView& mesh);

// Mean length of the cells' edges, each cell counting its own edges (an edge shared by k cells
// counts k times, which weights it by how much volume it bounds); ghost cells (another rank's)
// are left out. The sum is exact (EdgeLengthSum), so the mean does not depend on the order of the
// cells nor on how they are split over ranks: N ranks get the dt one rank gets, bit for bit.
double mean_edge_length(const MeshView& mesh);

// The pieces of that mean, for a mesh split over ranks: the longest edge's binary exponent e
// (every edge is shorter than 2^e; INT_MIN without edges), reduced by max over the ranks; then each edge's length in
// units of 2^(e-53), rounded, summed exactly (integers), reduced by sum; then the mean.
int longest_edge_exponent(const MeshView& mesh);
struct EdgeLengthSum {
  // The sum of the units in 32-bit limbs, least significant first, each held in 64 bits, so that
  // the limbs of up to 2^32 parts add without overflow (an MPI sum reduces them).
  std::array<std::uint64_t, 4> limbs{};
  std::uint64_t edges = 0;
};
EdgeLengthSum edge_length_sum(const MeshView& mesh, int exponent);
double mean_edge_length(const EdgeLengthSum& sum, int exponent);

// The indices 0..count-1 sorted along a Morton (Z-order) curve of point(i), quantised to 2^10
// cells per axis of `box`; ties keep index order. Points near each other come near each other in
// the order, in every direction, so a pass that walks it draws neighbours on screen one after
// another whatever the view.
std::vector<std::uint32_t> morton_order(std::int64_t count, const Bounds& box,
                                        const std::function<glm::dvec3(std::int64_t)>& point);

}  // namespace pbvr::core
