// Splitting one mesh among the ranks of a distributed render, so that N ranks render
// exactly the image one rank renders.
//
// Cells are cut spatially: sorted along a Morton curve of their centroids and cut into N runs of
// (nearly) equal count, so parts are compact but not convex. Each node has one owner, the part of
// the lowest-numbered cell that uses it; only the owner draws its node particle. A part holds its
// own cells plus a ghost layer, every other cell that uses one of its owned nodes, marked
// DUPLICATECELL in ghost_cells. With every cell of an owned node present, and cells and nodes kept
// in ascending global order, a rank computes an owned node's V_i, corner list and alias table
// with the same operations in the same order as one rank does on the whole mesh: the same floats.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/status.h"

namespace pbvr::core {

// Part (0 .. parts-1) of every cell: Morton order of the centroids (ties by cell id), cut into
// runs of floor or ceil(cells / parts).
Result<std::vector<std::int32_t>> spatial_partition(const MeshView& mesh, int parts);

// Per node: the part of the lowest-numbered cell that uses it; -1 for nodes in no cell.
std::vector<std::int32_t> node_owners(const MeshView& mesh, std::span<const std::int32_t> cell_part);

struct MeshPart {
  Mesh mesh;  // geometry only (no fields), ghost_cells set: 1 for ghost cells, 0 for own cells
  std::vector<std::int64_t> global_nodes;  // local node -> mesh node, ascending
  std::vector<std::int64_t> global_cells;  // local cell -> mesh cell, ascending
  std::vector<std::uint8_t> owned_nodes;   // per local node: 1 when this part draws it
};

// Part `part` of the mesh: its cells, the ghost layer of its owned nodes, the nodes they use.
Result<MeshPart> extract_part(const MeshView& mesh, std::span<const std::int32_t> cell_part, int part);

// A field selected on the whole mesh, restricted to a part (node or cell values by the part's
// global ids); min, max and the NaN count stay the whole mesh's, so the TF fits as on one rank.
ScalarField restrict_scalar(const ScalarField& scalar, const MeshPart& part);

// The whole mesh's fields restricted to the part, added to part.mesh (node or cell tuples by the
// part's global ids), for a part that goes through the in-situ adaptor as a solver's piece does.
void restrict_fields(const Mesh& whole, MeshPart& part);

}  // namespace pbvr::core
