#include "core/io/cells.h"

#include <array>
#include <optional>
#include <type_traits>
#include <vector>
#include <cstring>

#include "core/io/parse.h"

namespace pbvr::core::io {

namespace {

struct VtkType {
  int id;
  const char* name;
  int nodes;          // fixed node count, or 0 when variable
  int min_nodes;      // for variable counts
  CellType linear;    // the model type it becomes (for kept / re-ordered / linearised types)
};

// VTK's vtkCellType.h ids with the model type each becomes; split and dropped types are
// handled in add().
constexpr VtkType kVtkTypes[] = {
    {3, "line", 2, 2, CellType::line},
    {5, "triangle", 3, 3, CellType::triangle},
    {8, "pixel", 4, 4, CellType::quad},
    {9, "quad", 4, 4, CellType::quad},
    {10, "tetra", 4, 4, CellType::tetra},
    {11, "voxel", 8, 8, CellType::hexahedron},
    {12, "hexahedron", 8, 8, CellType::hexahedron},
    {13, "wedge", 6, 6, CellType::wedge},
    {14, "pyramid", 5, 5, CellType::pyramid},
    {21, "quadratic_edge", 3, 3, CellType::line},
    {22, "quadratic_triangle", 6, 6, CellType::triangle},
    {23, "quadratic_quad", 8, 8, CellType::quad},
    {24, "quadratic_tetra", 10, 10, CellType::tetra},
    {25, "quadratic_hexahedron", 20, 20, CellType::hexahedron},
    {26, "quadratic_wedge", 15, 15, CellType::wedge},
    {27, "quadratic_pyramid", 13, 13, CellType::pyramid},
    {28, "biquadratic_quad", 9, 9, CellType::quad},
    {29, "triquadratic_hexahedron", 27, 27, CellType::hexahedron},
    {30, "quadratic_linear_quad", 6, 6, CellType::quad},
    {31, "quadratic_linear_wedge", 12, 12, CellType::wedge},
    {32, "biquadratic_quadratic_wedge", 18, 18, CellType::wedge},
    {33, "biquadratic_quadratic_hexahedron", 24, 24, CellType::hexahedron},
    {34, "biquadratic_triangle", 7, 7, CellType::triangle},
    {35, "cubic_line", 4, 4, CellType::line},
    {37, "triquadratic_pyramid", 19, 19, CellType::pyramid},
    {68, "lagrange_curve", 0, 2, CellType::line},
    {69, "lagrange_triangle", 0, 3, CellType::triangle},
    {70, "lagrange_quadrilateral", 0, 4, CellType::quad},
    {71, "lagrange_tetrahedron", 0, 4, CellType::tetra},
    {72, "lagrange_hexahedron", 0, 8, CellType::hexahedron},
    {73, "lagrange_wedge", 0, 6, CellType::wedge},
    {74, "lagrange_pyramid", 0, 5, CellType::pyramid},
    {75, "bezier_curve", 0, 2, CellType::line},
    {76, "bezier_triangle", 0, 3, CellType::triangle},
    {77, "bezier_quadrilateral", 0, 4, CellType::quad},
    {78, "bezier_tetra", 0, 4, CellType::tetra},
    {79, "bezier_hexahedron", 0, 8, CellType::hexahedron},
    {80, "bezier_wedge", 0, 6, CellType::wedge},
    {81, "bezier_pyramid", 0, 5, CellType::pyramid},
};

const VtkType* find_type(std::int64_t id) {
  for (const VtkType& t : kVtkTypes) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

// Types handled specially (split, dropped, refused), for names.
struct Named {
  std::int64_t id;
  const char* name;
};
constexpr Named kOtherNames[] = {{0, "empty_cell"},        {1, "vertex"},           {2, "poly_vertex"},
                                 {4, "poly_line"},          {6, "triangle_strip"},   {7, "polygon"},
                                 {15, "pentagonal_prism"},  {16, "hexagonal_prism"}, {36, "quadratic_polygon"},
                                 {41, "convex_point_set"},  {42, "polyhedron"}};

const Named* find_named(std::int64_t id) {
  for (const Named& n : kOtherNames) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

std::string loc(std::int64_t file_cell, std::int64_t vtk_type) {
  return cat("cell ", file_cell, " (", vtk_cell_type_name(vtk_type), ")");
}

void require_nodes(std::int64_t file_cell, std::int64_t vtk_type, std::size_t have, std::size_t want, bool at_least) {
  if (at_least ? have < want : have != want) {
    fail(Code::invalid_argument,
         cat(loc(file_cell, vtk_type), ": has ", have, " nodes, a ", vtk_cell_type_name(vtk_type), " has ",
             at_least ? "at least " : "", want));
  }
}

}  // namespace

std::string vtk_cell_type_name(std::int64_t vtk_type) {
  if (const VtkType* t = find_type(vtk_type)) return t->name;
  if (const Named* n = find_named(vtk_type)) return n->name;
  return cat("VTK type ", vtk_type);
}

void CellConverter::add(Mesh& mesh, std::int64_t file_cell, std::int64_t vtk_type, std::span<const std::int64_t> nodes) {
  const std::int64_t before = mesh.cell_count();
  auto emit = [&](CellType type, std::initializer_list<std::int64_t> local) {
    std::array<std::int64_t, kMaxCellNodes> ids{};
    std::size_t k = 0;
    for (std::int64_t i : local) ids[k++] = nodes[i];
    mesh.add_cell(type, std::span(ids.data(), k));
    source_.push_back(file_cell);
  };
  const std::size_t n = nodes.size();
  if (const VtkType* t = find_type(vtk_type)) {
    require_nodes(file_cell, vtk_type, n, t->nodes != 0 ? t->nodes : t->min_nodes, t->nodes == 0);
    if (vtk_type == 8) emit(CellType::quad, {0, 1, 3, 2});
    else if (vtk_type == 11) emit(CellType::hexahedron, {0, 1, 3, 2, 4, 5, 7, 6});
    else {
      mesh.add_cell(t->linear, nodes.first(nodes_per_cell(t->linear)));
      source_.push_back(file_cell);
    }
  } else {
    switch (vtk_type) {
      case 0:
      case 1:
      case 2: break;  // nothing to render
      case 4:
        require_nodes(file_cell, vtk_type, n, 2, true);
        for (std::size_t i = 0; i + 1 < n; ++i) emit(CellType::line, {static_cast<std::int64_t>(i), static_cast<std::int64_t>(i + 1)});
        break;
      case 6:
        require_nodes(file_cell, vtk_type, n, 3, true);
        for (std::size_t i = 0; i + 2 < n; ++i) {
          const auto a = static_cast<std::int64_t>(i);
          if (i % 2 == 0) emit(CellType::triangle, {a, a + 1, a + 2});
          else emit(CellType::triangle, {a + 1, a, a + 2});
        }
        break;
      case 7:
      case 36: {
        const std::size_t corners = vtk_type == 36 ? n / 2 : n;
        require_nodes(file_cell, vtk_type, corners, 3, true);
        for (std::size_t i = 1; i + 1 < corners; ++i) emit(CellType::triangle, {0, static_cast<std::int64_t>(i), static_cast<std::int64_t>(i + 1)});
        break;
      }
      case 15:
      case 16: {
        // The prism's base normal points to its top; VTK's wedge wants it pointing away, so
        // each fan triangle is taken in reverse.
        const std::int64_t sides = vtk_type == 15 ? 5 : 6;
        require_nodes(file_cell, vtk_type, n, static_cast<std::size_t>(2 * sides), false);
        for (std::int64_t i = 1; i + 1 < sides; ++i) emit(CellType::wedge, {0, i + 1, i, sides, sides + i + 1, sides + i});
        break;
      }
      default:
        if (find_named(vtk_type) == nullptr) fail(Code::unsupported, cat("cell ", file_cell, ": unknown VTK cell type ", vtk_type));
        fail(Code::unsupported, cat(loc(file_cell, vtk_type), ": cell type not supported"));
    }
  }
  const std::int64_t produced = mesh.cell_count() - before;
  const bool one_to_one = produced == 1 && file_cell == expected_next_;
  if (!one_to_one) identity_ = false;
  expected_next_ = file_cell + 1;
  if (!(produced == 1 && cell_type_from_vtk(static_cast<int>(vtk_type)))) {
    Tally& tally = converted_[vtk_type];
    ++tally.cells;
    tally.produced += produced;
  }
}

bool CellConverter::add_native(Mesh& mesh, const ArrayView& types, const ArrayView& offsets, const ArrayView& connectivity) {
  // VTK ids below 16 kept as they are (pixel 8 and voxel 11 are re-ordered by add()).
  constexpr std::int64_t kTableSize = 16;
  static const auto kNative = [] {
    std::array<std::optional<CellType>, kTableSize> table{};
    for (const int id : {3, 5, 9, 10, 12, 13, 14}) table[id] = cell_type_from_vtk(id);
    return table;
  }();
  if (mesh.cell_count() != 0 || expected_next_ != 0 || offsets.count != types.count) return false;
  const std::int64_t cells = types.count;
  std::vector<CellType> kinds(cells);
  std::vector<std::int64_t> ends(cells + 1, 0);
  const bool native = types.visit([&](auto type) {
    return offsets.visit([&](auto offset) {
      for (std::int64_t e = 0; e < cells; ++e) {
        const auto id = static_cast<std::int64_t>(type[e]);
        if (id < 0 || id >= kTableSize || !kNative[id]) return false;
        const auto end = static_cast<std::int64_t>(offset[e]);
        if (end - ends[e] != nodes_per_cell(*kNative[id])) return false;
        kinds[e] = *kNative[id];
        ends[e + 1] = end;
      }
      return true;
    });
  });
  if (!native || ends[cells] != connectivity.count) return false;
  mesh.cell_types = std::move(kinds);
  mesh.offsets = std::move(ends);
  mesh.connectivity.resize(connectivity.count);
  connectivity.visit([&](auto ids) {
    using T = std::remove_cv_t<decltype(ids[0])>;
    std::int64_t* out = mesh.connectivity.data();
    if (ids.count == 0) return;
    if (ids.stride == sizeof(T) && std::is_same_v<T, std::int64_t>) {
      std::memcpy(out, ids.data, static_cast<std::size_t>(ids.count) * sizeof(T));
    } else {
      for (std::int64_t k = 0; k < ids.count; ++k) out[k] = static_cast<std::int64_t>(ids[k]);
    }
  });
  expected_next_ = cells;
  return true;
}

void CellConverter::finish(Mesh& mesh, std::vector<std::string>& notes) {
  if (!identity_) mesh.source_cells = std::move(source_);
  for (const auto& [id, tally] : converted_) {
    const std::string name = vtk_cell_type_name(id);
    const VtkType* t = find_type(id);
    if (tally.produced == 0) {
      notes.push_back(cat("dropped ", tally.cells, " ", name, " cells (0-D or empty: nothing to render)"));
    } else if (t != nullptr && (id == 8 || id == 11)) {
      notes.push_back(cat("read ", tally.cells, " ", name, " cells as ", cell_type_name(t->linear), " cells"));
    } else if (t != nullptr) {
      notes.push_back(cat("linearised ", tally.cells, " ", name, " cells to ", cell_type_name(t->linear),
                          " cells on their corner nodes (higher-order nodes are left unused)"));
    } else {
      notes.push_back(cat("split ", tally.cells, " ", name, " cells into ", tally.produced, " cells"));
    }
  }
  source_.clear();
  converted_.clear();
  identity_ = true;
  expected_next_ = 0;
}

DataArray map_cell_data(const DataArray& file_cells, const Mesh& mesh) {
  const std::vector<std::int64_t>& source_cells = mesh.source_cells;
  if (source_cells.empty() && file_cells.tuples == mesh.cell_count()) return file_cells;
  DataArray out = DataArray::make(file_cells.type, file_cells.components, static_cast<std::int64_t>(source_cells.size()));
  const std::size_t tuple = file_cells.components * scalar_size(file_cells.type);
  for (std::size_t e = 0; e < source_cells.size(); ++e) {
    std::memcpy(out.bytes.data() + e * tuple, file_cells.bytes.data() + source_cells[e] * tuple, tuple);
  }
  return out;
}

}  // namespace pbvr::core::io
