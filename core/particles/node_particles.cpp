#include "core/particles/node_particles.h"

#include <cmath>
#include <limits>
#include <numeric>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/geometry/cell_map.h"

namespace pbvr::core {

namespace {

// Scalar gradient of a cell at its parametric centre: J^-T dS/d(r,s,t) for solids.
glm::dvec3 cell_gradient(CellType type, std::span<const glm::dvec3> p, std::span<const double> s) {
  const glm::dvec3 pc = parametric_center(type);
  std::array<glm::dvec3, kMaxCellNodes> dn{};
  shape_derivatives(type, pc, dn);
  glm::dvec3 ds(0.0);
  for (int k = 0; k < nodes_per_cell(type); ++k) ds += dn[k] * s[k];
  const glm::dmat3 j = jacobian(type, p, pc);
  if (!(std::abs(glm::determinant(j)) > 0.0)) return glm::dvec3(0.0);
  return glm::inverse(glm::transpose(j)) * ds;
}

}  // namespace

void build_alias_table(std::span<const double> weights, std::span<gpu::CornerRecord> entries) {
  const std::size_t m = weights.size();
  if (m == 0) return;
  double total = 0.0;
  for (double w : weights) total += w;
  // Vose's method: scaled weights, split into those below and above the mean.
  std::vector<double> scaled(m);
  std::vector<std::uint32_t> small, large;
  for (std::size_t j = 0; j < m; ++j) {
    scaled[j] = total > 0.0 ? weights[j] * static_cast<double>(m) / total : 1.0;
    (scaled[j] < 1.0 ? small : large).push_back(static_cast<std::uint32_t>(j));
  }
  while (!small.empty() && !large.empty()) {
    const std::uint32_t s = small.back(), l = large.back();
    small.pop_back();
    entries[s].probability = static_cast<float>(scaled[s]);
    entries[s].alias_cell_corner = entries[l].cell_corner;
    scaled[l] -= 1.0 - scaled[s];
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What remains has probability 1 (up to round-off).
  for (std::uint32_t j : large) entries[j] = {entries[j].cell_corner, 1.0f, entries[j].cell_corner};
  for (std::uint32_t j : small) entries[j] = {entries[j].cell_corner, 1.0f, entries[j].cell_corner};
}

Status set_node_scalars(NodeParticles& particles, const ScalarField& scalar) {
  if (scalar.association != Association::node) {
    return error(Code::invalid_argument, "node particles need a node field; the selected field is a cell field (use the cell mode)");
  }
  if (scalar.values.size() != particles.nodes.size()) {
    return error(Code::invalid_argument, cat("scalar has ", scalar.values.size(), " values, the mesh has ", particles.nodes.size(), " nodes"));
  }
  particles.nonfinite_scalar = 0;
  particles.without_particle = 0;
  for (std::size_t i = 0; i < particles.nodes.size(); ++i) {
    gpu::NodeRecord& r = particles.nodes[i];
    const double s = scalar.values[i];
    const bool finite = std::isfinite(s);
    r.scalar = finite ? static_cast<float>(s) : 0.0f;
    r.dimension = finite ? particles.topology_dimension[i] : 0u;  // 0 also for nodes another rank draws
    if (!finite) ++particles.nonfinite_scalar;
    if (r.dimension == 0) ++particles.without_particle;
  }
  return Status::success();
}

void release_upload_only(NodeParticles& particles) {
  particles.corners = {};
  particles.cells = {};
  particles.connectivity = {};
  particles.keys = {};
  particles.order = {};
  particles.gradients = {};
}

Status set_part_ownership(NodeParticles& particles, std::span<const std::int64_t> global_nodes,
                          std::span<const std::uint8_t> owned) {
  if (global_nodes.size() != particles.nodes.size() || owned.size() != particles.nodes.size()) {
    return error(Code::invalid_argument, cat("part has ", global_nodes.size(), " global ids and ", owned.size(),
                                             " owner flags for ", particles.nodes.size(), " nodes"));
  }
  particles.not_owned = 0;
  for (std::size_t i = 0; i < particles.nodes.size(); ++i) {
    if (global_nodes[i] < 0 || global_nodes[i] > std::int64_t{0xFFFFFFFF}) {
      return error(Code::unsupported, DataLoc{.node = static_cast<std::int64_t>(i)},
                   cat("global node id ", global_nodes[i], " does not fit the 32-bit random key"));
    }
    particles.keys[i] = static_cast<std::uint32_t>(global_nodes[i]);
    if (owned[i]) continue;
    ++particles.not_owned;
    if (particles.nodes[i].dimension != 0) ++particles.without_particle;
    particles.topology_dimension[i] = 0;
    particles.nodes[i].dimension = 0;
  }
  return Status::success();
}

Result<NodeParticles> build_node_particles(const MeshView& mesh, const ScalarField& scalar, NodeVolume density,
                                           bool gradients) {
  if (scalar.association != Association::node) {
    return error(Code::invalid_argument, "node particles need a node field; the selected field is a cell field (use the cell mode)");
  }
  if (static_cast<std::int64_t>(scalar.values.size()) != mesh.node_count) {
    return error(Code::invalid_argument, cat("scalar has ", scalar.values.size(), " values, the mesh has ", mesh.node_count, " nodes"));
  }
  if (mesh.node_count >= (std::int64_t{1} << 32) || mesh.cell_count >= (std::int64_t{1} << 29)) {
    return error(Code::unsupported, cat("mesh of ", mesh.node_count, " nodes and ", mesh.cell_count,
                                        " cells exceeds the device indices (2^32 nodes, 2^29 cells)"));
  }
  NodeParticles out;
  const std::vector<double> measures = cell_measures(mesh);
  const NodeMeasures around = node_measures(mesh, measures);
  const std::vector<std::uint8_t>& usable = around.usable;
  std::array<std::int64_t, kMaxCellNodes> ids{};
  std::array<glm::dvec3, kMaxCellNodes> p{};
  out.nodes.resize(mesh.node_count);
  out.topology_dimension.resize(mesh.node_count);
  out.keys.resize(mesh.node_count);
  std::iota(out.keys.begin(), out.keys.end(), 0u);
  const std::vector<double>& volumes = around.volumes(density);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, mesh.node_count, 4096), [&](const auto& range) {
    for (std::int64_t i = range.begin(); i != range.end(); ++i) {
      const glm::dvec3 x = mesh.point(i);
      gpu::NodeRecord& r = out.nodes[i];
      r.x = static_cast<float>(x.x);
      r.y = static_cast<float>(x.y);
      r.z = static_cast<float>(x.z);
      out.topology_dimension[i] = around.cells[i] > 0 && volumes[i] > 0.0 ? around.dimension[i] : 0u;
      r.dimension = out.topology_dimension[i];
      r.measure = static_cast<float>(volumes[i]);
      r.corner_count = r.dimension > 0 ? around.cells[i] : 0u;
    }
  });
  std::uint32_t offset = 0;
  for (gpu::NodeRecord& r : out.nodes) {
    r.corner_begin = offset;
    offset += r.corner_count;
  }
  // Each node's shares of its cells with weights V_E / k_E, then its alias table.
  out.corners.resize(offset);
  std::vector<double> weights(offset, 0.0);
  std::vector<std::uint32_t> fill(mesh.node_count, 0);
  PackedCells packed = pack_cells(mesh);
  out.connectivity = std::move(packed.connectivity);
  out.cells.resize(mesh.cell_count);
  // The shares in cell order within each node (the alias tables, hence the images, depend on it).
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const CellType type = mesh.cell_type(e);
    const int n = nodes_per_cell(type);
    out.cells[e] = {static_cast<std::uint32_t>(vtk_id(type)), packed.first[e]};
    if (!usable[e]) continue;
    for (int k = 0; k < n; ++k) {
      const std::uint32_t i = out.connectivity[packed.first[e] + k];
      const gpu::NodeRecord& r = out.nodes[i];
      if (r.dimension != static_cast<std::uint32_t>(dimension(type))) continue;
      const std::uint32_t slot = r.corner_begin + fill[i]++;
      out.corners[slot].cell_corner = static_cast<std::uint32_t>(e) << 3 | static_cast<std::uint32_t>(k);
      weights[slot] = std::abs(measures[e]) / n;
    }
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.nodes.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const gpu::NodeRecord& r = out.nodes[i];
      build_alias_table(std::span(weights).subspan(r.corner_begin, r.corner_count),
                        std::span(out.corners).subspan(r.corner_begin, r.corner_count));
    }
  });
  out.order = morton_order(mesh.node_count, core::bounds(mesh), [&](std::int64_t i) { return mesh.point(i); });
  PBVR_TRY(set_node_scalars(out, scalar));
  if (gradients) {
    // Volume-weighted mean of the gradients of the node's cells, normalised (for shading only).
    std::vector<glm::dvec3> sum(mesh.node_count, glm::dvec3(0.0));
    std::array<double, kMaxCellNodes> s{};
    for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
      const CellType type = mesh.cell_type(e);
      if (!usable[e] || dimension(type) != 3) continue;
      const int n = mesh.cell_nodes(e, ids);
      bool finite = true;
      for (int k = 0; k < n; ++k) {
        p[k] = mesh.point(ids[k]);
        s[k] = scalar.values[ids[k]];
        finite = finite && std::isfinite(s[k]);
      }
      if (!finite) continue;
      const glm::dvec3 g = cell_gradient(type, std::span(p.data(), n), std::span(s.data(), n)) * std::abs(measures[e]);
      for (int k = 0; k < n; ++k) sum[ids[k]] += g;
    }
    out.gradients.resize(mesh.node_count);
    for (std::int64_t i = 0; i < mesh.node_count; ++i) {
      const double len = glm::length(sum[i]);
      out.gradients[i] = len > 0.0 ? glm::vec4(glm::vec3(sum[i] / len), 0.0f) : glm::vec4(0, 0, 1, 0);
    }
  }
  return out;
}

}  // namespace pbvr::core
