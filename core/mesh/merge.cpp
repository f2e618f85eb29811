#include "core/mesh/merge.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "core/geometry/geometry.h"

namespace pbvr::core {

double default_merge_tolerance(const MeshView& mesh) { return 1e-6 * bounds(mesh).diagonal(); }

namespace {

struct CellKey {
  std::int64_t i, j, k;
  bool operator==(const CellKey&) const = default;
};
struct CellKeyHash {
  std::size_t operator()(const CellKey& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.i) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c.j) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c.k) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

}  // namespace

namespace {

// Which nodes have another node within `tolerance`, for a grid of cells of that size whose
// indices fit 21 bits per axis (true for the default tolerance, 1e-6 of the diagonal): the nodes
// sorted by packed cell, then each node's 3 x 3 x 3 cells searched, in parallel. Nothing when the
// grid does not fit (the caller then treats every node as a candidate).
std::optional<std::vector<std::uint8_t>> near_another(const MeshView& mesh, const Bounds& box, double tolerance) {
  constexpr double kAxisCells = double(1 << 21) - 2.0;  // room for the neighbours on both sides
  const std::int64_t n = mesh.node_count;
  std::vector<std::pair<std::uint64_t, std::int64_t>> sorted(n);  // (packed cell, node)
  std::atomic<bool> fits{true};
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, 4096), [&](const auto& range) {
    for (std::int64_t i = range.begin(); i != range.end(); ++i) {
      const glm::dvec3 q = (mesh.point(i) - box.lo) / tolerance + 1.0;
      if (!(q.x >= 1.0 && q.x < kAxisCells && q.y >= 1.0 && q.y < kAxisCells && q.z >= 1.0 && q.z < kAxisCells)) {
        fits = false;
        return;
      }
      const auto c = [&](double v) { return static_cast<std::uint64_t>(v); };
      sorted[i] = {c(q.x) << 42 | c(q.y) << 21 | c(q.z), i};
    }
  });
  if (!fits) return std::nullopt;
  tbb::parallel_sort(sorted.begin(), sorted.end());
  std::vector<std::uint8_t> near(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sorted.size(), 4096), [&](const auto& range) {
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      const auto [key, node] = sorted[s];
      const glm::dvec3 p = mesh.point(node);
      bool found = false;
      // For each (i, j) around the cell, the cells k - 1 .. k + 1 are one run of the sorted keys.
      for (int di = -1; di <= 1 && !found; ++di) {
        for (int dj = -1; dj <= 1 && !found; ++dj) {
          const std::uint64_t row = key + (static_cast<std::uint64_t>(di) << 42) + (static_cast<std::uint64_t>(dj) << 21);
          auto it = std::lower_bound(sorted.begin(), sorted.end(), std::pair<std::uint64_t, std::int64_t>{row - 1, -1});
          for (; it != sorted.end() && it->first <= row + 1 && !found; ++it) {
            found = it->second != node && glm::length(mesh.point(it->second) - p) <= tolerance;
          }
        }
      }
      near[node] = found ? 1 : 0;
    }
  });
  return near;
}

}  // namespace

NodeMap find_coincident_nodes(const MeshView& mesh, double tolerance) {
  NodeMap map;
  map.new_id.resize(mesh.node_count);
  if (!(tolerance > 0.0)) {
    for (std::int64_t i = 0; i < mesh.node_count; ++i) map.new_id[i] = i;
    map.unique_count = mesh.node_count;
    return map;
  }
  // A grid of cells of size `tolerance`: a node within tolerance of a representative lies in
  // one of the 27 cells around it. Nodes with no other node that near are representatives of
  // their own and need no grid (found in parallel); the others go through the grid in node order.
  const Bounds box = bounds(mesh);
  const std::optional<std::vector<std::uint8_t>> near = near_another(mesh, box, tolerance);
  std::unordered_map<CellKey, std::vector<std::pair<std::int64_t, glm::dvec3>>, CellKeyHash> grid;
  auto key_of = [&](const glm::dvec3& p) {
    const glm::dvec3 q = (p - box.lo) / tolerance;
    return CellKey{static_cast<std::int64_t>(std::floor(q.x)), static_cast<std::int64_t>(std::floor(q.y)),
                   static_cast<std::int64_t>(std::floor(q.z))};
  };
  for (std::int64_t i = 0; i < mesh.node_count; ++i) {
    if (near && (*near)[i] == 0) {
      map.new_id[i] = map.unique_count++;
      continue;
    }
    const glm::dvec3 p = mesh.point(i);
    const CellKey key = key_of(p);
    std::int64_t found = -1;
    for (std::int64_t di = -1; di <= 1 && found < 0; ++di) {
      for (std::int64_t dj = -1; dj <= 1 && found < 0; ++dj) {
        for (std::int64_t dk = -1; dk <= 1 && found < 0; ++dk) {
          const auto it = grid.find({key.i + di, key.j + dj, key.k + dk});
          if (it == grid.end()) continue;
          for (const auto& [id, q] : it->second) {
            if (glm::length(q - p) <= tolerance) {
              found = id;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = map.unique_count++;
      grid[key].push_back({found, p});
    }
    map.new_id[i] = found;
  }
  return map;
}

namespace {

Status check_tolerance(double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    return error(Code::invalid_argument, cat("merge tolerance must be finite and >= 0, got ", tolerance));
  }
  return Status::success();
}

MergeResult merge_with(const MeshView& mesh, double tolerance, NodeMap found) {
  MergeResult out;
  out.map = std::move(found);
  const NodeMap& map = out.map;
  out.tolerance = tolerance;
  out.merged_nodes = mesh.node_count - map.unique_count;
  out.mesh = to_mesh(mesh);  // cells, cell fields, ghosts and source ids carry over unchanged
  Mesh& m = out.mesh;
  for (auto& id : m.connectivity) id = map.new_id[id];

  // Positions: the first copy's (the representative's).
  DataArray points = DataArray::make(m.points.type, 3, map.unique_count);
  const std::size_t point_bytes = 3 * scalar_size(points.type);
  std::vector<double> copies(map.unique_count, 0.0);
  for (std::int64_t i = 0; i < mesh.node_count; ++i) {
    const std::int64_t j = map.new_id[i];
    if (copies[j]++ == 0.0) std::memcpy(points.bytes.data() + j * point_bytes, m.points.bytes.data() + i * point_bytes, point_bytes);
  }
  m.points = std::move(points);

  // Node fields: the mean of the copies, and how far the copies were from it.
  for (Field& field : m.fields) {
    if (field.association != Association::node) continue;
    const int nc = field.data.components;
    DataArray merged = DataArray::make(ScalarType::float64, nc, map.unique_count);
    double* v = merged.data_as<double>();
    for (std::int64_t i = 0; i < mesh.node_count; ++i) {
      for (int c = 0; c < nc; ++c) v[map.new_id[i] * nc + c] += field.data.get(i, c);
    }
    for (std::int64_t j = 0; j < map.unique_count; ++j) {
      for (int c = 0; c < nc; ++c) v[j * nc + c] /= copies[j];
    }
    double worst = 0.0;
    for (std::int64_t i = 0; i < mesh.node_count; ++i) {
      for (int c = 0; c < nc; ++c) worst = std::max(worst, std::abs(field.data.get(i, c) - v[map.new_id[i] * nc + c]));
    }
    if (worst > 0.0) out.discrepancies.push_back({field.name, worst});
    field.data = std::move(merged);
  }
  return out;
}

}  // namespace

Result<MergeResult> merge_coincident_nodes(const MeshView& mesh, double tolerance) {
  PBVR_TRY(check_tolerance(tolerance));
  return merge_with(mesh, tolerance, find_coincident_nodes(mesh, tolerance));
}

Result<std::optional<MergeResult>> merge_if_coincident(const MeshView& mesh, double tolerance) {
  PBVR_TRY(check_tolerance(tolerance));
  NodeMap map = find_coincident_nodes(mesh, tolerance);
  if (map.unique_count == mesh.node_count) return std::optional<MergeResult>{};
  return std::optional<MergeResult>(merge_with(mesh, tolerance, std::move(map)));
}

}  // namespace pbvr::core
