// Process 2's per-mesh data (docs/method.md §4; patent claims 4, 5): the cells with their volumes and
// the bounds uniform sampling needs, and the nodes' positions and scalars. The expected counts
// depend on the TF and are computed on the device (the count pass) at every TF change.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/mesh/mesh.h"
#include "core/particles/gpu_records.h"
#include "core/status.h"

namespace pbvr::core {

struct CellParticles {
  std::vector<gpu::NodeRecord> nodes;  // x, y, z and scalar (the node fields of the record)
  std::vector<gpu::CellParticleRecord> cells;
  std::vector<std::uint32_t> connectivity;
  bool cell_field = false;             // the scalar is per cell
  std::int64_t unusable_cells = 0;     // zero-volume, non-finite scalar, or not a solid
  std::vector<std::uint8_t> solid;     // per cell: a non-degenerate 3-D cell, not a ghost
  // Per cell, the key of its random streams: its index, or its global id in a part of a
  // distributed mesh (set_part_keys), so each rank draws the particles one rank would.
  std::vector<std::uint32_t> keys;
  std::int64_t ghost_cells = 0;        // another rank's cells (DUPLICATECELL): no particles here
};

Result<CellParticles> build_cell_particles(const MeshView& mesh, const ScalarField& scalar);

// Keys the cells of a part of a distributed mesh (core/mesh/partition.h) by their global ids, which
// must fit the 32-bit key.
Status set_part_keys(CellParticles& particles, std::span<const std::int64_t> global_cells);

// A new time step's scalar on the same mesh: no geometry recomputed.
Status set_cell_scalars(CellParticles& particles, const ScalarField& scalar);

// The count pass's table for a TF table (entries' alpha, evenly spaced over [lo, hi]), laid out as
// shaders/shared/method_body.h describes: the sparse table of the nodes' sigma = -ln(1 - alpha) /
// dt (any range's maximum from two reads), and the prefix sums in 64-bit fixed point of each
// segment's moments in its local coordinate w in [0, 1] (integral of sigma, of sigma w, of
// sigma w^2 over s; double, 8-point Gauss: sigma is smooth where alpha is linear), so that any
// run of whole segments is two reads: O(1) per cell whatever the number of segments its scalar
// range spans. The scale keeps every sum the pass
// forms below 2^63; its quantum is 2e-12 of the total for 1024 entries.
std::vector<glm::vec4> sigma_table(std::span<const glm::vec4> entries, double lo, double hi, double dt);

// An upper bound of |det J| / proposal density over the parametric domain of a solid (see
// shaders/shared/cell_particle_body.h, parametric_proposal): det J of the cell's map is a
// polynomial of degree <= 2 per parametric variable (for pyramids after dividing out (1 - t)^2),
// so the largest of its Bernstein coefficients bounds it (convex-hull property).
double jacobian_bound(CellType type, std::span<const glm::dvec3> p);

}  // namespace pbvr::core
