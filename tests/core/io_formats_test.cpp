// Reader tests over synthetic files: every VTK XML encoding, the structured XML grids, parallel
// pieces and time series, and legacy VTK in ASCII and BINARY. Each file is generated from a
// description by one of two generators (vtk_xml, legacy_vtk), so the mesh it must read to is
// known exactly: counts, cell types, node ids, coordinates and field values are compared with ==
// (every value written is exact in float32).
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/readers.h"
#include "core/mesh/validate.h"
#include "tests/core/test_util.h"

namespace pbvr::test {
namespace {

namespace io = core::io;
using core::Association;
using core::CellType;
using core::ScalarType;
using core::cat;

// ---------------------------------------------------------------------------------------------
// Values in any scalar type

// An array as the generators write it; values are converted to `type` on output.
struct Array {
  std::string name;
  ScalarType type = ScalarType::float64;
  int components = 1;
  std::vector<double> values;
};

// Calls f(T{}) with the C++ type of `type` (the library's own dispatch).
template <class F>
void with_type(ScalarType type, F&& f) {
  core::ArrayView{nullptr, type, 0, 0}.visit([&](auto span) { f(decltype(span[0]){}); });
}

std::string binary_values(ScalarType type, const std::vector<double>& values, bool big_endian) {
  std::string out;
  with_type(type, [&](auto zero) {
    using T = decltype(zero);
    for (double v : values) {
      const T x = static_cast<T>(v);
      char b[sizeof(T)];
      std::memcpy(b, &x, sizeof(T));
      if (big_endian) std::reverse(b, b + sizeof(T));
      out.append(b, sizeof(T));
    }
  });
  return out;
}

// Whitespace-separated text, `per_line` values to a line.
std::string text_values(ScalarType type, const std::vector<double>& values, int per_line) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out << (i % static_cast<std::size_t>(per_line) == 0 ? "\n" : " ");
    if (core::is_floating(type)) out << values[i];
    else out << static_cast<long long>(values[i]);
  }
  return out.str();
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t bits = 0;
    for (std::size_t k = 0; k < 3; ++k) bits = (bits << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(bits >> (18 - 6 * k)) & 63u] : '=';
  }
  return out;
}

std::string zlib_compress(std::string_view raw) {
  uLongf size = compressBound(raw.size());
  std::string out(size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                           raw.size(), Z_DEFAULT_COMPRESSION);
  EXPECT_EQ(rc, Z_OK);
  out.resize(size);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The VTK XML generator

enum class Encoding { ascii, binary, binary_split_header, appended_raw, appended_base64 };
enum class HeaderType { absent, uint32, uint64 };  // absent: no header_type attribute (UInt32)

struct XmlEncoding {
  Encoding encoding = Encoding::ascii;
  HeaderType header = HeaderType::uint32;
  bool big_endian = false;
  std::size_t zlib_block = 0;  // uncompressed bytes per vtkZLibDataCompressor block; 0: none
};

std::string encoding_name(const XmlEncoding& e) {
  static constexpr const char* kEncodings[] = {"ascii", "binary", "binary_split_header", "appended_raw", "appended_base64"};
  static constexpr const char* kHeaders[] = {"no_header_type", "UInt32", "UInt64"};
  std::string name = kEncodings[static_cast<int>(e.encoding)];
  if (e.encoding == Encoding::ascii) return name;
  name += cat("_", kHeaders[static_cast<int>(e.header)], e.big_endian ? "_BigEndian" : "_LittleEndian");
  if (e.zlib_block != 0) name += cat("_zlib", e.zlib_block);
  return name;
}

struct Section {
  std::string tag;  // Points, Cells, PointData, CellData, Coordinates
  std::vector<Array> arrays;
};
struct XmlPiece {
  std::string attributes;  // NumberOfPoints="..." or Extent="..."
  std::vector<Section> sections;
};

// Encodes data arrays; appended ones collect in the AppendedData block.
class XmlWriter {
 public:
  explicit XmlWriter(const XmlEncoding& encoding) : enc_(encoding) {}

  std::string data_array(const Array& a) {
    std::string element = cat("<DataArray type=\"", core::scalar_type_name(a.type), "\" Name=\"", a.name,
                              "\" NumberOfComponents=\"", a.components, "\"");
    if (enc_.encoding == Encoding::ascii) {
      return cat(element, " format=\"ascii\">\n", text_values(a.type, a.values, a.components), "\n</DataArray>\n");
    }
    std::string header, data;
    encode(a, header, data);
    switch (enc_.encoding) {
      case Encoding::binary: return cat(element, " format=\"binary\">\n", base64(header + data), "\n</DataArray>\n");
      case Encoding::binary_split_header:
        return cat(element, " format=\"binary\">\n", base64(header), base64(data), "\n</DataArray>\n");
      case Encoding::appended_raw:
      case Encoding::appended_base64: {
        element += cat(" format=\"appended\" offset=\"", appended_.size(), "\"/>\n");
        // VTK encodes the header and the data of an appended base64 array separately.
        appended_ += enc_.encoding == Encoding::appended_raw ? header + data : base64(header) + base64(data);
        return element;
      }
      case Encoding::ascii: break;
    }
    return element;
  }

  std::string file(std::string_view type, std::string_view grid_attributes, std::string_view body) const {
    std::string out = cat("<?xml version=\"1.0\"?>\n<VTKFile type=\"", type, "\" version=\"1.0\" byte_order=\"",
                          enc_.big_endian ? "BigEndian" : "LittleEndian", "\"");
    if (enc_.header == HeaderType::uint32) out += " header_type=\"UInt32\"";
    if (enc_.header == HeaderType::uint64) out += " header_type=\"UInt64\"";
    if (enc_.zlib_block != 0) out += " compressor=\"vtkZLibDataCompressor\"";
    out += cat(">\n<", type, " ", grid_attributes, ">\n", body, "</", type, ">\n");
    if (enc_.encoding == Encoding::appended_raw || enc_.encoding == Encoding::appended_base64) {
      out += cat("<AppendedData encoding=\"", enc_.encoding == Encoding::appended_raw ? "raw" : "base64", "\">\n   _",
                 appended_, "\n</AppendedData>\n");
    }
    return out + "</VTKFile>\n";
  }

 private:
  // The header words and the (possibly compressed) bytes of an array.
  void encode(const Array& a, std::string& header, std::string& data) const {
    const std::string raw = binary_values(a.type, a.values, enc_.big_endian);
    const ScalarType word = enc_.header == HeaderType::uint64 ? ScalarType::uint64 : ScalarType::uint32;
    std::vector<double> words;
    if (enc_.zlib_block == 0) {
      words = {static_cast<double>(raw.size())};
      data = raw;
    } else {
      // VTK's layout: block count, block size, size of the last block (0: full), compressed sizes.
      const std::size_t blocks = (raw.size() + enc_.zlib_block - 1) / enc_.zlib_block;
      words = {static_cast<double>(blocks), static_cast<double>(enc_.zlib_block),
               static_cast<double>(raw.size() % enc_.zlib_block)};
      for (std::size_t b = 0; b < blocks; ++b) {
        const std::string block = zlib_compress(std::string_view(raw).substr(b * enc_.zlib_block, enc_.zlib_block));
        words.push_back(static_cast<double>(block.size()));
        data += block;
      }
    }
    header = binary_values(word, words, enc_.big_endian);
  }

  XmlEncoding enc_;
  std::string appended_;
};

// One VTK XML file of any dataset type.
std::string vtk_xml(std::string_view type, std::string_view grid_attributes, const std::vector<XmlPiece>& pieces,
                    const XmlEncoding& encoding) {
  XmlWriter writer(encoding);
  std::string body;
  for (const XmlPiece& piece : pieces) {
    body += cat("<Piece ", piece.attributes, ">\n");
    for (const Section& section : piece.sections) {
      body += cat("<", section.tag, ">\n");
      for (const Array& a : section.arrays) body += writer.data_array(a);
      body += cat("</", section.tag, ">\n");
    }
    body += "</Piece>\n";
  }
  return writer.file(type, grid_attributes, body);
}

// ---------------------------------------------------------------------------------------------
// Unstructured meshes as written (file cells of any VTK type)

using Point = std::array<double, 3>;

struct FileCell {
  int vtk_type;
  std::vector<std::int64_t> nodes;
};

struct UnstructuredPiece {
  std::vector<Point> points;
  std::vector<FileCell> cells;
  std::vector<Array> point_data, cell_data;
};

std::vector<double> flatten(const std::vector<Point>& points) {
  std::vector<double> out;
  for (const Point& p : points) out.insert(out.end(), p.begin(), p.end());
  return out;
}

XmlPiece unstructured_xml_piece(const UnstructuredPiece& p, ScalarType point_type, ScalarType index_type) {
  Array connectivity{"connectivity", index_type, 1, {}}, offsets{"offsets", index_type, 1, {}},
      types{"types", ScalarType::uint8, 1, {}};
  for (const FileCell& c : p.cells) {
    connectivity.values.insert(connectivity.values.end(), c.nodes.begin(), c.nodes.end());
    offsets.values.push_back(static_cast<double>(connectivity.values.size()));
    types.values.push_back(c.vtk_type);
  }
  return {cat("NumberOfPoints=\"", p.points.size(), "\" NumberOfCells=\"", p.cells.size(), "\""),
          {{"PointData", p.point_data},
           {"CellData", p.cell_data},
           {"Points", {{"Points", point_type, 3, flatten(p.points)}}},
           {"Cells", {connectivity, offsets, types}}}};
}

std::string vtu(const std::vector<UnstructuredPiece>& pieces, const XmlEncoding& encoding,
                ScalarType point_type = ScalarType::float64, ScalarType index_type = ScalarType::int64) {
  std::vector<XmlPiece> xml;
  for (const UnstructuredPiece& p : pieces) xml.push_back(unstructured_xml_piece(p, point_type, index_type));
  return vtk_xml("UnstructuredGrid", "", xml, encoding);
}

// ---------------------------------------------------------------------------------------------
// The reference mesh: every conversion of core/io/cells.h, with point and cell fields

constexpr int kReferenceNodes = 28;

Point reference_point(std::int64_t i) {
  const auto x = static_cast<double>(i);
  return {0.5 * x, 0.25 * static_cast<double>(i % 3), -1.5 * static_cast<double>(i % 5)};
}

const std::vector<FileCell>& reference_file_cells() {
  static const std::vector<FileCell> kCells = {
      {10, {0, 1, 2, 3}},                                 // 0 tetra
      {12, {4, 5, 6, 7, 8, 9, 10, 11}},                   // 1 hexahedron
      {8, {12, 13, 14, 15}},                              // 2 pixel
      {11, {16, 17, 18, 19, 20, 21, 22, 23}},             // 3 voxel
      {6, {0, 1, 2, 3, 4}},                               // 4 triangle strip
      {7, {5, 6, 7, 8, 9}},                               // 5 polygon
      {4, {10, 11, 12, 13}},                              // 6 poly_line
      {1, {14}},                                          // 7 vertex
      {24, {24, 25, 26, 27, 0, 1, 2, 3, 4, 5}},           // 8 quadratic tetra
      {15, {15, 16, 17, 18, 19, 20, 21, 22, 23, 24}},     // 9 pentagonal prism
      {13, {0, 1, 2, 3, 4, 5}},                           // 10 wedge
      {14, {6, 7, 8, 9, 10}},                             // 11 pyramid
  };
  return kCells;
}

struct ExpectedCell {
  CellType type;
  std::vector<std::int64_t> nodes;
  std::int64_t file_cell;
};

// What the file cells above become (core/io/cells.h): pixel and voxel re-ordered, the strip,
// polygon and poly-line split, the vertex dropped, the quadratic tetra linearised on its
// corners, the pentagonal prism split into 3 wedges (fan of the base, each triangle reversed).
const std::vector<ExpectedCell>& reference_cells() {
  static const std::vector<ExpectedCell> kCells = {
      {CellType::tetra, {0, 1, 2, 3}, 0},
      {CellType::hexahedron, {4, 5, 6, 7, 8, 9, 10, 11}, 1},
      {CellType::quad, {12, 13, 15, 14}, 2},
      {CellType::hexahedron, {16, 17, 19, 18, 20, 21, 23, 22}, 3},
      {CellType::triangle, {0, 1, 2}, 4},
      {CellType::triangle, {2, 1, 3}, 4},
      {CellType::triangle, {2, 3, 4}, 4},
      {CellType::triangle, {5, 6, 7}, 5},
      {CellType::triangle, {5, 7, 8}, 5},
      {CellType::triangle, {5, 8, 9}, 5},
      {CellType::line, {10, 11}, 6},
      {CellType::line, {11, 12}, 6},
      {CellType::line, {12, 13}, 6},
      {CellType::tetra, {24, 25, 26, 27}, 8},
      {CellType::wedge, {15, 17, 16, 20, 22, 21}, 9},
      {CellType::wedge, {15, 18, 17, 20, 23, 22}, 9},
      {CellType::wedge, {15, 19, 18, 20, 24, 23}, 9},
      {CellType::wedge, {0, 1, 2, 3, 4, 5}, 10},
      {CellType::pyramid, {6, 7, 8, 9, 10}, 11},
  };
  return kCells;
}

// Tuple t of a test field: distinct, float32-exact values per component.
std::vector<double> field_values(std::int64_t tuples, int components, double scale, double offset) {
  std::vector<double> out;
  for (std::int64_t t = 0; t < tuples; ++t) {
    for (int c = 0; c < components; ++c) out.push_back(offset + scale * static_cast<double>(t) + 0.25 * c);
  }
  return out;
}

UnstructuredPiece reference_piece() {
  UnstructuredPiece p;
  for (std::int64_t i = 0; i < kReferenceNodes; ++i) p.points.push_back(reference_point(i));
  p.cells = reference_file_cells();
  const auto cells = static_cast<std::int64_t>(p.cells.size());
  p.point_data = {{"velocity", ScalarType::float64, 3, field_values(kReferenceNodes, 3, 1.5, -4)},
                  {"temperature", ScalarType::float32, 1, field_values(kReferenceNodes, 1, 0.25, 1)}};
  p.cell_data = {{"flux", ScalarType::float64, 3, field_values(cells, 3, -2, 10)},
                 {"material", ScalarType::int32, 1, field_values(cells, 1, 1, 100)}};
  return p;
}

// ---------------------------------------------------------------------------------------------
// Checks

std::vector<std::int64_t> nodes_of(const core::Mesh& m, std::int64_t cell) {
  return {m.connectivity.begin() + m.offsets[cell], m.connectivity.begin() + m.offsets[cell + 1]};
}

void expect_points(const core::Mesh& m, const std::vector<Point>& points) {
  ASSERT_EQ(m.node_count(), static_cast<std::int64_t>(points.size()));
  for (std::int64_t i = 0; i < m.node_count(); ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m.points.get(i, c), points[i][c]) << "node " << i << " component " << c;
  }
}

void expect_cells(const core::Mesh& m, const std::vector<ExpectedCell>& cells) {
  ASSERT_EQ(m.cell_count(), static_cast<std::int64_t>(cells.size()));
  for (std::int64_t e = 0; e < m.cell_count(); ++e) {
    EXPECT_EQ(m.cell_types[e], cells[e].type) << "cell " << e;
    EXPECT_EQ(nodes_of(m, e), cells[e].nodes) << "cell " << e;
  }
}

// The field `name` holds `written` (one tuple per file node or cell), tuple t of the mesh taking
// written tuple source[t] (identity when source is empty).
void expect_field(const core::Mesh& m, const std::string& name, Association association, const Array& written,
                  const std::vector<std::int64_t>& source = {}) {
  const core::Field* f = m.find_field(name);
  ASSERT_NE(f, nullptr) << "no field '" << name << "'";
  EXPECT_EQ(f->association, association) << name;
  EXPECT_EQ(f->data.type, written.type) << name;
  ASSERT_EQ(f->data.components, written.components) << name;
  const std::int64_t expected_tuples =
      source.empty() ? static_cast<std::int64_t>(written.values.size()) / written.components : static_cast<std::int64_t>(source.size());
  ASSERT_EQ(f->data.tuples, expected_tuples) << name;
  for (std::int64_t t = 0; t < f->data.tuples; ++t) {
    const std::int64_t from = source.empty() ? t : source[t];
    for (int c = 0; c < written.components; ++c) {
      EXPECT_EQ(f->data.get(t, c), written.values[from * written.components + c]) << name << " tuple " << t << " component " << c;
    }
  }
}

std::vector<std::int64_t> reference_sources() {
  std::vector<std::int64_t> out;
  for (const ExpectedCell& c : reference_cells()) out.push_back(c.file_cell);
  return out;
}

void expect_reference_mesh(const io::LoadedMesh& loaded, ScalarType point_type) {
  const core::Mesh& m = loaded.mesh;
  const UnstructuredPiece written = reference_piece();
  EXPECT_EQ(m.points.type, point_type);
  expect_points(m, written.points);
  expect_cells(m, reference_cells());
  EXPECT_EQ(m.source_cells, reference_sources());
  for (const Array& a : written.point_data) expect_field(m, a.name, Association::node, a);
  for (const Array& a : written.cell_data) expect_field(m, a.name, Association::cell, a, reference_sources());
  const auto has_note = [&](std::string_view text) {
    return std::any_of(loaded.notes.begin(), loaded.notes.end(), [&](const std::string& n) { return n.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has_note("vertex")) << "the dropped vertex is reported";
  EXPECT_TRUE(has_note("pentagonal_prism")) << "the split prism is reported";
}

io::LoadedMesh read_ok(const std::filesystem::path& path) {
  auto loaded = io::read_mesh(path);
  EXPECT_TRUE(loaded.ok()) << loaded.status().message;
  if (!loaded.ok()) return {};
  EXPECT_TRUE(core::validate(loaded->mesh.view(), path.string()).ok());
  return std::move(loaded).value();
}

// ---------------------------------------------------------------------------------------------
// VTK XML UnstructuredGrid in every encoding

std::vector<XmlEncoding> all_xml_encodings() {
  std::vector<XmlEncoding> out = {{Encoding::ascii, HeaderType::uint32, false, 0}};
  for (Encoding e : {Encoding::binary, Encoding::binary_split_header, Encoding::appended_raw, Encoding::appended_base64}) {
    for (HeaderType h : {HeaderType::absent, HeaderType::uint32, HeaderType::uint64}) {
      for (bool big : {false, true}) {
        // Uncompressed; one zlib block (larger than any array); 40-byte blocks, so arrays span
        // several blocks and the last one is partial (or, for some arrays, exactly full).
        for (std::size_t block : {std::size_t{0}, std::size_t{1} << 16, std::size_t{40}}) out.push_back({e, h, big, block});
      }
    }
  }
  return out;
}

class IoFormatsVtuEncoding : public ::testing::TestWithParam<XmlEncoding> {};

TEST_P(IoFormatsVtuEncoding, ReadsReferenceMeshForEveryPointAndIndexType) {
  TempDir dir;
  for (ScalarType point_type : {ScalarType::float32, ScalarType::float64}) {
    for (ScalarType index_type : {ScalarType::int32, ScalarType::int64}) {
      SCOPED_TRACE(cat("points ", core::scalar_type_name(point_type), ", connectivity and offsets ", core::scalar_type_name(index_type)));
      const auto path = dir / cat("mesh_", core::scalar_type_name(point_type), "_", core::scalar_type_name(index_type), ".vtu");
      write_text(path, vtu({reference_piece()}, GetParam(), point_type, index_type));
      expect_reference_mesh(read_ok(path), point_type);
    }
  }
}

std::string xml_case_name(const ::testing::TestParamInfo<XmlEncoding>& param) { return encoding_name(param.param); }

INSTANTIATE_TEST_SUITE_P(IoFormatsXml, IoFormatsVtuEncoding, ::testing::ValuesIn(all_xml_encodings()), xml_case_name);

// Two pieces of one .vtu become one mesh: the second piece's node ids are offset by the first
// piece's node count, and fields are concatenated.
TEST(IoFormatsVtu, MultiPieceFileIsCombined) {
  UnstructuredPiece a, b;
  a.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  a.cells = {{10, {0, 1, 2, 3}}};
  b.points = {{2, 0, 0}, {3, 0, 0}, {2, 1, 0}, {2, 0, 1}, {3, 0, 1}, {2, 1, 1}};
  b.cells = {{13, {0, 1, 2, 3, 4, 5}}, {5, {0, 1, 2}}};
  a.point_data = {{"T", ScalarType::float32, 1, {1, 2, 3, 4}}};
  b.point_data = {{"T", ScalarType::float32, 1, {5, 6, 7, 8, 9, 10}}};
  a.cell_data = {{"id", ScalarType::int32, 2, {7, 70}}};
  b.cell_data = {{"id", ScalarType::int32, 2, {8, 80, 9, 90}}};
  TempDir dir;
  write_text(dir / "two.vtu", vtu({a, b}, {Encoding::appended_raw, HeaderType::uint64, false, 0}));
  const io::LoadedMesh loaded = read_ok(dir / "two.vtu");
  std::vector<Point> points = a.points;
  points.insert(points.end(), b.points.begin(), b.points.end());
  expect_points(loaded.mesh, points);
  expect_cells(loaded.mesh, {{CellType::tetra, {0, 1, 2, 3}, 0},
                             {CellType::wedge, {4, 5, 6, 7, 8, 9}, 0},
                             {CellType::triangle, {4, 5, 6}, 1}});
  expect_field(loaded.mesh, "T", Association::node, {"T", ScalarType::float32, 1, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}});
  expect_field(loaded.mesh, "id", Association::cell, {"id", ScalarType::int32, 2, {7, 70, 8, 80, 9, 90}});
}

// Vertices are dropped (0-D); when they are all the file has, the cell data go with them.
TEST(IoFormatsVtu, CellDataOfDroppedCellsAreDroppedToo) {
  UnstructuredPiece p;
  p.points = {{0, 0, 0}, {1, 0, 0}};
  p.cells = {{1, {0}}, {1, {1}}};
  p.point_data = {{"T", ScalarType::float32, 1, {1, 2}}};
  p.cell_data = {{"id", ScalarType::int32, 1, {7, 8}}};
  TempDir dir;
  write_text(dir / "vertices.vtu", vtu({p}, {Encoding::ascii, HeaderType::uint32, false, 0}));
  const io::LoadedMesh loaded = read_ok(dir / "vertices.vtu");
  expect_points(loaded.mesh, p.points);
  expect_cells(loaded.mesh, {});
  expect_field(loaded.mesh, "T", Association::node, p.point_data[0]);
  expect_field(loaded.mesh, "id", Association::cell, {"id", ScalarType::int32, 1, {}});
}

// ---------------------------------------------------------------------------------------------
// Structured XML grids

// A 3 x 2 x 2 node grid (2 hexahedra), i fastest; cell 1 is cell 0 shifted by one node in i.
const std::vector<ExpectedCell> kGridHexes = {
    {CellType::hexahedron, {0, 1, 4, 3, 6, 7, 10, 9}, 0},
    {CellType::hexahedron, {1, 2, 5, 4, 7, 8, 11, 10}, 1},
};

std::vector<Point> grid_points(const std::array<std::vector<double>, 3>& axes) {
  std::vector<Point> out;
  for (double z : axes[2]) {
    for (double y : axes[1]) {
      for (double x : axes[0]) out.push_back({x, y, z});
    }
  }
  return out;
}

// Curvilinear: x depends on j and y on k, so no axis-aligned shortcut can produce them.
std::vector<Point> curvilinear_points() {
  std::vector<Point> out;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 3; ++i) out.push_back({0.5 * i + 0.125 * j, j + 0.25 * k, 2.0 * k});
    }
  }
  return out;
}

Section grid_point_data(std::int64_t nodes) { return {"PointData", {{"temperature", ScalarType::float32, 1, field_values(nodes, 1, 0.5, 3)}}}; }
Section grid_cell_data(std::int64_t cells) { return {"CellData", {{"velocity", ScalarType::float64, 3, field_values(cells, 3, 4, -1)}}}; }

// The fields of grid_point_data and grid_cell_data, over the mesh's nodes and cells (whose counts
// the callers check).
void expect_grid_fields(const core::Mesh& m) {
  expect_field(m, "temperature", Association::node, grid_point_data(m.node_count()).arrays[0]);
  expect_field(m, "velocity", Association::cell, grid_cell_data(m.cell_count()).arrays[0]);
}

TEST(IoFormatsStructured, StructuredGridBecomesHexahedra) {
  const std::vector<Point> points = curvilinear_points();
  const XmlPiece piece{"Extent=\"0 2 0 1 0 1\"",
                       {{"Points", {{"Points", ScalarType::float32, 3, flatten(points)}}}, grid_point_data(12), grid_cell_data(2)}};
  TempDir dir;
  write_text(dir / "grid.vts", vtk_xml("StructuredGrid", "WholeExtent=\"0 2 0 1 0 1\"", {piece},
                                       {Encoding::binary_split_header, HeaderType::uint32, false, 1 << 16}));
  const io::LoadedMesh loaded = read_ok(dir / "grid.vts");
  expect_points(loaded.mesh, points);
  expect_cells(loaded.mesh, kGridHexes);
  expect_grid_fields(loaded.mesh);
}

XmlPiece rectilinear_piece(const std::string& extent, const std::array<std::vector<double>, 3>& axes) {
  Section coords{"Coordinates", {}};
  for (int a = 0; a < 3; ++a) coords.arrays.push_back({cat("xyz"[a], "_coordinates"), ScalarType::float64, 1, axes[a]});
  const auto nodes = static_cast<std::int64_t>(axes[0].size() * axes[1].size() * axes[2].size());
  const std::int64_t cells = std::max<std::int64_t>(1, static_cast<std::int64_t>(axes[0].size()) - 1) *
                             std::max<std::int64_t>(1, static_cast<std::int64_t>(axes[1].size()) - 1) *
                             std::max<std::int64_t>(1, static_cast<std::int64_t>(axes[2].size()) - 1);
  return {cat("Extent=\"", extent, "\""), {coords, grid_point_data(nodes), grid_cell_data(cells)}};
}

TEST(IoFormatsStructured, RectilinearGridBecomesHexahedra) {
  const std::array<std::vector<double>, 3> axes = {{{0, 0.5, 2}, {-1, 1}, {3, 4.5}}};
  TempDir dir;
  write_text(dir / "grid.vtr", vtk_xml("RectilinearGrid", "WholeExtent=\"0 2 0 1 0 1\"", {rectilinear_piece("0 2 0 1 0 1", axes)},
                                       {Encoding::ascii, HeaderType::uint32, false, 0}));
  const io::LoadedMesh loaded = read_ok(dir / "grid.vtr");
  expect_points(loaded.mesh, grid_points(axes));
  expect_cells(loaded.mesh, kGridHexes);
  expect_grid_fields(loaded.mesh);
}

// Flat grids: one node in z gives quads, one node in y and z gives lines.
TEST(IoFormatsStructured, FlatRectilinearGridsBecomeQuadsAndLines) {
  TempDir dir;
  const std::array<std::vector<double>, 3> plane = {{{0, 0.5, 2}, {-1, 1}, {3}}};
  write_text(dir / "plane.vtr", vtk_xml("RectilinearGrid", "WholeExtent=\"0 2 0 1 0 0\"", {rectilinear_piece("0 2 0 1 0 0", plane)},
                                        {Encoding::appended_raw, HeaderType::uint64, true, 0}));
  const io::LoadedMesh quads = read_ok(dir / "plane.vtr");
  expect_points(quads.mesh, grid_points(plane));
  expect_cells(quads.mesh, {{CellType::quad, {0, 1, 4, 3}, 0}, {CellType::quad, {1, 2, 5, 4}, 1}});
  expect_grid_fields(quads.mesh);

  const std::array<std::vector<double>, 3> line = {{{0, 0.5, 2}, {-1}, {3}}};
  write_text(dir / "line.vtr", vtk_xml("RectilinearGrid", "WholeExtent=\"0 2 0 0 0 0\"", {rectilinear_piece("0 2 0 0 0 0", line)},
                                       {Encoding::binary, HeaderType::uint32, false, 0}));
  const io::LoadedMesh lines = read_ok(dir / "line.vtr");
  expect_points(lines.mesh, grid_points(line));
  expect_cells(lines.mesh, {{CellType::line, {0, 1}, 0}, {CellType::line, {1, 2}, 1}});
}

// ImageData: x = Origin + Direction (index * Spacing), where the index runs over the piece's
// Extent (here starting at 1, 0, 2, so the first node is not at the origin).
TEST(IoFormatsStructured, ImageDataWithAndWithoutDirection) {
  const Point origin = {1, 2, 3}, spacing = {0.5, 0.25, 2};
  // Rotation by 90 degrees about z, row-major as VTK writes it: (x, y, z) -> (-y, x, z).
  const std::string rotation = "0 -1 0 1 0 0 0 0 1";
  TempDir dir;
  for (bool directed : {false, true}) {
    SCOPED_TRACE(directed ? "with Direction" : "without Direction");
    const std::string grid = cat("WholeExtent=\"1 3 0 1 2 3\" Origin=\"1 2 3\" Spacing=\"0.5 0.25 2\"",
                                 directed ? cat(" Direction=\"", rotation, "\"") : std::string());
    const XmlPiece piece{"Extent=\"1 3 0 1 2 3\"", {grid_point_data(12), grid_cell_data(2)}};
    const auto path = dir / (directed ? "directed.vti" : "plain.vti");
    write_text(path, vtk_xml("ImageData", grid, {piece}, {Encoding::appended_base64, HeaderType::uint64, false, 40}));
    std::vector<Point> points;
    for (int k = 2; k <= 3; ++k) {
      for (int j = 0; j <= 1; ++j) {
        for (int i = 1; i <= 3; ++i) {
          const Point l = {i * spacing[0], j * spacing[1], k * spacing[2]};
          points.push_back(directed ? Point{origin[0] - l[1], origin[1] + l[0], origin[2] + l[2]}
                                    : Point{origin[0] + l[0], origin[1] + l[1], origin[2] + l[2]});
        }
      }
    }
    const io::LoadedMesh loaded = read_ok(path);
    expect_points(loaded.mesh, points);
    expect_cells(loaded.mesh, kGridHexes);
    expect_grid_fields(loaded.mesh);
  }
}

// ---------------------------------------------------------------------------------------------
// Parallel pieces and series

// Piece 1's first cell is a ghost (vtkGhostType bit 0, DUPLICATECELL): a copy of piece 0's cell
// that piece 1 carries for its neighbourhood. It is dropped; piece 1's ids are offset by 4.
TEST(IoFormatsParallel, PvtuCombinesPiecesAndDropsGhostCells) {
  UnstructuredPiece p0, p1;
  p0.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  p0.cells = {{10, {0, 1, 2, 3}}};
  p0.point_data = {{"T", ScalarType::float64, 1, {0, 1, 2, 3}}};
  p0.cell_data = {{"rank", ScalarType::int32, 1, {0}}};
  p1.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  p1.cells = {{10, {0, 1, 2, 3}}, {10, {1, 2, 3, 4}}};
  p1.point_data = {{"T", ScalarType::float64, 1, {10, 11, 12, 13, 14}}};
  p1.cell_data = {{"rank", ScalarType::int32, 1, {1, 1}}, {"vtkGhostType", ScalarType::uint8, 1, {1, 0}}};
  TempDir dir;
  std::filesystem::create_directory(dir / "parts");
  write_text(dir / "p0.vtu", vtu({p0}, {Encoding::binary, HeaderType::uint32, false, 0}));
  write_text(dir / "parts" / "p1.vtu", vtu({p1}, {Encoding::appended_raw, HeaderType::uint64, false, 1 << 16}));
  write_text(dir / "all.pvtu",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
             "<PUnstructuredGrid GhostLevel=\"1\">\n<PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
             "<Piece Source=\"p0.vtu\"/>\n<Piece Source=\"parts/p1.vtu\"/>\n</PUnstructuredGrid>\n</VTKFile>\n");
  const io::LoadedMesh loaded = read_ok(dir / "all.pvtu");
  std::vector<Point> points = p0.points;
  points.insert(points.end(), p1.points.begin(), p1.points.end());
  expect_points(loaded.mesh, points);
  expect_cells(loaded.mesh, {{CellType::tetra, {0, 1, 2, 3}, 0}, {CellType::tetra, {5, 6, 7, 8}, 1}});
  expect_field(loaded.mesh, "T", Association::node, {"T", ScalarType::float64, 1, {0, 1, 2, 3, 10, 11, 12, 13, 14}});
  expect_field(loaded.mesh, "rank", Association::cell, {"rank", ScalarType::int32, 1, {0, 1}});
  EXPECT_EQ(loaded.mesh.find_field("vtkGhostType"), nullptr) << "ghost marks are not a field";
}

UnstructuredPiece one_tetra(double x, double value) {
  UnstructuredPiece p;
  p.points = {{x, 0, 0}, {x + 1, 0, 0}, {x, 1, 0}, {x, 0, 1}};
  p.cells = {{10, {0, 1, 2, 3}}};
  p.point_data = {{"T", ScalarType::float64, 1, {value, value, value, value}}};
  return p;
}

// A reader's share of the pieces (one rank of a distributed replay): of 3 pieces, reader r of 2
// reads [3r/2, 3(r+1)/2); with more readers than pieces each reads them all. A .pvd step's parts
// are shared out the same way.
TEST(IoFormatsParallel, ReadersShareThePieces) {
  TempDir dir;
  const XmlEncoding enc{Encoding::ascii, HeaderType::uint32, false, 0};
  std::string pieces, parts;
  for (int k = 0; k < 3; ++k) {
    const std::string name = pbvr::core::cat("p", k, ".vtu");
    write_text(dir / name, vtu({one_tetra(2.0 * k, k)}, enc));
    pieces += pbvr::core::cat("<Piece Source=\"", name, "\"/>\n");
    parts += pbvr::core::cat("<DataSet timestep=\"0\" part=\"", k, "\" file=\"", name, "\"/>\n");
  }
  write_text(dir / "all.pvtu",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
             "<PUnstructuredGrid><PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n" +
                 pieces + "</PUnstructuredGrid>\n</VTKFile>\n");
  write_text(dir / "series.pvd", "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n" + parts +
                                     "</Collection>\n</VTKFile>\n");
  auto series = io::read_series(dir / "series.pvd");
  ASSERT_TRUE(series.ok()) << series.status().message;
  for (const bool pvtu : {true, false}) {
    const auto read = [&](int part, int count) {
      const io::ReadOptions share{.part = part, .parts = count};
      auto loaded = pvtu ? io::read_mesh(dir / "all.pvtu", share) : io::read_series_step(*series, 0, share);
      EXPECT_TRUE(loaded.ok()) << loaded.status().message;
      return std::move(loaded).value();
    };
    const io::LoadedMesh first = read(0, 2), second = read(1, 2), all = read(1, 4);
    EXPECT_TRUE(first.share);
    EXPECT_TRUE(second.share);
    EXPECT_FALSE(all.share);
    EXPECT_EQ(first.mesh.cell_count(), 1);   // piece 0
    EXPECT_EQ(second.mesh.cell_count(), 2);  // pieces 1 and 2
    EXPECT_EQ(all.mesh.cell_count(), 3);
    EXPECT_EQ(second.mesh.points.data_as<double>()[0], 2.0) << (pvtu ? "pvtu" : "pvd");
  }
}

// The collection lists the later time first, and the earlier time in two parts.
TEST(IoFormatsParallel, PvdSortsStepsAndCombinesParts) {
  TempDir dir;
  const XmlEncoding enc{Encoding::ascii, HeaderType::uint32, false, 0};
  write_text(dir / "late.vtu", vtu({one_tetra(0, 2)}, enc));
  write_text(dir / "early0.vtu", vtu({one_tetra(0, 1)}, enc));
  write_text(dir / "early1.vtu", vtu({one_tetra(5, 1.5)}, enc));
  write_text(dir / "run.pvd",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
             "<DataSet timestep=\"2.5\" part=\"0\" file=\"late.vtu\"/>\n"
             "<DataSet timestep=\"0.5\" part=\"0\" file=\"early0.vtu\"/>\n"
             "<DataSet timestep=\"0.5\" part=\"1\" file=\"early1.vtu\"/>\n"
             "</Collection>\n</VTKFile>\n");
  auto series = io::read_series(dir / "run.pvd");
  ASSERT_TRUE(series.ok()) << series.status().message;
  ASSERT_EQ(series->steps.size(), 2u);
  EXPECT_EQ(series->steps[0].time, 0.5);
  EXPECT_EQ(series->steps[1].time, 2.5);
  EXPECT_EQ(series->steps[0].files, (std::vector<std::filesystem::path>{dir / "early0.vtu", dir / "early1.vtu"}));
  EXPECT_EQ(series->steps[1].files, std::vector<std::filesystem::path>{dir / "late.vtu"});

  auto early = io::read_series_step(*series, 0);
  ASSERT_TRUE(early.ok()) << early.status().message;
  std::vector<Point> points = one_tetra(0, 1).points;
  const std::vector<Point> second = one_tetra(5, 1.5).points;
  points.insert(points.end(), second.begin(), second.end());
  expect_points(early->mesh, points);
  expect_cells(early->mesh, {{CellType::tetra, {0, 1, 2, 3}, 0}, {CellType::tetra, {4, 5, 6, 7}, 0}});
  expect_field(early->mesh, "T", Association::node, {"T", ScalarType::float64, 1, {1, 1, 1, 1, 1.5, 1.5, 1.5, 1.5}});

  auto late = io::read_series_step(*series, 1);
  ASSERT_TRUE(late.ok()) << late.status().message;
  expect_field(late->mesh, "T", Association::node, {"T", ScalarType::float64, 1, {2, 2, 2, 2}});

  // read_mesh on a collection reads its first step in time.
  expect_points(read_ok(dir / "run.pvd").mesh, points);
}

// ---------------------------------------------------------------------------------------------
// The legacy VTK generator

enum class LegacyMode { ascii, binary };
enum class LegacyGrid { unstructured_cells, unstructured_offsets, structured_grid, structured_points, rectilinear_grid };

// One attribute record under POINT_DATA or CELL_DATA: SCALARS, VECTORS, NORMALS, TENSORS,
// COLOR_SCALARS and LOOKUP_TABLE write arrays[0]; FIELD writes all its arrays. COLOR_SCALARS
// and LOOKUP_TABLE values are written as the format fixes them: float in ASCII, unsigned char
// in BINARY.
struct LegacyAttribute {
  std::string keyword;
  std::vector<Array> arrays;
  std::string lookup_table;  // SCALARS: the LOOKUP_TABLE line's table name; empty: no such line
};

struct LegacyDataset {
  LegacyGrid grid = LegacyGrid::unstructured_cells;
  std::vector<Point> points;                  // unstructured and structured grids
  std::vector<FileCell> cells;                // unstructured
  std::array<int, 3> dims{};                  // structured kinds
  Point origin{}, spacing{};                  // structured points
  std::array<std::vector<double>, 3> axes;    // rectilinear
  std::vector<LegacyAttribute> point_data, cell_data;
  bool dataset_field = false;  // a dataset-level FIELD (TIME, CYCLE) before the geometry
  bool metadata = false;       // VTK 5.1 METADATA blocks after the points and each attribute
};

std::string legacy_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::int8: return "char";
    case ScalarType::uint8: return "unsigned_char";
    case ScalarType::int16: return "short";
    case ScalarType::uint16: return "unsigned_short";
    case ScalarType::int32: return "int";
    case ScalarType::uint32: return "unsigned_int";
    case ScalarType::int64: return "vtktypeint64";
    case ScalarType::uint64: return "vtktypeuint64";
    case ScalarType::float32: return "float";
    case ScalarType::float64: return "double";
  }
  return "";
}

class LegacyWriter {
 public:
  LegacyWriter(LegacyMode mode, bool metadata) : binary_(mode == LegacyMode::binary), metadata_(metadata) {}
  void line(const std::string& text) { out_ += text + "\n"; }
  // Values after their keyword line: big-endian binary or text, then a newline.
  void values(ScalarType type, const std::vector<double>& values, int per_line) {
    out_ += binary_ ? binary_values(type, values, true) : text_values(type, values, per_line);
    out_ += "\n";
  }
  void metadata() {
    if (metadata_) out_ += "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n";
  }
  bool binary() const { return binary_; }
  const std::string& text() const { return out_; }

 private:
  bool binary_, metadata_;
  std::string out_;
};

void write_legacy_attribute(LegacyWriter& w, const LegacyAttribute& a) {
  const Array& x = a.arrays.front();
  const auto tuples = static_cast<std::int64_t>(x.values.size()) / x.components;
  const ScalarType color_type = w.binary() ? ScalarType::uint8 : ScalarType::float32;
  if (a.keyword == "FIELD") {
    w.line(cat("FIELD FieldData ", a.arrays.size()));
    for (const Array& f : a.arrays) {
      w.line(cat(f.name, " ", f.components, " ", static_cast<std::int64_t>(f.values.size()) / f.components, " ", legacy_type_name(f.type)));
      w.values(f.type, f.values, f.components);
      w.metadata();
    }
    return;
  }
  if (a.keyword == "SCALARS") {
    w.line(cat("SCALARS ", x.name, " ", legacy_type_name(x.type), " ", x.components));
    if (!a.lookup_table.empty()) w.line("LOOKUP_TABLE " + a.lookup_table);
    w.values(x.type, x.values, x.components);
  } else if (a.keyword == "COLOR_SCALARS") {
    w.line(cat("COLOR_SCALARS ", x.name, " ", x.components));
    w.values(color_type, x.values, x.components);
  } else if (a.keyword == "LOOKUP_TABLE") {
    w.line(cat("LOOKUP_TABLE ", x.name, " ", tuples));
    w.values(color_type, x.values, 4);
    return;
  } else {  // VECTORS, NORMALS, TENSORS
    w.line(cat(a.keyword, " ", x.name, " ", legacy_type_name(x.type)));
    w.values(x.type, x.values, x.components);
  }
  w.metadata();
}

std::string legacy_vtk(const LegacyDataset& d, LegacyMode mode) {
  LegacyWriter w(mode, d.metadata);
  w.line(cat("# vtk DataFile Version ", d.grid == LegacyGrid::unstructured_offsets || d.metadata ? "5.1" : "3.0"));
  w.line("written by io_formats_test");
  w.line(w.binary() ? "BINARY" : "ASCII");
  static constexpr const char* kDatasets[] = {"UNSTRUCTURED_GRID", "UNSTRUCTURED_GRID", "STRUCTURED_GRID", "STRUCTURED_POINTS",
                                              "RECTILINEAR_GRID"};
  w.line(cat("DATASET ", kDatasets[static_cast<int>(d.grid)]));
  if (d.dataset_field) {
    w.line("FIELD FieldData 2");
    w.line("TIME 1 1 double");
    w.values(ScalarType::float64, {1.5}, 1);
    w.line("CYCLE 1 1 int");
    w.values(ScalarType::int32, {3}, 1);
  }
  const std::string dimensions = cat("DIMENSIONS ", d.dims[0], " ", d.dims[1], " ", d.dims[2]);
  std::int64_t nodes = static_cast<std::int64_t>(d.dims[0]) * d.dims[1] * d.dims[2];
  std::int64_t cells = static_cast<std::int64_t>(std::max(d.dims[0] - 1, 1)) * std::max(d.dims[1] - 1, 1) * std::max(d.dims[2] - 1, 1);
  const auto write_points = [&] {
    w.line(cat("POINTS ", d.points.size(), " float"));
    w.values(ScalarType::float32, flatten(d.points), 3);
    w.metadata();
  };
  switch (d.grid) {
    case LegacyGrid::unstructured_cells:
    case LegacyGrid::unstructured_offsets: {
      nodes = static_cast<std::int64_t>(d.points.size());
      cells = static_cast<std::int64_t>(d.cells.size());
      write_points();
      std::vector<double> records, offsets{0}, connectivity, types;
      for (const FileCell& c : d.cells) {
        records.push_back(static_cast<double>(c.nodes.size()));
        records.insert(records.end(), c.nodes.begin(), c.nodes.end());
        connectivity.insert(connectivity.end(), c.nodes.begin(), c.nodes.end());
        offsets.push_back(static_cast<double>(connectivity.size()));
        types.push_back(c.vtk_type);
      }
      if (d.grid == LegacyGrid::unstructured_cells) {
        // vtkIdType: a 4-byte int in BINARY files.
        w.line(cat("CELLS ", cells, " ", records.size()));
        w.values(ScalarType::int32, records, 9);
      } else {
        w.line(cat("CELLS ", offsets.size(), " ", connectivity.size()));
        w.line("OFFSETS vtktypeint64");
        w.values(ScalarType::int64, offsets, 9);
        w.line("CONNECTIVITY vtktypeint64");
        w.values(ScalarType::int64, connectivity, 9);
      }
      w.line(cat("CELL_TYPES ", cells));
      w.values(ScalarType::int32, types, 1);
      break;
    }
    case LegacyGrid::structured_grid:
      w.line(dimensions);
      write_points();
      break;
    case LegacyGrid::structured_points:
      w.line(dimensions);
      w.line(cat("ORIGIN ", d.origin[0], " ", d.origin[1], " ", d.origin[2]));
      w.line(cat("SPACING ", d.spacing[0], " ", d.spacing[1], " ", d.spacing[2]));
      break;
    case LegacyGrid::rectilinear_grid:
      w.line(dimensions);
      for (int a = 0; a < 3; ++a) {
        w.line(cat("XYZ"[a], "_COORDINATES ", d.axes[a].size(), " double"));
        w.values(ScalarType::float64, d.axes[a], 8);
      }
      break;
  }
  w.line(cat("POINT_DATA ", nodes));
  for (const LegacyAttribute& a : d.point_data) write_legacy_attribute(w, a);
  w.line(cat("CELL_DATA ", cells));
  for (const LegacyAttribute& a : d.cell_data) write_legacy_attribute(w, a);
  return w.text();
}

// Every attribute kind, over `nodes` nodes and `cells` file cells.
void add_legacy_attributes(LegacyDataset& d, std::int64_t nodes, std::int64_t cells, LegacyMode mode) {
  const bool binary = mode == LegacyMode::binary;
  // Colours: bytes in BINARY files, fractions in ASCII ones (the reader keeps them as stored).
  std::vector<double> colors, table;
  for (std::int64_t i = 0; i < nodes; ++i) {
    for (int c = 0; c < 3; ++c) colors.push_back(binary ? static_cast<double>(i * 3 + c) : 0.25 * c);
  }
  for (int k = 0; k < 8; ++k) table.push_back(binary ? 30.0 * k : 0.125 * k);
  d.point_data = {
      {"SCALARS", {{"pressure", ScalarType::float64, 1, field_values(nodes, 1, 2, 0.5)}}, "table"},
      {"SCALARS", {{"pair", ScalarType::float32, 2, field_values(nodes, 2, -1, 0)}}, ""},
      {"VECTORS", {{"velocity", ScalarType::float64, 3, field_values(nodes, 3, 1, 0)}}, ""},
      {"NORMALS", {{"normal", ScalarType::float32, 3, field_values(nodes, 3, 0.25, -1)}}, ""},
      {"TENSORS", {{"stress", ScalarType::float64, 9, field_values(nodes, 9, 10, 0)}}, ""},
      {"FIELD", {{"Nodal%20Stress", ScalarType::float64, 2, field_values(nodes, 2, 1, 0.5)}, {"ids", ScalarType::int32, 1, field_values(nodes, 1, 1, 7)}}, ""},
      {"COLOR_SCALARS", {{"rgb", ScalarType::float32, 3, colors}}, ""},
      {"LOOKUP_TABLE", {{"table", ScalarType::float32, 4, table}}, ""},
  };
  d.cell_data = {
      {"SCALARS", {{"material", ScalarType::int32, 1, field_values(cells, 1, 1, 100)}}, "default"},
      {"FIELD", {{"cell%20vec", ScalarType::float32, 3, field_values(cells, 3, -2, 10)}}, ""},
  };
}

// The fields add_legacy_attributes wrote, cell data through `sources`.
void expect_legacy_attributes(const core::Mesh& m, const LegacyDataset& d, LegacyMode mode, const std::vector<std::int64_t>& sources) {
  for (const LegacyAttribute& a : d.point_data) {
    if (a.keyword == "LOOKUP_TABLE") continue;
    for (Array x : a.arrays) {
      if (a.keyword == "COLOR_SCALARS") x.type = mode == LegacyMode::binary ? ScalarType::uint8 : ScalarType::float32;
      expect_field(m, x.name == "Nodal%20Stress" ? "Nodal Stress" : x.name, Association::node, x);
    }
  }
  EXPECT_EQ(m.find_field("table"), nullptr) << "a lookup table is not a field";
  expect_field(m, "material", Association::cell, d.cell_data[0].arrays[0], sources);
  expect_field(m, "cell vec", Association::cell, d.cell_data[1].arrays[0], sources);
  EXPECT_EQ(m.find_field("TIME"), nullptr) << "dataset-level field data are skipped";
  EXPECT_EQ(m.fields.size(), 10u);
}

struct LegacyCase {
  LegacyGrid grid;
  LegacyMode mode;
};

class IoFormatsLegacy : public ::testing::TestWithParam<LegacyCase> {};

TEST_P(IoFormatsLegacy, ReadsGeometryAndEveryAttributeKind) {
  const auto [grid, mode] = GetParam();
  LegacyDataset d;
  d.grid = grid;
  d.dataset_field = true;
  d.metadata = grid == LegacyGrid::unstructured_offsets;
  std::vector<Point> points;
  std::vector<ExpectedCell> cells = kGridHexes;
  std::vector<std::int64_t> sources;
  std::int64_t file_cells = 2;
  switch (grid) {
    case LegacyGrid::unstructured_cells:
    case LegacyGrid::unstructured_offsets:
      d.points = reference_piece().points;
      d.cells = reference_file_cells();
      points = d.points;
      cells = reference_cells();
      sources = reference_sources();
      file_cells = static_cast<std::int64_t>(d.cells.size());
      break;
    case LegacyGrid::structured_grid:
      d.dims = {3, 2, 2};
      d.points = curvilinear_points();
      points = d.points;
      break;
    case LegacyGrid::structured_points:
      d.dims = {3, 2, 2};
      d.origin = {1, 2, 3};
      d.spacing = {0.5, 0.25, 2};
      points = grid_points({{{1, 1.5, 2}, {2, 2.25}, {3, 5}}});
      break;
    case LegacyGrid::rectilinear_grid:
      d.dims = {3, 2, 2};
      d.axes = {{{0, 0.5, 2}, {-1, 1}, {3, 4.5}}};
      points = grid_points(d.axes);
      break;
  }
  add_legacy_attributes(d, static_cast<std::int64_t>(points.size()), file_cells, mode);
  TempDir dir;
  write_text(dir / "legacy.vtk", legacy_vtk(d, mode));
  const io::LoadedMesh loaded = read_ok(dir / "legacy.vtk");
  expect_points(loaded.mesh, points);
  expect_cells(loaded.mesh, cells);
  EXPECT_EQ(loaded.mesh.source_cells, sources);
  expect_legacy_attributes(loaded.mesh, d, mode, sources);
}

std::vector<LegacyCase> all_legacy_cases() {
  std::vector<LegacyCase> out;
  for (LegacyGrid g : {LegacyGrid::unstructured_cells, LegacyGrid::unstructured_offsets, LegacyGrid::structured_grid,
                       LegacyGrid::structured_points, LegacyGrid::rectilinear_grid}) {
    for (LegacyMode m : {LegacyMode::ascii, LegacyMode::binary}) out.push_back({g, m});
  }
  return out;
}

std::string legacy_case_name(const ::testing::TestParamInfo<LegacyCase>& param) {
  static constexpr const char* kGrids[] = {"unstructured_cells", "unstructured_offsets_5_1", "structured_grid", "structured_points",
                                           "rectilinear_grid"};
  return cat(kGrids[static_cast<int>(param.param.grid)], param.param.mode == LegacyMode::binary ? "_binary" : "_ascii");
}

INSTANTIATE_TEST_SUITE_P(IoFormatsVtk, IoFormatsLegacy, ::testing::ValuesIn(all_legacy_cases()), legacy_case_name);

}  // namespace
}  // namespace pbvr::test
