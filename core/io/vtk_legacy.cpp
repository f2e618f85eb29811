// Legacy VTK format ("VTK File Formats", simple legacy formats): a text header, then keyword
// lines each followed by their values, as text (ASCII) or big-endian binary (BINARY).
#include "core/io/vtk_legacy.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/io/cells.h"
#include "core/io/codec.h"
#include "core/io/parse.h"
#include "core/mesh/structured.h"

namespace pbvr::core::io {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// VTK 9 percent-encodes special characters in names ("Nodal%20Stress").
std::string decode_name(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// A legacy type name's scalar type in ASCII and in BINARY files (they differ only for
// vtkIdType, which VTK writes as a 4-byte int in binary files).
struct LegacyType {
  ScalarType ascii;
  ScalarType binary;
};

std::optional<LegacyType> legacy_type(std::string_view name) {
  const std::string n = lower(name);
  auto same = [](ScalarType t) { return LegacyType{t, t}; };
  if (n == "unsigned_char" || n == "vtktypeuint8") return same(ScalarType::uint8);
  if (n == "char" || n == "signed_char" || n == "vtktypeint8") return same(ScalarType::int8);
  if (n == "unsigned_short" || n == "vtktypeuint16") return same(ScalarType::uint16);
  if (n == "short" || n == "vtktypeint16") return same(ScalarType::int16);
  if (n == "unsigned_int" || n == "vtktypeuint32") return same(ScalarType::uint32);
  if (n == "int" || n == "vtktypeint32") return same(ScalarType::int32);
  if (n == "vtkidtype") return LegacyType{ScalarType::int64, ScalarType::int32};
  if (n == "unsigned_long" || n == "vtktypeuint64") return same(ScalarType::uint64);
  if (n == "long" || n == "vtktypeint64") return same(ScalarType::int64);
  if (n == "float" || n == "vtktypefloat32") return same(ScalarType::float32);
  if (n == "double" || n == "vtktypefloat64") return same(ScalarType::float64);
  return std::nullopt;
}

class LegacyReader {
 public:
  explicit LegacyReader(std::string content) : content_(std::move(content)), text_(content_) {}

  LoadedMesh read() {
    read_header();
    while (true) {
      const std::vector<std::string_view> line = next_line();
      if (line.empty()) break;
      section(line);
    }
    return build();
  }

 private:
  struct RawField {
    std::string name;
    Association association;
    DataArray data;
  };

  std::string content_;
  std::string_view text_;
  std::size_t pos_ = 0;
  std::int64_t line_no_ = 0;
  bool binary_ = false;
  std::string dataset_;
  std::optional<Association> attribute_;
  std::int64_t attribute_count_ = 0;
  std::optional<std::int64_t> point_data_count_, cell_data_count_;  // as POINT_DATA / CELL_DATA declare

  std::optional<DataArray> points_;
  std::optional<DataArray> cells_legacy_;  // "n id id ..." records
  std::optional<DataArray> offsets_, connectivity_, cell_types_;
  std::int64_t cells_declared_ = -1;
  GridDims dims_{0, 0, 0};
  std::array<double, 3> origin_{0, 0, 0}, spacing_{1, 1, 1};
  std::optional<DataArray> axes_[3];
  std::vector<RawField> fields_;
  std::vector<std::string> notes_;

  [[noreturn]] void error_here(const std::string& message, Code code = Code::io_error) const {
    fail(code, cat("line ", line_no_, ": ", message));
  }

  // Raw text line (without the newline); false at the end.
  bool raw_line(std::string_view& out) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    out = text_.substr(pos_, stop - pos_);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos_ = stop == text_.size() ? stop : stop + 1;
    ++line_no_;
    return true;
  }

  // Tokens of the next non-blank line; empty at the end of the file.
  std::vector<std::string_view> next_line() {
    std::string_view line;
    while (raw_line(line)) {
      Tokenizer tok(line);
      std::vector<std::string_view> tokens;
      for (auto t = tok.next(); !t.empty(); t = tok.next()) tokens.push_back(t);
      if (!tokens.empty()) return tokens;
    }
    return {};
  }

  // Whether the next non-blank text starts with `keyword` (case-insensitive); in BINARY files
  // only the very next line is looked at, since data follow it directly.
  bool next_starts_with(std::string_view keyword) const {
    std::size_t p = pos_;
    if (!binary_) {
      while (p < text_.size() && std::isspace(static_cast<unsigned char>(text_[p]))) ++p;
    }
    if (text_.size() - p < keyword.size()) return false;
    return lower(text_.substr(p, keyword.size())) == keyword;
  }

  void read_header() {
    std::string_view line;
    if (!raw_line(line) || line.find("vtk DataFile Version") == std::string_view::npos) {
      error_here("not a legacy VTK file (no '# vtk DataFile Version' header)");
    }
    if (!raw_line(line)) error_here("missing title line");
    const std::vector<std::string_view> mode = next_line();
    if (mode.size() != 1) error_here("expected ASCII or BINARY");
    const std::string m = lower(mode[0]);
    if (m == "binary") binary_ = true;
    else if (m != "ascii") error_here(cat("expected ASCII or BINARY, found '", mode[0], "'"));
  }

  std::int64_t integer(std::string_view token, std::string_view what) const {
    std::int64_t v = 0;
    if (!parse_number(token, v) || v < 0) error_here(cat(what, ": '", token, "' is not a count"));
    return v;
  }
  double real(std::string_view token, std::string_view what) const {
    double v = 0;
    if (!parse_number(token, v)) error_here(cat(what, ": '", token, "' is not a number"));
    return v;
  }
  void need(const std::vector<std::string_view>& line, std::size_t n, std::string_view form) const {
    if (line.size() < n) error_here(cat("expected '", form, "'"));
  }

  // Reads `tuples` x `components` values of the named legacy type.
  DataArray values(std::string_view type_name, std::int64_t tuples, int components, const std::string& what) {
    const auto legacy = legacy_type(type_name);
    if (!legacy) error_here(cat(what, ": data type '", type_name, "' is not supported"), Code::unsupported);
    const std::int64_t count = checked_product(tuples, components, 1, what);
    if (binary_) {
      const std::size_t size = scalar_size(legacy->binary);
      const std::int64_t bytes = checked_product(count, static_cast<std::int64_t>(size), 1, what);
      if (static_cast<std::size_t>(bytes) > text_.size() - pos_) {
        error_here(cat(what, ": ", count, " binary values need ", bytes, " bytes, ", text_.size() - pos_, " remain"));
      }
      DataArray out = DataArray::make(legacy->binary, components, tuples);
      std::memcpy(out.bytes.data(), text_.data() + pos_, static_cast<std::size_t>(bytes));
      swap_bytes(out.bytes.data(), static_cast<std::size_t>(count), size);  // legacy binary is big-endian
      pos_ += static_cast<std::size_t>(bytes);
      skip_binary_newline();
      return out;
    }
    if (static_cast<std::size_t>(count) > (text_.size() - pos_) / 2 + 1) {
      error_here(cat(what, ": ", count, " values declared, the rest of the file cannot hold them"));
    }
    const auto type = &legacy->ascii;
    DataArray out = DataArray::make(*type, components, tuples);
    Tokenizer tok(text_, pos_);
    const std::size_t size = scalar_size(*type);
    for (std::int64_t i = 0; i < count; ++i) {
      const std::string_view t = tok.next();
      if (t.empty()) error_here(cat(what, ": data end after ", i, " of ", count, " values"));
      std::byte* dst = out.bytes.data() + i * size;
      if (is_floating(*type)) {
        const double v = real(t, what);
        if (*type == ScalarType::float32) {
          const auto f = static_cast<float>(v);
          std::memcpy(dst, &f, 4);
        } else {
          std::memcpy(dst, &v, 8);
        }
      } else {
        std::int64_t v = 0;
        if (!parse_number(t, v)) {
          // Some writers put integral values like "4.0" in integer arrays. The range test comes
          // first: converting a double beyond int64 (or NaN) is undefined.
          const double d = real(t, what);
          if (!(d >= -0x1p63 && d < 0x1p63) || std::trunc(d) != d) error_here(cat(what, ": '", t, "' is not an integer"));
          v = static_cast<std::int64_t>(d);
        }
        switch (*type) {
          case ScalarType::int8: { const auto x = static_cast<std::int8_t>(v); std::memcpy(dst, &x, 1); break; }
          case ScalarType::uint8: { const auto x = static_cast<std::uint8_t>(v); std::memcpy(dst, &x, 1); break; }
          case ScalarType::int16: { const auto x = static_cast<std::int16_t>(v); std::memcpy(dst, &x, 2); break; }
          case ScalarType::uint16: { const auto x = static_cast<std::uint16_t>(v); std::memcpy(dst, &x, 2); break; }
          case ScalarType::int32: { const auto x = static_cast<std::int32_t>(v); std::memcpy(dst, &x, 4); break; }
          case ScalarType::uint32: { const auto x = static_cast<std::uint32_t>(v); std::memcpy(dst, &x, 4); break; }
          case ScalarType::int64: std::memcpy(dst, &v, 8); break;
          case ScalarType::uint64: { const auto x = static_cast<std::uint64_t>(v); std::memcpy(dst, &x, 8); break; }
          case ScalarType::float32:
          case ScalarType::float64: break;
        }
      }
    }
    pos_ = tok.position();
    return out;
  }

  // Binary values of the given raw byte count that are not kept (lookup tables, strings).
  void skip_values(std::int64_t count, std::size_t binary_size, const std::string& what) {
    if (binary_) {
      const std::int64_t bytes = checked_product(count, static_cast<std::int64_t>(binary_size), 1, what);
      if (static_cast<std::size_t>(bytes) > text_.size() - pos_) {
        error_here(cat(what, ": ", bytes, " binary bytes declared, ", text_.size() - pos_, " remain"));
      }
      pos_ += static_cast<std::size_t>(bytes);
      skip_binary_newline();
      return;
    }
    Tokenizer tok(text_, pos_);
    for (std::int64_t i = 0; i < count; ++i) {
      if (tok.next().empty()) error_here(cat(what, ": data end after ", i, " of ", count, " values"));
    }
    pos_ = tok.position();
  }

  // VTK ends binary data with a newline before the next keyword. Consuming it here lets
  // next_starts_with() see a keyword that directly follows (METADATA after an array).
  void skip_binary_newline() {
    if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
  }

  // VTK 5.x may follow an array with a METADATA block that ends at a blank line.
  void skip_metadata() {
    if (!next_starts_with("metadata")) return;
    std::string_view line;
    raw_line(line);
    while (raw_line(line)) {
      if (line.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  void add_attribute(const std::string& name, DataArray data) {
    if (!attribute_) {
      notes_.push_back(cat("skipped dataset field data array '", name, "'"));
      return;
    }
    fields_.push_back({name, *attribute_, std::move(data)});
  }

  void require_attribute_section(std::string_view keyword) const {
    if (!attribute_) error_here(cat(keyword, " outside POINT_DATA / CELL_DATA"));
  }

  void section(const std::vector<std::string_view>& line) {
    const std::string kw = lower(line[0]);
    if (kw == "dataset") {
      need(line, 2, "DATASET type");
      dataset_ = lower(line[1]);
      if (dataset_ != "unstructured_grid" && dataset_ != "structured_grid" && dataset_ != "structured_points" &&
          dataset_ != "rectilinear_grid") {
        error_here(cat("DATASET ", line[1], " is not a volume mesh pbvr reads (UNSTRUCTURED_GRID, STRUCTURED_GRID, STRUCTURED_POINTS, RECTILINEAR_GRID)"),
                   Code::unsupported);
      }
    } else if (kw == "points") {
      need(line, 3, "POINTS n type");
      points_ = values(line[2], integer(line[1], "POINTS"), 3, "POINTS");
      skip_metadata();
    } else if (kw == "cells") {
      need(line, 3, "CELLS n size");
      const std::int64_t n = integer(line[1], "CELLS"), size = integer(line[2], "CELLS");
      // The form is told by what follows, not by the version line: writers differ in both.
      if (next_starts_with("offsets")) {
        // VTK 5.1: CELLS nOffsets nConnectivity, then OFFSETS type / values, CONNECTIVITY type / values.
        const auto off = next_line();
        if (off.size() < 2) error_here("expected 'OFFSETS type' after CELLS");
        offsets_ = values(off[1], n, 1, "OFFSETS");
        require_integer_type(offsets_->type, "OFFSETS");
        const auto con = next_line();
        if (con.size() < 2 || lower(con[0]) != "connectivity") error_here("expected 'CONNECTIVITY type' after OFFSETS");
        connectivity_ = values(con[1], size, 1, "CONNECTIVITY");
        require_integer_type(connectivity_->type, "CONNECTIVITY");
        cells_declared_ = n > 0 ? n - 1 : 0;
      } else {
        cells_legacy_ = values("vtkIdType", size, 1, "CELLS");
        cells_declared_ = n;
      }
    } else if (kw == "cell_types") {
      need(line, 2, "CELL_TYPES n");
      cell_types_ = values("int", integer(line[1], "CELL_TYPES"), 1, "CELL_TYPES");
    } else if (kw == "dimensions") {
      need(line, 4, "DIMENSIONS nx ny nz");
      for (int a = 0; a < 3; ++a) dims_[a] = integer(line[1 + a], "DIMENSIONS");
    } else if (kw == "origin") {
      need(line, 4, "ORIGIN x y z");
      for (int a = 0; a < 3; ++a) origin_[a] = real(line[1 + a], "ORIGIN");
    } else if (kw == "spacing" || kw == "aspect_ratio") {
      need(line, 4, "SPACING sx sy sz");
      for (int a = 0; a < 3; ++a) spacing_[a] = real(line[1 + a], "SPACING");
    } else if (kw == "x_coordinates" || kw == "y_coordinates" || kw == "z_coordinates") {
      need(line, 3, cat(line[0], " n type"));
      axes_[kw[0] - 'x'] = values(line[2], integer(line[1], line[0]), 1, std::string(line[0]));
      skip_metadata();
    } else if (kw == "point_data" || kw == "cell_data") {
      need(line, 2, cat(line[0], " n"));
      attribute_ = kw == "point_data" ? Association::node : Association::cell;
      attribute_count_ = integer(line[1], line[0]);
      (kw == "point_data" ? point_data_count_ : cell_data_count_) = attribute_count_;
    } else if (kw == "scalars") {
      need(line, 3, "SCALARS name type [components]");
      require_attribute_section("SCALARS");
      const int components = line.size() > 3 ? static_cast<int>(integer(line[3], "SCALARS components")) : 1;
      if (components < 1 || components > 4) error_here(cat("SCALARS with ", components, " components"));
      if (next_starts_with("lookup_table")) next_line();
      add_attribute(decode_name(line[1]), values(line[2], attribute_count_, components, cat("SCALARS ", line[1])));
      skip_metadata();
    } else if (kw == "color_scalars") {
      need(line, 3, "COLOR_SCALARS name n");
      require_attribute_section("COLOR_SCALARS");
      const int n = static_cast<int>(integer(line[2], "COLOR_SCALARS"));
      if (n < 1 || n > 4) error_here(cat("COLOR_SCALARS with ", n, " values"));
      add_attribute(decode_name(line[1]), values(binary_ ? "unsigned_char" : "float", attribute_count_, n, "COLOR_SCALARS"));
    } else if (kw == "lookup_table") {
      need(line, 3, "LOOKUP_TABLE name size");
      skip_values(checked_product(integer(line[2], "LOOKUP_TABLE"), 4, 1, "LOOKUP_TABLE"), 1, "LOOKUP_TABLE");
    } else if (kw == "vectors" || kw == "normals") {
      need(line, 3, cat(line[0], " name type"));
      require_attribute_section(line[0]);
      add_attribute(decode_name(line[1]), values(line[2], attribute_count_, 3, cat(line[0], " ", line[1])));
      skip_metadata();
    } else if (kw == "texture_coordinates") {
      need(line, 4, "TEXTURE_COORDINATES name dim type");
      require_attribute_section("TEXTURE_COORDINATES");
      const int dim = static_cast<int>(integer(line[2], "TEXTURE_COORDINATES dim"));
      if (dim < 1 || dim > 3) error_here(cat("TEXTURE_COORDINATES of dimension ", dim));
      add_attribute(decode_name(line[1]), values(line[3], attribute_count_, dim, "TEXTURE_COORDINATES"));
      skip_metadata();
    } else if (kw == "tensors" || kw == "tensors6") {
      need(line, 3, cat(line[0], " name type"));
      require_attribute_section(line[0]);
      add_attribute(decode_name(line[1]), values(line[2], attribute_count_, kw == "tensors" ? 9 : 6, cat(line[0], " ", line[1])));
      skip_metadata();
    } else if (kw == "global_ids" || kw == "pedigree_ids") {
      need(line, 3, cat(line[0], " name type"));
      require_attribute_section(line[0]);
      add_attribute(decode_name(line[1]), values(line[2], attribute_count_, 1, cat(line[0], " ", line[1])));
      skip_metadata();
    } else if (kw == "field") {
      need(line, 3, "FIELD name arrays");
      const std::int64_t arrays = integer(line[2], "FIELD arrays");
      for (std::int64_t a = 0; a < arrays; ++a) {
        const auto header = next_line();
        if (header.size() < 4) error_here("expected 'name components tuples type' in FIELD");
        const std::string name = decode_name(header[0]);
        const std::int64_t components = integer(header[1], "FIELD components"), tuples = integer(header[2], "FIELD tuples");
        if (components < 1 || components > 1024) error_here(cat("FIELD array '", name, "' with ", components, " components"));
        if (!legacy_type(header[3])) {
          if (lower(header[3]) == "string" || lower(header[3]) == "bit") {
            error_here(cat("FIELD array '", name, "' of type ", header[3], " is not supported"), Code::unsupported);
          }
          error_here(cat("FIELD array '", name, "': data type '", header[3], "' is not supported"), Code::unsupported);
        }
        DataArray data = values(header[3], tuples, static_cast<int>(components), cat("FIELD array ", name));
        skip_metadata();
        if (attribute_ && tuples == attribute_count_) add_attribute(name, std::move(data));
        else notes_.push_back(cat("skipped field data array '", name, "' (", tuples, " tuples)"));
      }
    } else if (kw == "metadata") {
      std::string_view raw;
      while (raw_line(raw)) {
        if (raw.find_first_not_of(" \t\r") == std::string_view::npos) break;
      }
    } else {
      error_here(cat("unknown keyword '", line[0], "'"));
    }
  }

  DataArray take_points() {
    if (!points_) error_here("no POINTS section");
    DataArray p = std::move(*points_);
    if (is_floating(p.type)) return p;
    DataArray widened = DataArray::make(ScalarType::float64, 3, p.tuples);
    for (std::int64_t i = 0; i < p.tuples * 3; ++i) widened.data_as<double>()[i] = p.get(i / 3, static_cast<int>(i % 3));
    return widened;
  }

  Mesh build_unstructured() {
    Mesh mesh;
    mesh.points = take_points();
    const std::int64_t cells = cells_declared_ < 0 ? 0 : cells_declared_;
    // The attribute sections must count what POINTS and CELLS declare, or every array in them
    // would be dropped as the wrong size.
    if (point_data_count_ && *point_data_count_ != mesh.points.tuples) {
      fail(cat("POINT_DATA declares ", *point_data_count_, " values, POINTS has ", mesh.points.tuples));
    }
    if (cell_data_count_ && *cell_data_count_ != cells) {
      fail(cat("CELL_DATA declares ", *cell_data_count_, " values, CELLS has ", cells));
    }
    if (cells > 0 && !cell_types_) error_here("CELLS without CELL_TYPES");
    if (cell_types_ && cell_types_->tuples != cells) {
      error_here(cat("CELL_TYPES has ", cell_types_->tuples, " entries, CELLS declares ", cells, " cells"));
    }
    CellConverter converter;
    std::vector<std::int64_t> ids;
    const ArrayView types = cell_types_ ? cell_types_->component(0) : ArrayView{};
    if (cells_legacy_) {
      const ArrayView rec = cells_legacy_->component(0);
      std::int64_t p = 0;
      for (std::int64_t e = 0; e < cells; ++e) {
        if (p >= rec.count) error_here(cat("CELLS data end at cell ", e, " of ", cells));
        const std::int64_t n = rec.as_int(p++);
        if (n < 0 || n > rec.count - p) error_here(cat("cell ", e, " declares ", n, " nodes, beyond the CELLS data"));
        ids.resize(n);
        for (std::int64_t k = 0; k < n; ++k) ids[k] = rec.as_int(p++);
        converter.add(mesh, e, types.as_int(e), ids);
      }
      if (p != rec.count) error_here(cat("CELLS size ", rec.count, " does not match its ", cells, " cells (", p, " used)"));
    } else if (offsets_) {
      const ArrayView off = offsets_->component(0), con = connectivity_->component(0);
      // The cells' ends are the offsets after the leading 0.
      const bool native = off.count == cells + 1 && off.as_int(0) == 0 &&
                          converter.add_native(mesh, types, ArrayView{off.data + off.byte_stride(), off.type, cells, off.stride}, con);
      for (std::int64_t e = 0; e < cells && !native; ++e) {
        const std::int64_t start = off.as_int(e), end = off.as_int(e + 1);
        if (start < 0 || end < start || end > con.count) error_here(cat("cell ", e, ": offsets [", start, ", ", end, ") outside the connectivity"));
        ids.resize(end - start);
        for (std::int64_t k = start; k < end; ++k) ids[k - start] = con.as_int(k);
        converter.add(mesh, e, types.as_int(e), ids);
      }
    }
    converter.finish(mesh, notes_);
    add_fields(mesh, cells);
    return mesh;
  }

  void add_fields(Mesh& mesh, std::int64_t file_cells) {
    for (RawField& f : fields_) {
      const std::int64_t expected = f.association == Association::node ? mesh.node_count() : file_cells;
      if (f.data.tuples != expected) {
        error_here(cat(association_name(f.association), " field '", f.name, "' has ", f.data.tuples, " tuples, expected ", expected));
      }
      DataArray data = f.association == Association::cell ? map_cell_data(f.data, mesh) : std::move(f.data);
      mesh.fields.push_back({f.name, f.association, std::move(data)});
    }
  }

  // A structured dataset's node and cell counts follow from DIMENSIONS; the attribute sections
  // must agree with them before any grid is built, and for implicit grids (no POINTS) the
  // attributes are what vouches for the grid's size. (The sections are on different lines, so
  // the messages give none.)
  void check_grid_counts(std::int64_t nodes, std::int64_t cells, bool implicit) const {
    const std::string dims = cat("DIMENSIONS ", dims_[0], " x ", dims_[1], " x ", dims_[2]);
    if (point_data_count_ && *point_data_count_ != nodes) {
      fail(cat("POINT_DATA declares ", *point_data_count_, " values, ", dims, " has ", nodes, " nodes"));
    }
    if (cell_data_count_ && *cell_data_count_ != cells) {
      fail(cat("CELL_DATA declares ", *cell_data_count_, " values, ", dims, " has ", cells, " cells"));
    }
    if (implicit) check_implicit_grid(nodes, !fields_.empty(), dims);
  }

  LoadedMesh build() {
    if (dataset_.empty()) error_here("no DATASET");
    Mesh mesh;
    if (dataset_ == "unstructured_grid") {
      mesh = build_unstructured();
    } else {
      const std::int64_t nodes = checked_product(dims_[0], dims_[1], dims_[2], "DIMENSIONS");
      check_grid_counts(nodes, structured_cell_count(dims_), dataset_ != "structured_grid");
      DataArray points;
      if (dataset_ == "structured_grid") {
        points = take_points();
      } else if (dataset_ == "structured_points") {
        points = image_points(dims_, origin_, spacing_);
      } else {
        std::vector<double> axis[3];
        for (int a = 0; a < 3; ++a) {
          if (!axes_[a]) error_here(cat("RECTILINEAR_GRID without ", static_cast<char>('X' + a), "_COORDINATES"));
          if (axes_[a]->tuples != dims_[a]) error_here(cat(static_cast<char>('X' + a), "_COORDINATES has ", axes_[a]->tuples, " values, DIMENSIONS says ", dims_[a]));
          for (std::int64_t i = 0; i < axes_[a]->tuples; ++i) axis[a].push_back(axes_[a]->get(i, 0));
        }
        points = rectilinear_points(axis[0], axis[1], axis[2]);
      }
      auto grid = structured_mesh(dims_, std::move(points));
      if (!grid.ok()) error_here(grid.status().message, grid.status().code);
      mesh = std::move(grid).value();
      add_fields(mesh, mesh.cell_count());
    }
    LoadedMesh out{std::move(mesh), {}, std::move(notes_)};
    std::string upper = dataset_;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    out.format = cat("legacy VTK ", upper, binary_ ? " (binary)" : " (ascii)");
    return out;
  }
};

}  // namespace

Result<LoadedMesh> read_vtk_legacy(const std::filesystem::path& path) {
  return guarded(path.string(), [&]() -> Result<LoadedMesh> {
    auto content = read_file(path);
    if (!content.ok()) return content.status();
    LegacyReader reader(std::move(content).value());
    return reader.read();
  });
}

}  // namespace pbvr::core::io
