// Process 1's per-mesh data (docs/method.md §3; patent claim 6): everything the device needs to draw
// one particle per node, computed once per mesh and density and never again on a TF change.
//
// Each node i gets
//   - its scalar S_i and the measure its density comes from: for nodes of solid cells
//     V_i = sum of |V_E| (density claim, exactly claim 6) or sum of |V_E| / k_E (density dual);
//     for nodes of surface cells only, the same sums of areas (the slab of docs/method.md §5); for
//     nodes of line cells only, of lengths (the rod);
//   - its shares of its cells (the corners it owns), with the probabilities V_E / k_E / V_i^dual
//     the device picks one by when it places the node's particle for a repetition.
// A node whose cells have mixed dimensions lives in those of the highest dimension. Nodes in no
// (non-degenerate) cell, and nodes with a non-finite scalar, get no particle.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec4.hpp>

#include "core/geometry/geometry.h"
#include "core/mesh/mesh.h"
#include "core/particles/gpu_records.h"
#include "core/status.h"

namespace pbvr::core {

struct NodeParticles {
  std::vector<gpu::NodeRecord> nodes;
  std::vector<gpu::CornerRecord> corners;
  std::vector<gpu::CellRecord> cells;
  std::vector<std::uint32_t> connectivity;
  std::vector<glm::vec4> gradients;  // unit scalar gradient per node, when asked for (shading)
  std::vector<std::uint8_t> topology_dimension;  // per node, before its scalar is looked at
  // Per node, the key of its particle's random stream: its index, or in a part of a distributed
  // mesh its global id (set_part_ownership), so each rank draws the particle one rank would.
  std::vector<std::uint32_t> keys;
  // Every node once, in the order the splat pass visits them: along a Morton curve of their
  // positions (core::morton_order), so a SIMD group and the groups after it draw particles near
  // each other on screen and the sample buffers they hit stay in cache. The order changes no image:
  // each particle is a function of its node's key, and the depth test of the order they land in.
  std::vector<std::uint32_t> order;
  std::int64_t without_particle = 0;  // includes the nodes another rank draws (not_owned)
  std::int64_t nonfinite_scalar = 0;
  std::int64_t not_owned = 0;
};

// Walker/Vose alias table over `weights` into the entries' probability and alias fields.
void build_alias_table(std::span<const double> weights, std::span<gpu::CornerRecord> entries);

Result<NodeParticles> build_node_particles(const MeshView& mesh, const ScalarField& scalar, NodeVolume density,
                                           bool gradients);

// A new time step's scalar on the same mesh: O(nodes), no pass over the cells (the in-situ path
// when only fields change). Gradients, if any, are not updated.
Status set_node_scalars(NodeParticles& particles, const ScalarField& scalar);

// Frees what only the upload to a renderer needs (corners, cells, connectivity, keys, order,
// gradients): a kept copy for later steps needs the node records and topology dimensions alone
// (set_node_scalars). Saves 64 bytes per tetrahedron, 128 per hexahedron.
void release_upload_only(NodeParticles& particles);

// Makes the particles those of one part of a distributed mesh (core/mesh/partition.h): nodes the part
// does not own get no particle (their owner draws them, with the same V_i), and every node's key
// becomes its global id. Global ids must fit the 32-bit key.
Status set_part_ownership(NodeParticles& particles, std::span<const std::int64_t> global_nodes,
                          std::span<const std::uint8_t> owned);

}  // namespace pbvr::core
