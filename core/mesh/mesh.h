// The unstructured mesh model: a non-owning MeshView (what a solver lends for zero-copy in situ
// rendering, and what every algorithm reads) and the owning Mesh that readers produce.
//
// Cells use VTK type ids and VTK node order (core/mesh/cell_type.h). A view's index arrays are input:
// run validate() (core/mesh/validate.h) before anything else reads them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/mesh/array.h"
#include "core/mesh/cell_type.h"
#include "core/status.h"

namespace pbvr::core {

enum class Association : std::uint8_t { node, cell };
std::string_view association_name(Association association);

// A field: one strided view per component, so interleaved (x0 y0 z0 x1 ...) and split (x[], y[],
// z[]) layouts are both zero-copy.
struct FieldView {
  std::string name;
  Association association = Association::node;
  std::vector<ArrayView> components;

  int component_count() const { return static_cast<int>(components.size()); }
  std::int64_t tuples() const { return components.empty() ? 0 : components.front().count; }
};

struct MeshView {
  std::array<ArrayView, 3> coords;  // x, y, z; an empty z means z = 0 (planar input)
  std::int64_t node_count = 0;
  std::int64_t cell_count = 0;
  std::optional<CellType> shape;  // all cells have this type (`types` unused)
  ArrayView types;                // VTK type id per cell, for mixed meshes
  // Where each cell starts in `connectivity`: cell_count entries (sizes from the types) or
  // cell_count + 1 (CSR, sizes checked against the types). May be empty when `shape` is set.
  ArrayView offsets;
  ArrayView connectivity;
  std::vector<FieldView> fields;
  ArrayView ghost_cells;   // optional vtkGhostType per cell; bit 0 (DUPLICATECELL) marks a ghost
  ArrayView source_cells;  // optional: the cell's index in the file, when a reader split cells

  CellType cell_type(std::int64_t cell) const {
    return shape ? *shape : static_cast<CellType>(types.as_int(cell));
  }
  std::int64_t cell_offset(std::int64_t cell) const {
    return offsets.empty() ? cell * nodes_per_cell(*shape) : offsets.as_int(cell);
  }
  // Writes the cell's node ids to `ids` and returns how many there are.
  int cell_nodes(std::int64_t cell, std::span<std::int64_t, kMaxCellNodes> ids) const;
  glm::dvec3 point(std::int64_t node) const {
    return {coords[0].as_double(node), coords[1].as_double(node),
            coords[2].empty() ? 0.0 : coords[2].as_double(node)};
  }
  bool is_ghost(std::int64_t cell) const { return !ghost_cells.empty() && (ghost_cells.as_int(cell) & 1) != 0; }
  // The index users know the cell by: the file's, when the reader split cells.
  std::int64_t source_cell(std::int64_t cell) const {
    return source_cells.empty() ? cell : source_cells.as_int(cell);
  }
  // Location of a cell for messages: "cell 12 (wedge)", or "cell 12 (wedge, file cell 7)".
  DataLoc cell_loc(std::int64_t cell, std::string file = {}) const;

  const FieldView* find_field(std::string_view name) const;
};

struct Field {
  std::string name;
  Association association = Association::node;
  DataArray data;
};

struct Mesh {
  DataArray points;                   // 3 interleaved components, float32 or float64
  std::vector<CellType> cell_types;   // one per cell
  std::vector<std::int64_t> offsets{0};  // CSR: cell_count + 1 entries
  std::vector<std::int64_t> connectivity;
  std::vector<Field> fields;
  std::vector<std::int64_t> source_cells;  // empty unless a reader split cells
  std::vector<std::uint8_t> ghost_cells;   // empty unless the source marks ghost cells

  std::int64_t node_count() const { return points.tuples; }
  std::int64_t cell_count() const { return static_cast<std::int64_t>(cell_types.size()); }
  void add_cell(CellType type, std::span<const std::int64_t> nodes);
  const Field* find_field(std::string_view name) const;
  Field* find_field(std::string_view name);

  // A view of this mesh; valid while the mesh lives and is not modified.
  MeshView view() const;
};

// The cells' node lists as the device reads them: 32-bit node ids, cell after cell, and where
// each cell's start. Built in parallel (one pass over the connectivity). The caller checks that
// the ids fit (node_count < 2^32, total < 2^32).
struct PackedCells {
  std::vector<std::uint32_t> first;  // per cell
  std::vector<std::uint32_t> connectivity;
};
PackedCells pack_cells(const MeshView& mesh);

// Copies a view into an owning mesh (points keep their scalar type when it is float32/float64;
// cells become CSR int64).
Mesh to_mesh(const MeshView& view);

// Which scalar of a field to render: a component index, or the magnitude of the vector.
struct FieldSelector {
  static constexpr int kMagnitude = -1;
  std::string name;
  int component = kMagnitude;  // for one-component fields, the magnitude is the value itself

  std::string to_string() const;
};

// "NAME" (magnitude of a vector, the value of a scalar), "NAME:2", "NAME:x|y|z", "NAME:mag".
// A name that itself contains ':' can be given as "NAME:" + selector, the last ':' separates.
Result<FieldSelector> parse_field_selector(std::string_view text);

struct ScalarField {
  Association association = Association::node;
  std::vector<double> values;
  std::int64_t nan_count = 0;  // NaN or Inf values
  double min = 0.0, max = 0.0;  // over finite values; 0, 0 when there are none
};

// The selected scalar, one value per node or cell.
Result<ScalarField> select_scalar(const MeshView& mesh, const FieldSelector& selector);

// Value of component c (or the magnitude, c = kMagnitude) of tuple i.
double field_value(const FieldView& field, std::int64_t i, int c);

}  // namespace pbvr::core
