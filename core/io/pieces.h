// Combining the pieces of a partitioned file (.pvtu pieces, .pvd parts, multi-piece .vtu).
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh/mesh.h"

namespace pbvr::core::io {

// One mesh from several: node ids are offset, fields must agree by name, association and
// component count (values are widened to float64 where the pieces' types differ). With
// drop_ghost_cells, cells marked DUPLICATECELL (they are real cells of another piece) are left
// out and counted in a note; the kept cells remember their index in the piece (source_cells).
// Each piece's structure is checked before node ids are offset, so that an id beyond its own
// piece cannot turn into a valid id of the next. Throws ParseError naming the piece on a
// mismatch.
// The pieces [first, last) of `pieces` that reader `part` of `parts` reads: a contiguous share
// when there are at least `parts` pieces, else all of them.
std::pair<std::size_t, std::size_t> piece_share(std::size_t pieces, int part, int parts);

Mesh combine_pieces(std::vector<Mesh> pieces, const std::vector<std::string>& piece_names, bool drop_ghost_cells,
                    std::vector<std::string>& notes);

}  // namespace pbvr::core::io
