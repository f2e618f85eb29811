#include "core/io/pieces.h"

#include <algorithm>
#include <cstring>

#include "core/io/parse.h"
#include "core/mesh/validate.h"

namespace pbvr::core::io {

namespace {

// Appends `count` tuples of `src` (converted to dst's type when they differ) to dst.
void append_values(DataArray& dst, const DataArray& src) {
  const std::int64_t old = dst.tuples;
  const std::size_t size = scalar_size(dst.type);
  dst.tuples += src.tuples;
  dst.bytes.resize(static_cast<std::size_t>(dst.tuples) * dst.components * size);
  if (src.type == dst.type) {
    std::memcpy(dst.bytes.data() + old * dst.components * size, src.bytes.data(), src.bytes.size());
    return;
  }
  double* out = dst.data_as<double>() + old * dst.components;  // dst is float64 when types differ
  for (std::int64_t t = 0; t < src.tuples; ++t) {
    for (int c = 0; c < src.components; ++c) *out++ = src.get(t, c);
  }
}

DataArray widened(const DataArray& a) {
  DataArray out = DataArray::make(ScalarType::float64, a.components, 0);
  append_values(out, a);
  return out;
}

}  // namespace

std::pair<std::size_t, std::size_t> piece_share(std::size_t pieces, int part, int parts) {
  if (parts <= 1 || pieces < static_cast<std::size_t>(parts) || part < 0 || part >= parts) return {0, pieces};
  const auto cut = [&](int r) { return pieces * static_cast<std::size_t>(r) / static_cast<std::size_t>(parts); };
  return {cut(part), cut(part + 1)};
}

Mesh combine_pieces(std::vector<Mesh> pieces, const std::vector<std::string>& piece_names, bool drop_ghost_cells,
                    std::vector<std::string>& notes) {
  std::int64_t dropped = 0;
  if (drop_ghost_cells) {
    for (Mesh& piece : pieces) {
      if (std::none_of(piece.ghost_cells.begin(), piece.ghost_cells.end(), [](std::uint8_t g) { return (g & 1) != 0; })) {
        piece.ghost_cells.clear();
        continue;
      }
      Mesh kept;
      kept.points = std::move(piece.points);
      std::vector<std::int64_t> kept_cells;
      for (std::int64_t e = 0; e < piece.cell_count(); ++e) {
        if ((piece.ghost_cells[e] & 1) != 0) {
          ++dropped;
          continue;
        }
        kept.add_cell(piece.cell_types[e], std::span(piece.connectivity).subspan(piece.offsets[e], piece.offsets[e + 1] - piece.offsets[e]));
        kept_cells.push_back(e);
        kept.source_cells.push_back(piece.source_cells.empty() ? e : piece.source_cells[e]);
      }
      for (Field& f : piece.fields) {
        if (f.association == Association::cell) {
          DataArray d = DataArray::make(f.data.type, f.data.components, static_cast<std::int64_t>(kept_cells.size()));
          const std::size_t tuple = f.data.components * scalar_size(f.data.type);
          for (std::size_t k = 0; k < kept_cells.size(); ++k) {
            std::memcpy(d.bytes.data() + k * tuple, f.data.bytes.data() + kept_cells[k] * tuple, tuple);
          }
          f.data = std::move(d);
        }
        kept.fields.push_back(std::move(f));
      }
      piece = std::move(kept);
    }
  }
  if (dropped > 0) notes.push_back(cat("dropped ", dropped, " ghost cells (duplicates of cells in other pieces)"));
  if (pieces.size() == 1) return std::move(pieces.front());
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const Status structure = check_structure(pieces[p].view(), piece_names[p]);
    if (!structure.ok()) fail(structure.code, structure.message);
  }

  Mesh out = std::move(pieces.front());
  for (std::size_t p = 1; p < pieces.size(); ++p) {
    Mesh& piece = pieces[p];
    const std::string& name = piece_names[p];
    if (piece.fields.size() != out.fields.size()) {
      fail(Code::invalid_argument, cat("piece ", name, " has ", piece.fields.size(), " fields, the first piece has ", out.fields.size()));
    }
    const std::int64_t node_base = out.node_count();
    const std::int64_t cell_base = out.cell_count();
    if (piece.points.type != out.points.type) {
      if (out.points.type != ScalarType::float64) out.points = widened(out.points);
    }
    append_values(out.points, piece.points);
    for (std::int64_t e = 0; e < piece.cell_count(); ++e) {
      out.cell_types.push_back(piece.cell_types[e]);
      out.offsets.push_back(out.offsets.back() + (piece.offsets[e + 1] - piece.offsets[e]));
    }
    for (std::int64_t id : piece.connectivity) out.connectivity.push_back(id + node_base);
    for (Field& f : out.fields) {
      const Field* g = piece.find_field(f.name);
      if (g == nullptr || g->association != f.association || g->data.components != f.data.components) {
        fail(Code::invalid_argument, cat("piece ", name, " lacks ", association_name(f.association), " field '", f.name,
                                         "' with ", f.data.components, " components, which the first piece has"));
      }
      if (g->data.type != f.data.type && f.data.type != ScalarType::float64) f.data = widened(f.data);
      append_values(f.data, g->data);
    }
    if (!out.source_cells.empty() || !piece.source_cells.empty()) {
      // Source ids stay per piece; keep them so messages can name the piece's cell.
      if (out.source_cells.empty()) {
        for (std::int64_t e = 0; e < cell_base; ++e) out.source_cells.push_back(e);
      }
      for (std::int64_t e = 0; e < piece.cell_count(); ++e) out.source_cells.push_back(piece.source_cells.empty() ? e : piece.source_cells[e]);
    }
    if (!out.ghost_cells.empty() || !piece.ghost_cells.empty()) {
      out.ghost_cells.resize(cell_base, 0);
      if (piece.ghost_cells.empty()) out.ghost_cells.resize(cell_base + piece.cell_count(), 0);
      else out.ghost_cells.insert(out.ghost_cells.end(), piece.ghost_cells.begin(), piece.ghost_cells.end());
    }
  }
  return out;
}

}  // namespace pbvr::core::io
