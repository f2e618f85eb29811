#include "core/io/vdb.h"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <openvdb/io/Stream.h>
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

// A grid with the name OpenVDB lists it under: its own, made unique with "[N]" where several
// grids share one ("density[0]", "density[1]", in file order; unnamed grids are "[0]", "[1]"...),
// so that fields never clash.
struct NamedGrid {
  std::string name;
  openvdb::GridBase::Ptr grid;
};

// All grids, in file order. OpenVDB's File reader takes sizes from its stream without checking
// that the read succeeded, so a truncated file hands it garbage sizes (huge allocations, reads of
// uninitialised values); a stream that throws on a short read stops at the first missing byte.
std::vector<NamedGrid> read_grids(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(cat("cannot open: ", std::strerror(errno)));
  in.exceptions(std::ios::failbit | std::ios::badbit);
  openvdb::GridPtrVecPtr grids;
  try {
    grids = openvdb::io::Stream(in, /*delayLoad=*/false).getGrids();
  } catch (const std::ios_base::failure&) {
    fail("the file ends inside its grids, or cannot be read (truncated?)");
  }
  std::map<std::string, int> count, seen;
  for (const auto& g : *grids) ++count[g->getName()];
  std::vector<NamedGrid> named;
  for (const auto& g : *grids) {
    const std::string& name = g->getName();
    named.push_back({name.empty() || count[name] > 1 ? cat(name, "[", seen[name]++, "]") : name, g});
  }
  return named;
}

// VTK hexahedron corner order as index offsets. Through a transform with a negative determinant
// (a mirror) the bottom and top faces swap, so that every cell keeps a positive volume.
constexpr std::array<std::array<int, 3>, 8> kCorner = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                                        {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
constexpr std::array<std::array<int, 3>, 8> kMirroredCorner = {{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},
                                                                {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}};

LoadedMesh read(const std::filesystem::path& path, const std::string& grid_name) {
  openvdb::initialize();
  const std::vector<NamedGrid> grids = read_grids(path);
  const NamedGrid* geometry = nullptr;
  std::string names;
  for (const auto& g : grids) {
    names += (names.empty() ? "" : ", ") + g.name + " (" + g.grid->valueType() + ")";
    const bool named = grid_name.empty() || g.name == grid_name || g.grid->getName() == grid_name;
    if (!geometry && is_scalar_grid(*g.grid) && named) geometry = &g;
  }
  if (!geometry) {
    fail(Code::invalid_argument, grid_name.empty() ? cat("no float or double grid; the file has: ", names.empty() ? "(none)" : names)
                                                   : cat("no float or double grid named '", grid_name, "'; the file has: ", names.empty() ? "(none)" : names));
  }
  const openvdb::GridBase& base = *geometry->grid;
  if (base.activeVoxelCount() > kMaxActiveVoxels) {
    fail(Code::unsupported, cat("grid '", geometry->name, "' has ", base.activeVoxelCount(), " active voxels, more than ", kMaxActiveVoxels));
  }

  // Active voxels, in tree order (deterministic), with active tiles voxelized.
  std::vector<openvdb::Coord> active;
  auto collect = [&](const auto& grid) {
    auto copy = grid.deepCopy();
    copy->tree().voxelizeActiveTiles();
    active.reserve(copy->activeVoxelCount());
    for (auto it = copy->cbeginValueOn(); it; ++it) active.push_back(it.getCoord());
  };
  if (base.isType<openvdb::FloatGrid>()) collect(static_cast<const openvdb::FloatGrid&>(base));
  else collect(static_cast<const openvdb::DoubleGrid&>(base));

  // Cells: every hexahedron with an active corner, named by its lowest corner.
  const openvdb::math::Transform& xform = base.transform();
  const auto& corner = xform.baseMap()->determinant() < 0 ? kMirroredCorner : kCorner;
  std::unordered_map<openvdb::Coord, std::int64_t, CoordHash> node_id;
  std::vector<openvdb::Coord> nodes;
  std::unordered_set<openvdb::Coord, CoordHash> cells;
  Mesh mesh;
  auto node_of = [&](const openvdb::Coord& c) {
    const auto [it, inserted] = node_id.try_emplace(c, static_cast<std::int64_t>(nodes.size()));
    if (inserted) nodes.push_back(c);
    return it->second;
  };
  for (const openvdb::Coord& v : active) {
    for (const auto& d : kCorner) {
      const openvdb::Coord lowest(v.x() - d[0], v.y() - d[1], v.z() - d[2]);
      if (!cells.insert(lowest).second) continue;
      std::array<std::int64_t, 8> ids{};
      for (int k = 0; k < 8; ++k) ids[k] = node_of(lowest.offsetBy(corner[k][0], corner[k][1], corner[k][2]));
      mesh.add_cell(CellType::hexahedron, ids);
    }
  }
  mesh.points = DataArray::make(ScalarType::float64, 3, static_cast<std::int64_t>(nodes.size()));
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const openvdb::Vec3d w = xform.indexToWorld(nodes[i]);
    for (int c = 0; c < 3; ++c) mesh.points.data_as<double>()[3 * i + c] = w[c];
  }
  LoadedMesh out;
  out.format = "OpenVDB";
  for (const auto& g : grids) {
    if (!is_scalar_grid(*g.grid)) {
      out.notes.push_back(cat("skipped grid '", g.name, "' of type ", g.grid->valueType()));
      continue;
    }
    if (&g != geometry && !(g.grid->transform() == xform)) {
      out.notes.push_back(cat("skipped grid '", g.name, "': its transform differs from grid '", geometry->name, "'"));
      continue;
    }
    mesh.fields.push_back({g.name, Association::node, node_values(*g.grid, nodes)});
  }
  out.notes.push_back(cat("grid '", geometry->name, "': ", active.size(), " active voxels as nodes, ", mesh.cell_count(),
                          " hexahedra between them"));
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace

Result<LoadedMesh> read_vdb(const std::filesystem::path& path, const std::string& grid_name) {
  try {
    return guarded(path.string(), [&]() -> Result<LoadedMesh> { return read(path, grid_name); });
  } catch (const std::exception& e) {  // OpenVDB reports a foreign or corrupt file by throwing
    return error(Code::io_error, DataLoc{.file = path.string()}, e.what());
  }
}

}  // namespace pbvr::core::io
