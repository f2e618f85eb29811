#include "core/io/vdb.h"

#include <array>
#include <unordered_map>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include "core/io/parse.h"

namespace pbvr::core::io {

namespace {

struct CoordHash {
  std::size_t operator()(const openvdb::Coord& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x())) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y())) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z())) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

// Active voxels are counted against this before anything is allocated.
constexpr openvdb::Index64 kMaxActiveVoxels = openvdb::Index64{1} << 31;

// Values of a scalar grid at the mesh nodes.
DataArray node_values(const openvdb::GridBase& base, const std::vector<openvdb::Coord>& nodes) {
  DataArray out = DataArray::make(ScalarType::float64, 1, static_cast<std::int64_t>(nodes.size()));
  double* v = out.data_as<double>();
  auto fill = [&](const auto& grid) {
    const auto accessor = grid.getConstAccessor();
    for (std::size_t i = 0; i < nodes.size(); ++i) v[i] = static_cast<double>(accessor.getValue(nodes[i]));
  };
  if (base.isType<openvdb::FloatGrid>()) fill(static_cast<const openvdb::FloatGrid&>(base));
  else fill(static_cast<const openvdb::DoubleGrid&>(base));
  return out;
}

bool is_scalar_grid(const openvdb::GridBase& g) { return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>(); }

LoadedMesh read(const std::filesystem::path& path, const std::string& grid_name) {
  openvdb::initialize();
  openvdb::io::File file(path.string());
  file.open(false);  // no delayed loading: the whole grid is needed
  std::vector<openvdb::GridBase::Ptr> grids;
  for (auto name = file.beginName(); name != file.endName(); ++name) grids.push_back(file.readGrid(name.gridName()));
  file.close();
  openvdb::GridBase::Ptr geometry;
  std::string names;
  for (const auto& g : grids) {
    names += (names.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
    if (!geometry && is_scalar_grid(*g) && (grid_name.empty() || g->getName() == grid_name)) geometry = g;
  }
  if (!geometry) {
    fail(Code::invalid_argument, grid_name.empty() ? cat("no float or double grid; the file has: ", names.empty() ? "(none)" : names)
                                                   : cat("no float or double grid named '", grid_name, "'; the file has: ", names));
  }
  if (geometry->activeVoxelCount() > kMaxActiveVoxels) {
    fail(Code::unsupported, cat("grid '", geometry->getName(), "' has ", geometry->activeVoxelCount(), " active voxels, more than ", kMaxActiveVoxels));
  }

  // Active voxels, in tree order (deterministic), with active tiles voxelized.
  std::vector<openvdb::Coord> active;
  auto collect = [&](auto& grid) {
    auto copy = grid.deepCopy();
    copy->tree().voxelizeActiveTiles();
    active.reserve(copy->activeVoxelCount());
    for (auto it = copy->cbeginValueOn(); it; ++it) active.push_back(it.getCoord());
  };
  if (geometry->isType<openvdb::FloatGrid>()) collect(static_cast<openvdb::FloatGrid&>(*geometry));
  else collect(static_cast<openvdb::DoubleGrid&>(*geometry));

  // Cells: every hexahedron with an active corner, named by its lowest corner.
  std::unordered_map<openvdb::Coord, std::int64_t, CoordHash> node_id;
  std::vector<openvdb::Coord> nodes;
  std::unordered_map<openvdb::Coord, bool, CoordHash> cells;
  Mesh mesh;
  constexpr std::array<std::array<int, 3>, 8> kCorner = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  auto node_of = [&](const openvdb::Coord& c) {
    const auto [it, inserted] = node_id.try_emplace(c, static_cast<std::int64_t>(nodes.size()));
    if (inserted) nodes.push_back(c);
    return it->second;
  };
  for (const openvdb::Coord& v : active) {
    for (const auto& d : kCorner) {
      const openvdb::Coord lowest(v.x() - d[0], v.y() - d[1], v.z() - d[2]);
      if (!cells.try_emplace(lowest, true).second) continue;
      std::array<std::int64_t, 8> ids{};
      for (int k = 0; k < 8; ++k) ids[k] = node_of(lowest.offsetBy(kCorner[k][0], kCorner[k][1], kCorner[k][2]));
      mesh.add_cell(CellType::hexahedron, ids);
    }
  }
  mesh.points = DataArray::make(ScalarType::float64, 3, static_cast<std::int64_t>(nodes.size()));
  const openvdb::math::Transform& xform = geometry->transform();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const openvdb::Vec3d w = xform.indexToWorld(nodes[i]);
    for (int c = 0; c < 3; ++c) mesh.points.data_as<double>()[3 * i + c] = w[c];
  }
  LoadedMesh out;
  out.format = "OpenVDB";
  for (const auto& g : grids) {
    if (!is_scalar_grid(*g)) {
      out.notes.push_back(cat("skipped grid '", g->getName(), "' of type ", g->valueType()));
      continue;
    }
    if (g != geometry && !(g->transform() == xform)) {
      out.notes.push_back(cat("skipped grid '", g->getName(), "': its transform differs from grid '", geometry->getName(), "'"));
      continue;
    }
    const std::string name = g->getName().empty() ? cat("grid", mesh.fields.size()) : g->getName();
    mesh.fields.push_back({name, Association::node, node_values(*g, nodes)});
  }
  out.notes.push_back(cat("grid '", geometry->getName(), "': ", active.size(), " active voxels as nodes, ", mesh.cell_count(),
                          " hexahedra between them"));
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace

Result<LoadedMesh> read_vdb(const std::filesystem::path& path, const std::string& grid_name) {
  return guarded(path.string(), [&]() -> Result<LoadedMesh> {
    try {
      return read(path, grid_name);
    } catch (const openvdb::Exception& e) {
      return error(Code::io_error, DataLoc{.file = path.string()}, e.what());
    } catch (const std::ios_base::failure& e) {
      return error(Code::io_error, DataLoc{.file = path.string()}, e.what());
    }
  });
}

}  // namespace pbvr::core::io
