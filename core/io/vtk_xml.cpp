// VTK XML reader: UnstructuredGrid (.vtu), StructuredGrid (.vts), RectilinearGrid (.vtr),
// ImageData (.vti) and PUnstructuredGrid (.pvtu). Data arrays in ascii, inline base64 binary,
// appended raw or base64; UInt32 or UInt64 headers; uncompressed or vtkZLibDataCompressor;
// either byte order. (VTK's XML format documentation, "XML File Formats".)
#include "core/io/vtk_xml.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <pugixml.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include "core/io/cells.h"
#include "core/io/codec.h"
#include "core/io/parse.h"
#include "core/io/pieces.h"
#include "core/mesh/structured.h"

namespace pbvr::core::io {

namespace {

constexpr std::uint8_t kDuplicateCell = 1;  // vtkDataSetAttributes::DUPLICATECELL

std::string attr(const pugi::xml_node& node, const char* name) { return node.attribute(name).value(); }

std::int64_t int_attr(const pugi::xml_node& node, const char* name, std::int64_t fallback = -1) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) return fallback;
  std::int64_t v = 0;
  if (!parse_number(a.value(), v)) fail(cat("<", node.name(), "> attribute ", name, "=\"", a.value(), "\" is not an integer"));
  return v;
}

std::vector<double> numbers_attr(const pugi::xml_node& node, const char* name, std::size_t count) {
  Tokenizer tok(node.attribute(name).value());
  std::vector<double> out;
  for (std::string_view t = tok.next(); !t.empty(); t = tok.next()) {
    double v = 0;
    if (!parse_number(t, v)) fail(cat("<", node.name(), "> attribute ", name, ": '", t, "' is not a number"));
    out.push_back(v);
  }
  if (out.size() != count) fail(cat("<", node.name(), "> attribute ", name, " has ", out.size(), " values, expected ", count));
  return out;
}

// Parses ascii numbers of `type` into out (exactly out.tuples * components values).
void parse_ascii(std::string_view text, DataArray& out, const std::string& what) {
  Tokenizer tok(text);
  const std::int64_t total = out.tuples * out.components;
  const std::size_t size = scalar_size(out.type);
  for (std::int64_t i = 0; i < total; ++i) {
    const std::string_view t = tok.next();
    if (t.empty()) fail(cat(what, ": ascii data ends after ", i, " of ", total, " values"));
    std::byte* dst = out.bytes.data() + i * size;
    if (is_floating(out.type)) {
      double v = 0;
      if (!parse_number(t, v)) fail(cat(what, ": '", t, "' is not a number"));
      if (out.type == ScalarType::float32) {
        const auto f = static_cast<float>(v);
        std::memcpy(dst, &f, 4);
      } else {
        std::memcpy(dst, &v, 8);
      }
      continue;
    }
    std::int64_t v = 0;
    std::uint64_t u = 0;
    const bool is_signed = parse_number(t, v);
    if (!is_signed && !parse_number(t, u)) fail(cat(what, ": '", t, "' is not an integer"));
    auto store = [&](auto typed) {
      using T = decltype(typed);
      const bool fits = is_signed ? (v >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                     (v < 0 || static_cast<std::uint64_t>(v) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
                                  : u <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
      if (!fits) fail(cat(what, ": value ", t, " does not fit ", scalar_type_name(out.type)));
      const T x = is_signed ? static_cast<T>(v) : static_cast<T>(u);
      std::memcpy(dst, &x, sizeof(T));
    };
    switch (out.type) {
      case ScalarType::int8: store(std::int8_t{}); break;
      case ScalarType::uint8: store(std::uint8_t{}); break;
      case ScalarType::int16: store(std::int16_t{}); break;
      case ScalarType::uint16: store(std::uint16_t{}); break;
      case ScalarType::int32: store(std::int32_t{}); break;
      case ScalarType::uint32: store(std::uint32_t{}); break;
      case ScalarType::int64: store(std::int64_t{}); break;
      case ScalarType::uint64: store(std::uint64_t{}); break;
      case ScalarType::float32:
      case ScalarType::float64: break;
    }
  }
}

struct XmlFile {
  std::string path;
  std::string content;
  pugi::xml_document doc;
  pugi::xml_node root;          // <VTKFile>
  std::string_view appended;    // after the '_' of <AppendedData>
  bool appended_base64 = false;
  bool big_endian = false;
  std::size_t header_size = 4;  // UInt32 or UInt64
  bool zlib = false;

  void load(const std::filesystem::path& file) {
    path = file.string();
    auto bytes = read_file(file);
    if (!bytes.ok()) throw ParseError{bytes.status().code, bytes.status().message};
    content = std::move(bytes).value();
    // Appended raw data is not XML: parse the header part only and keep the data aside.
    std::string_view header = content;
    const std::size_t tag = content.find("<AppendedData");
    std::string tag_text;
    if (tag != std::string::npos) {
      const std::size_t close = content.find('>', tag);
      if (close == std::string::npos) fail("<AppendedData> tag is not closed");
      tag_text = content.substr(tag, close - tag + 1);
      std::size_t underscore = content.find('_', close);
      if (underscore == std::string::npos) fail("<AppendedData> has no '_' marking the start of its data");
      std::size_t end = content.rfind("</AppendedData>");
      if (end == std::string::npos || end < underscore) end = content.size();
      appended = std::string_view(content).substr(underscore + 1, end - underscore - 1);
      header = std::string_view(content).substr(0, tag);
    }
    std::string xml(header);
    if (tag != std::string::npos) xml += "</VTKFile>";
    const pugi::xml_parse_result parsed = doc.load_buffer(xml.data(), xml.size());
    if (!parsed) fail(cat("XML error at byte ", parsed.offset, ": ", parsed.description()));
    root = doc.child("VTKFile");
    if (!root) fail("not a VTK XML file (no <VTKFile> element)");
    if (!tag_text.empty()) {
      pugi::xml_document tag_doc;
      tag_text.insert(tag_text.size() - 1, "/");
      if (!tag_doc.load_string(tag_text.c_str())) fail("malformed <AppendedData> tag");
      const std::string encoding = tag_doc.child("AppendedData").attribute("encoding").value();
      if (encoding == "base64") appended_base64 = true;
      else if (encoding != "raw") fail(cat("<AppendedData> encoding '", encoding, "' is neither raw nor base64"));
    }
    const std::string order = attr(root, "byte_order");
    if (order == "BigEndian") big_endian = true;
    else if (!order.empty() && order != "LittleEndian") fail(cat("byte_order '", order, "' is unknown"));
    const std::string header_type = attr(root, "header_type");
    if (header_type == "UInt64") header_size = 8;
    else if (!header_type.empty() && header_type != "UInt32") fail(cat("header_type '", header_type, "' is neither UInt32 nor UInt64"));
    const std::string compressor = attr(root, "compressor");
    if (compressor == "vtkZLibDataCompressor") zlib = true;
    else if (!compressor.empty()) fail(Code::unsupported, cat("compressor '", compressor, "' is not supported (only vtkZLibDataCompressor)"));
  }

  std::uint64_t read_header_word(ByteStream& in, const std::string& what) const {
    std::byte word[8] = {};
    in.read(word, header_size, what);
    if (big_endian) swap_bytes(word, 1, header_size);
    if (header_size == 4) {
      std::uint32_t v = 0;
      std::memcpy(&v, word, 4);
      return v;
    }
    std::uint64_t v = 0;
    std::memcpy(&v, word, 8);
    return v;
  }

  // The sizes a binary array's header declares: one byte count, or zlib's block count, block
  // size, last block size and compressed block sizes (VTK's layout).
  struct BinaryLayout {
    bool zlib = false;
    std::uint64_t block_size = 0;
    std::uint64_t last_size = 0;        // 0: the last block is full
    std::vector<std::uint64_t> blocks;  // compressed size of each block
  };

  // Reads and checks the header of a binary array that must hold exactly `bytes` bytes: the sizes
  // must add up to it, and the data the header announces must fit in what the input still holds,
  // so the caller allocates only what the file can fill.
  BinaryLayout read_binary_header(ByteStream& in, std::uint64_t bytes, const std::string& what) const {
    BinaryLayout layout;
    if (!zlib) {
      const std::uint64_t declared = read_header_word(in, what);
      if (declared != bytes) fail(cat(what, ": header declares ", declared, " bytes, the array needs ", bytes));
      if (bytes > in.remaining_bound()) fail(cat(what, ": data end after at most ", in.remaining_bound(), " of ", bytes, " bytes"));
      return layout;
    }
    layout.zlib = true;
    const std::uint64_t blocks = read_header_word(in, what);
    layout.block_size = read_header_word(in, what);
    layout.last_size = read_header_word(in, what);
    if (blocks > in.remaining_bound() / header_size) fail(cat(what, ": header declares ", blocks, " zlib blocks, more than the data can hold"));
    if (blocks > 0 && (layout.block_size == 0 || layout.last_size > layout.block_size)) {
      fail(cat(what, ": inconsistent zlib header (block size ", layout.block_size, ", last block ", layout.last_size, ")"));
    }
    std::uint64_t total = 0;
    if (blocks > 0 && (__builtin_mul_overflow(blocks - 1, layout.block_size, &total) ||
                       __builtin_add_overflow(total, layout.last_size == 0 ? layout.block_size : layout.last_size, &total))) {
      fail(cat(what, ": zlib header sizes overflow"));
    }
    if (total != bytes) fail(cat(what, ": zlib header declares ", total, " uncompressed bytes, the array needs ", bytes));
    layout.blocks.resize(blocks);
    std::uint64_t compressed_total = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      layout.blocks[b] = read_header_word(in, what);
      if (__builtin_add_overflow(compressed_total, layout.blocks[b], &compressed_total)) fail(cat(what, ": zlib block sizes overflow"));
      if (raw_block_size(layout, b) / kMaxInflateRatio > layout.blocks[b]) {
        fail(cat(what, ": zlib block ", b, " of ", layout.blocks[b], " bytes cannot inflate to the ", raw_block_size(layout, b),
                 " bytes the header declares"));
      }
    }
    if (compressed_total > in.remaining_bound()) {
      fail(cat(what, ": zlib blocks declare ", compressed_total, " compressed bytes, only ", in.remaining_bound(), " remain"));
    }
    return layout;
  }

  static std::uint64_t raw_block_size(const BinaryLayout& layout, std::uint64_t b) {
    return b + 1 == layout.blocks.size() && layout.last_size != 0 ? layout.last_size : layout.block_size;
  }

  // Reads the data the header announced into out (`bytes` bytes).
  void read_binary_data(ByteStream& in, const BinaryLayout& layout, std::byte* out, std::size_t bytes, const std::string& what) const {
    if (!layout.zlib) {
      in.read(out, bytes, what);
      return;
    }
    // The compressed blocks in one read (the header has bounded their total by the input), then
    // inflated in parallel: block b inflates to [b block_size, + its raw size) of out.
    std::vector<std::size_t> starts(layout.blocks.size() + 1, 0);
    for (std::size_t b = 0; b < layout.blocks.size(); ++b) starts[b + 1] = starts[b] + layout.blocks[b];
    std::vector<std::byte> compressed(starts.back());
    if (!compressed.empty()) in.read(compressed.data(), compressed.size(), what);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, layout.blocks.size(), 1), [&](const auto& range) {
      for (std::size_t b = range.begin(); b != range.end(); ++b) {
        inflate_exact(compressed.data() + starts[b], layout.blocks[b], out + b * layout.block_size, raw_block_size(layout, b),
                      cat(what, ": zlib block ", b));
      }
    });
  }

  // Reads a <DataArray> of `tuples` tuples. `components` < 0 accepts the file's count.
  DataArray read_array(const pugi::xml_node& node, std::int64_t tuples, int components, const std::string& what) const {
    const std::string type_name = attr(node, "type");
    const auto type = scalar_type_from_name(type_name);
    if (!type) fail(Code::unsupported, cat(what, ": data type '", type_name, "' is not supported"));
    const std::int64_t file_components = int_attr(node, "NumberOfComponents", 1);
    if (file_components < 1 || file_components > 1024) fail(cat(what, ": NumberOfComponents=", file_components, " is out of range"));
    if (components >= 0 && file_components != components) {
      fail(cat(what, ": has ", file_components, " components, expected ", components));
    }
    const std::int64_t declared_tuples = int_attr(node, "NumberOfTuples", tuples);
    if (declared_tuples != tuples) fail(cat(what, ": NumberOfTuples=", declared_tuples, ", expected ", tuples));
    const std::int64_t values = checked_product(tuples, file_components, 1, what);
    const std::int64_t bytes = checked_product(values, static_cast<std::int64_t>(scalar_size(*type)), 1, what);
    const std::string format = attr(node, "format");

    // Every encoding needs some minimum of input per value: ascii two characters, raw its size,
    // zlib at least 1/kMaxInflateRatio of it. A count the input cannot hold fails here, before
    // anything is allocated.
    auto check_bound = [&](std::size_t bound) {
      if (static_cast<std::uint64_t>(bytes) > bound) {
        fail(cat(what, ": ", tuples, " tuples need ", bytes, " bytes, the file holds at most ", bound));
      }
    };
    auto make = [&] { return DataArray::make(*type, static_cast<int>(file_components), tuples); };
    if (format == "ascii") {
      const std::string_view text = node.child_value();
      check_bound(static_cast<std::size_t>(text.size() / 2 + 1) * scalar_size(*type));
      DataArray out = make();
      parse_ascii(text, out, what);
      return out;
    }
    ByteStream in = ByteStream::raw({});
    if (format == "binary") {
      in = ByteStream::base64(node.child_value());
    } else if (format == "appended") {
      const std::int64_t offset = int_attr(node, "offset");
      if (offset < 0 || static_cast<std::size_t>(offset) > appended.size()) {
        fail(cat(what, ": appended offset ", offset, " outside the ", appended.size(), "-byte appended data"));
      }
      in = appended_base64 ? ByteStream::base64(appended.substr(offset)) : ByteStream::raw(appended.substr(offset));
    } else {
      fail(cat(what, ": format '", format, "' is not ascii, binary or appended"));
    }
    check_bound(zlib ? in.remaining_bound() * kMaxInflateRatio + 4096 : in.remaining_bound());
    const BinaryLayout layout = read_binary_header(in, static_cast<std::uint64_t>(bytes), what);
    DataArray out = make();
    read_binary_data(in, layout, out.bytes.data(), out.bytes.size(), what);
    if (big_endian) swap_bytes(out.bytes.data(), static_cast<std::size_t>(values), scalar_size(*type));
    return out;
  }
};

// Points stored as integers are widened to float64; float32 and float64 stay as they are.
DataArray floating_points(DataArray points) {
  if (is_floating(points.type)) return points;
  DataArray widened = DataArray::make(ScalarType::float64, 3, points.tuples);
  for (std::int64_t i = 0; i < points.tuples * 3; ++i) widened.data_as<double>()[i] = points.get(i / 3, static_cast<int>(i % 3));
  return widened;
}

pugi::xml_node find_array(const pugi::xml_node& parent, const char* name) {
  for (pugi::xml_node a : parent.children("DataArray")) {
    if (std::strcmp(a.attribute("Name").value(), name) == 0) return a;
  }
  return {};
}

// Point or cell data of a piece, read before they are attached to the mesh (for implicit grids,
// they are what vouches for the grid's size).
struct Attributes {
  std::vector<Field> fields;
  std::optional<DataArray> ghosts;  // vtkGhostType cell data

  bool empty() const { return fields.empty() && !ghosts; }
};

// Every DataArray becomes a field; vtkGhostType cell data become the ghost marks. Arrays of
// unsupported types are skipped with a note.
Attributes read_attributes(const XmlFile& f, const pugi::xml_node& data, Association association, std::int64_t tuples,
                           std::vector<std::string>& notes) {
  Attributes out;
  if (!data) return out;
  for (pugi::xml_node a : data.children("DataArray")) {
    const std::string name = attr(a, "Name");
    const std::string what = cat(association_name(association), " data array '", name, "'");
    if (!scalar_type_from_name(attr(a, "type"))) {
      notes.push_back(cat("skipped ", what, " of type ", attr(a, "type")));
      continue;
    }
    DataArray values = f.read_array(a, tuples, -1, what);
    if (name == "vtkGhostType") {
      require_integer_type(values.type, what);
      if (association == Association::cell) out.ghosts = std::move(values);
      continue;
    }
    out.fields.push_back({name, association, std::move(values)});
  }
  return out;
}

// Adds attributes read for the file's nodes or cells to the mesh; cell data follow the cell
// conversion.
void attach(Attributes attributes, Mesh& mesh) {
  for (Field& field : attributes.fields) {
    if (field.association == Association::cell) field.data = map_cell_data(field.data, mesh);
    mesh.fields.push_back(std::move(field));
  }
  if (attributes.ghosts) {
    const DataArray mapped = map_cell_data(*attributes.ghosts, mesh);
    mesh.ghost_cells.resize(mapped.tuples);
    for (std::int64_t e = 0; e < mapped.tuples; ++e) mesh.ghost_cells[e] = static_cast<std::uint8_t>(mapped.component(0).as_int(e));
  }
}

Mesh read_unstructured_piece(const XmlFile& f, const pugi::xml_node& piece, std::vector<std::string>& notes) {
  const std::int64_t points = int_attr(piece, "NumberOfPoints");
  const std::int64_t cells = int_attr(piece, "NumberOfCells");
  if (points < 0 || cells < 0) fail("<Piece> needs NumberOfPoints and NumberOfCells >= 0");
  Mesh mesh;
  const pugi::xml_node p = piece.child("Points").child("DataArray");
  if (points > 0 && !p) fail("<Points> has no <DataArray>");
  mesh.points = points > 0 ? floating_points(f.read_array(p, points, 3, "Points")) : DataArray::make(ScalarType::float32, 3, 0);
  const pugi::xml_node c = piece.child("Cells");
  if (cells > 0) {
    if (!c) fail("<Piece> has cells but no <Cells>");
    if (find_array(c, "faces")) fail(Code::unsupported, "polyhedron cells (faces/faceoffsets arrays) are not supported");
    const pugi::xml_node conn_node = find_array(c, "connectivity"), off_node = find_array(c, "offsets"),
                         types_node = find_array(c, "types");
    if (!conn_node || !off_node || !types_node) fail("<Cells> needs connectivity, offsets and types arrays");
    const DataArray offsets = f.read_array(off_node, cells, 1, "cell offsets");
    const DataArray types = f.read_array(types_node, cells, 1, "cell types");
    require_integer_type(offsets.type, "cell offsets");
    require_integer_type(types.type, "cell types");
    const ArrayView off_view = offsets.component(0), type_view = types.component(0);
    // Offsets (each cell's end in the connectivity) come before the connectivity they index:
    // they must not decrease, and the last one is its size, checked against the file next.
    std::int64_t conn_size = 0;
    for (std::int64_t e = 0; e < cells; ++e) {
      const std::int64_t end = off_view.as_int(e);
      if (end < conn_size) {
        fail(cat("cell ", e, " (", vtk_cell_type_name(type_view.as_int(e)), "): offset ", end, " is less than the previous offset ",
                 conn_size, " (offsets must not decrease)"));
      }
      conn_size = end;
    }
    const DataArray conn = f.read_array(conn_node, conn_size, 1, "cell connectivity");
    require_integer_type(conn.type, "cell connectivity");
    CellConverter converter;
    std::vector<std::int64_t> ids;
    std::int64_t start = 0;
    const ArrayView conn_view = conn.component(0);
    const bool native = converter.add_native(mesh, type_view, off_view, conn_view);
    if (!native) {
      mesh.cell_types.reserve(cells);
      mesh.connectivity.reserve(conn_size);
    }
    for (std::int64_t e = 0; e < cells && !native; ++e) {
      const std::int64_t end = off_view.as_int(e);
      ids.resize(end - start);
      for (std::int64_t k = start; k < end; ++k) ids[k - start] = conn_view.as_int(k);
      converter.add(mesh, e, type_view.as_int(e), ids);
      start = end;
    }
    converter.finish(mesh, notes);
  }
  attach(read_attributes(f, piece.child("PointData"), Association::node, points, notes), mesh);
  attach(read_attributes(f, piece.child("CellData"), Association::cell, cells, notes), mesh);
  return mesh;
}

GridDims extent_dims(const pugi::xml_node& piece) {
  const std::vector<double> e = numbers_attr(piece, "Extent", 6);
  GridDims dims{};
  for (int a = 0; a < 3; ++a) {
    const double n = e[2 * a + 1] - e[2 * a] + 1;
    if (!(n >= 1 && n < 1e9)) fail(cat("<Piece> Extent has ", n, " points along axis ", a));
    dims[a] = static_cast<std::int64_t>(n);
  }
  return dims;
}

Mesh read_structured_piece(const XmlFile& f, const std::string& type, const pugi::xml_node& grid,
                           const pugi::xml_node& piece, std::vector<std::string>& notes) {
  const GridDims dims = extent_dims(piece);
  const std::int64_t points = checked_product(dims[0], dims[1], dims[2], "Extent");
  // The data come first: for image and rectilinear grids they vouch for the grid's size.
  Attributes node_data = read_attributes(f, piece.child("PointData"), Association::node, points, notes);
  Attributes cell_data = read_attributes(f, piece.child("CellData"), Association::cell, structured_cell_count(dims), notes);
  DataArray coords;
  if (type == "StructuredGrid") {
    const pugi::xml_node p = piece.child("Points").child("DataArray");
    if (!p) fail("<Points> has no <DataArray>");
    coords = floating_points(f.read_array(p, points, 3, "Points"));
  } else if (type == "RectilinearGrid") {
    const pugi::xml_node c = piece.child("Coordinates");
    std::vector<double> axes[3];
    int a = 0;
    for (pugi::xml_node arr : c.children("DataArray")) {
      if (a == 3) break;
      const DataArray values = f.read_array(arr, dims[a], 1, cat("Coordinates[", a, "]"));
      for (std::int64_t i = 0; i < dims[a]; ++i) axes[a].push_back(values.get(i, 0));
      ++a;
    }
    if (a != 3) fail("<Coordinates> needs three DataArrays");
    check_implicit_grid(points, !node_data.empty() || !cell_data.empty(), "<Piece> Extent");
    coords = rectilinear_points(axes[0], axes[1], axes[2]);
  } else {  // ImageData
    const std::vector<double> origin = grid.attribute("Origin") ? numbers_attr(grid, "Origin", 3) : std::vector<double>{0, 0, 0};
    const std::vector<double> spacing = grid.attribute("Spacing") ? numbers_attr(grid, "Spacing", 3) : std::vector<double>{1, 1, 1};
    const std::vector<double> extent = numbers_attr(piece, "Extent", 6);
    const std::vector<double> d = grid.attribute("Direction") ? numbers_attr(grid, "Direction", 9) : std::vector<double>{};
    const std::array<double, 3> o = {origin[0] + extent[0] * spacing[0], origin[1] + extent[2] * spacing[1],
                                     origin[2] + extent[4] * spacing[2]};
    check_implicit_grid(points, !node_data.empty() || !cell_data.empty(), "<Piece> Extent");
    coords = image_points(dims, o, {spacing[0], spacing[1], spacing[2]});
    if (!d.empty()) {
      // x = origin + D * (index * spacing): apply D about the origin.
      double* p = coords.data_as<double>();
      for (std::int64_t i = 0; i < points; ++i, p += 3) {
        const double l[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
        for (int r = 0; r < 3; ++r) p[r] = origin[r] + d[3 * r] * l[0] + d[3 * r + 1] * l[1] + d[3 * r + 2] * l[2];
      }
    }
  }
  auto built = structured_mesh(dims, std::move(coords));
  if (!built.ok()) fail(built.status().code, built.status().message);
  Mesh mesh = std::move(built).value();
  attach(std::move(node_data), mesh);
  attach(std::move(cell_data), mesh);
  return mesh;
}

LoadedMesh read_xml_dataset(const XmlFile& f) {
  const std::string type = attr(f.root, "type");
  LoadedMesh out;
  out.format = cat("VTK XML ", type);
  const pugi::xml_node grid = f.root.child(type.c_str());
  if (!grid) fail(cat("no <", type, "> element under <VTKFile type=\"", type, "\">"));
  std::vector<Mesh> pieces;
  std::vector<std::string> names;
  for (pugi::xml_node piece : grid.children("Piece")) {
    names.push_back(cat("Piece ", pieces.size()));
    if (type == "UnstructuredGrid") pieces.push_back(read_unstructured_piece(f, piece, out.notes));
    else pieces.push_back(read_structured_piece(f, type, grid, piece, out.notes));
  }
  if (pieces.empty()) fail(cat("<", type, "> has no <Piece>"));
  out.mesh = combine_pieces(std::move(pieces), names, false, out.notes);
  return out;
}

}  // namespace

Result<LoadedMesh> read_vtk_xml(const std::filesystem::path& path) {
  return guarded(path.string(), [&]() -> Result<LoadedMesh> {
    XmlFile f;
    f.load(path);
    const std::string type = attr(f.root, "type");
    if (type != "UnstructuredGrid" && type != "StructuredGrid" && type != "RectilinearGrid" && type != "ImageData") {
      fail(Code::unsupported, cat("VTK XML type '", type, "' is not a volume mesh pbvr reads (UnstructuredGrid, StructuredGrid, RectilinearGrid, ImageData)"));
    }
    return read_xml_dataset(f);
  });
}

Result<LoadedMesh> read_pvtu(const std::filesystem::path& path, const ReadOptions& options) {
  return guarded(path.string(), [&]() -> Result<LoadedMesh> {
    XmlFile f;
    f.load(path);
    if (attr(f.root, "type") != "PUnstructuredGrid") fail(cat("VTKFile type '", attr(f.root, "type"), "' is not PUnstructuredGrid"));
    const pugi::xml_node grid = f.root.child("PUnstructuredGrid");
    LoadedMesh out;
    out.format = "VTK XML PUnstructuredGrid";
    std::vector<Mesh> pieces;
    std::vector<std::string> names;
    std::vector<pugi::xml_node> listed;
    for (pugi::xml_node piece : grid.children("Piece")) listed.push_back(piece);
    const auto [first, last] = piece_share(listed.size(), options.part, options.parts);
    out.share = last - first < listed.size();
    for (std::size_t k = first; k < last; ++k) {
      const pugi::xml_node piece = listed[k];
      const std::string source = attr(piece, "Source");
      if (source.empty()) fail("<Piece> without a Source attribute");
      const std::filesystem::path piece_path = path.parent_path() / source;
      auto loaded = read_vtk_xml(piece_path);
      if (!loaded.ok()) throw ParseError{loaded.status().code, cat("piece ", source, ": ", loaded.status().message)};
      for (auto& note : loaded->notes) out.notes.push_back(cat(source, ": ", note));
      pieces.push_back(std::move(loaded->mesh));
      names.push_back(source);
    }
    if (pieces.empty()) fail("<PUnstructuredGrid> has no <Piece>");
    out.mesh = combine_pieces(std::move(pieces), names, true, out.notes);
    return out;
  });
}

Result<Series> read_pvd(const std::filesystem::path& path) {
  return guarded(path.string(), [&]() -> Result<Series> {
    XmlFile f;
    f.load(path);
    if (attr(f.root, "type") != "Collection") fail(cat("VTKFile type '", attr(f.root, "type"), "' is not Collection"));
    Series series;
    series.file = path;
    std::size_t index = 0;
    for (pugi::xml_node ds : f.root.child("Collection").children("DataSet")) {
      const std::string file = attr(ds, "file");
      if (file.empty()) fail(cat("<DataSet> ", index, " has no file attribute"));
      double time = static_cast<double>(index);
      // A NaN time would also break the sort below (it orders nothing).
      if (ds.attribute("timestep") && (!parse_number(attr(ds, "timestep"), time) || !std::isfinite(time))) {
        fail(cat("<DataSet> ", index, ": timestep '", attr(ds, "timestep"), "' is not a finite number"));
      }
      auto step = std::find_if(series.steps.begin(), series.steps.end(), [&](const SeriesStep& s) { return s.time == time; });
      if (step == series.steps.end()) {
        series.steps.push_back({time, {}});
        step = series.steps.end() - 1;
      }
      step->files.push_back(path.parent_path() / file);
      ++index;
    }
    if (series.steps.empty()) fail("the collection has no <DataSet>");
    std::stable_sort(series.steps.begin(), series.steps.end(), [](const SeriesStep& a, const SeriesStep& b) { return a.time < b.time; });
    return series;
  });
}

}  // namespace pbvr::core::io
