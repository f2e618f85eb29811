// Conversion of every VTK cell type a reader meets into the model's seven (core/mesh/cell_type.h):
//
//   kept as they are        line, triangle, quad, tetra, hexahedron, wedge, pyramid
//   re-ordered               pixel -> quad, voxel -> hexahedron
//   split                    poly_line -> lines, triangle_strip -> triangles,
//                            polygon -> triangle fan, pentagonal / hexagonal prism -> 3 / 4
//                            wedges (fan of the base; exact for planar convex bases)
//   linearised               quadratic, bi-/tri-quadratic, Lagrange and Bezier cells -> the
//                            linear cell on their corner nodes (VTK lists corners first); the
//                            higher-order nodes stay as unused nodes
//   dropped (counted)        empty cells, vertex, poly_vertex (0-D: nothing to render)
//   refused (error)          polyhedron, and any id VTK does not define
//
// Cell data follow the cells: the mesh records each new cell's file index in source_cells
// whenever the conversion was not one-to-one.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"

namespace pbvr::core::io {

class CellConverter {
 public:
  // Adds file cell `file_cell` (VTK type id `vtk_type`, node ids `nodes`) to `mesh`. Throws
  // ParseError for refused types and wrong node counts. The type id is taken as the file holds
  // it, so an id beyond VTK's range is refused rather than wrapped onto a valid one.
  void add(Mesh& mesh, std::int64_t file_cell, std::int64_t vtk_type, std::span<const std::int64_t> nodes);

  // Adds all of a piece's cells at once when every one is of a linear type the model stores as
  // VTK does (line, triangle, quad, tetra, hexahedron, wedge, pyramid) with its node count:
  // one pass over each array instead of a call per cell (large files are mostly such cells).
  // false, with nothing added, when some cell needs add(). Only into a mesh without cells.
  bool add_native(Mesh& mesh, const ArrayView& types, const ArrayView& offsets, const ArrayView& connectivity);

  // Sets mesh.source_cells when the conversion was not one-to-one and appends one note per
  // converted type ("split 60 pentagonal_prism cells into 3 wedges each").
  void finish(Mesh& mesh, std::vector<std::string>& notes);

 private:
  struct Tally {
    std::int64_t cells = 0;
    std::int64_t produced = 0;
  };
  std::vector<std::int64_t> source_;
  std::map<std::int64_t, Tally> converted_;  // by VTK id, for the notes
  bool identity_ = true;
  std::int64_t expected_next_ = 0;
};

// Cell data of the file's cells, mapped onto the mesh's cells: unchanged when the conversion
// kept every cell as it was (no source_cells, same count), else through mesh.source_cells, which
// is also empty when every cell was dropped (vertices only), so the data become empty too.
DataArray map_cell_data(const DataArray& file_cells, const Mesh& mesh);

// VTK's name of a cell type id ("pentagonal_prism"), or "VTK type N".
std::string vtk_cell_type_name(std::int64_t vtk_type);

}  // namespace pbvr::core::io
