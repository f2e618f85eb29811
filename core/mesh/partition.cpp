#include "core/mesh/partition.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <numeric>

#include <glm/common.hpp>

namespace pbvr::core {

namespace {

// The 21 low bits of v spread to every third bit (bit k goes to bit 3k).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

Result<std::vector<std::int32_t>> spatial_partition(const MeshView& mesh, int parts) {
  if (parts < 1) return error(Code::invalid_argument, cat("cannot split a mesh into ", parts, " parts"));
  const std::int64_t cells = mesh.cell_count;
  std::vector<glm::dvec3> centroid(static_cast<std::size_t>(cells));
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < cells; ++e) {
    const int n = mesh.cell_nodes(e, ids);
    glm::dvec3 c(0.0);
    for (int k = 0; k < n; ++k) c += mesh.point(ids[k]);
    centroid[e] = c / static_cast<double>(n);
    lo = glm::min(lo, centroid[e]);
    hi = glm::max(hi, centroid[e]);
  }
  std::vector<std::uint64_t> key(static_cast<std::size_t>(cells));
  constexpr double kCells = 2097151.0;  // 2^21 - 1 steps per axis
  for (std::int64_t e = 0; e < cells; ++e) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double extent = hi[a] - lo[a];
      const double t = extent > 0.0 ? (centroid[e][a] - lo[a]) / extent : 0.0;
      code |= spread_bits(static_cast<std::uint64_t>(std::clamp(t, 0.0, 1.0) * kCells)) << a;
    }
    key[e] = code;
  }
  std::vector<std::int64_t> order(static_cast<std::size_t>(cells));
  std::iota(order.begin(), order.end(), std::int64_t{0});
  std::sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  std::vector<std::int32_t> part(static_cast<std::size_t>(cells));
  for (std::int64_t k = 0; k < cells; ++k) part[order[k]] = static_cast<std::int32_t>(k * parts / cells);
  return part;
}

std::vector<std::int32_t> node_owners(const MeshView& mesh, std::span<const std::int32_t> cell_part) {
  std::vector<std::int32_t> owner(static_cast<std::size_t>(mesh.node_count), -1);
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const int n = mesh.cell_nodes(e, ids);
    for (int k = 0; k < n; ++k) {
      if (owner[ids[k]] < 0) owner[ids[k]] = cell_part[e];
    }
  }
  return owner;
}

Result<MeshPart> extract_part(const MeshView& mesh, std::span<const std::int32_t> cell_part, int part) {
  if (static_cast<std::int64_t>(cell_part.size()) != mesh.cell_count) {
    return error(Code::invalid_argument, cat("partition has ", cell_part.size(), " entries, the mesh has ", mesh.cell_count, " cells"));
  }
  const std::vector<std::int32_t> owner = node_owners(mesh, cell_part);
  // The part's cells: its own, and every cell using one of its owned nodes (the ghost layer).
  std::vector<std::uint8_t> in_part(static_cast<std::size_t>(mesh.cell_count), 0);
  std::vector<std::uint8_t> node_used(static_cast<std::size_t>(mesh.node_count), 0);
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    const int n = mesh.cell_nodes(e, ids);
    bool take = cell_part[e] == part;
    for (int k = 0; k < n && !take; ++k) take = owner[ids[k]] == part;
    if (!take) continue;
    in_part[e] = 1;
    for (int k = 0; k < n; ++k) node_used[ids[k]] = 1;
  }
  MeshPart out;
  std::vector<std::int64_t> local(static_cast<std::size_t>(mesh.node_count), -1);
  for (std::int64_t i = 0; i < mesh.node_count; ++i) {
    if (!node_used[i]) continue;
    local[i] = static_cast<std::int64_t>(out.global_nodes.size());
    out.global_nodes.push_back(i);
    out.owned_nodes.push_back(owner[i] == part ? 1 : 0);
  }
  const auto nodes = static_cast<std::int64_t>(out.global_nodes.size());
  out.mesh.points = DataArray::make(ScalarType::float64, 3, nodes);
  double* p = out.mesh.points.data_as<double>();
  for (std::int64_t l = 0; l < nodes; ++l) {
    const glm::dvec3 x = mesh.point(out.global_nodes[l]);
    p[3 * l] = x.x;
    p[3 * l + 1] = x.y;
    p[3 * l + 2] = x.z;
  }
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    if (!in_part[e]) continue;
    const int n = mesh.cell_nodes(e, ids);
    for (int k = 0; k < n; ++k) ids[k] = local[ids[k]];
    out.mesh.add_cell(mesh.cell_type(e), std::span<const std::int64_t>(ids.data(), n));
    out.mesh.ghost_cells.push_back(cell_part[e] == part ? 0 : 1);
    out.global_cells.push_back(e);
    if (!mesh.source_cells.empty()) out.mesh.source_cells.push_back(mesh.source_cell(e));
  }
  return out;
}

ScalarField restrict_scalar(const ScalarField& scalar, const MeshPart& part) {
  ScalarField out;
  out.association = scalar.association;
  out.nan_count = scalar.nan_count;
  out.min = scalar.min;
  out.max = scalar.max;
  const std::vector<std::int64_t>& ids = scalar.association == Association::node ? part.global_nodes : part.global_cells;
  out.values.reserve(ids.size());
  for (const std::int64_t i : ids) out.values.push_back(scalar.values[static_cast<std::size_t>(i)]);
  return out;
}

void restrict_fields(const Mesh& whole, MeshPart& part) {
  for (const Field& field : whole.fields) {
    const std::vector<std::int64_t>& ids = field.association == Association::node ? part.global_nodes : part.global_cells;
    const DataArray& from = field.data;
    const std::size_t tuple = static_cast<std::size_t>(from.components) * scalar_size(from.type);
    DataArray to = DataArray::make(from.type, from.components, static_cast<std::int64_t>(ids.size()));
    for (std::size_t k = 0; k < ids.size(); ++k) {
      std::memcpy(to.bytes.data() + k * tuple, from.bytes.data() + static_cast<std::size_t>(ids[k]) * tuple, tuple);
    }
    part.mesh.fields.push_back({field.name, field.association, std::move(to)});
  }
}

}  // namespace pbvr::core
