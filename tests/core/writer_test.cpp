// The VTK XML writer (core/io/writers.h): bit-exact round trips through our reader for every
// shipped mesh and for a view with what the shipped files lack, the no-overwrite contract, .pvd
// collections, and agreement with VTK's own reader (python3-vtk) where it is installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/readers.h"
#include "core/io/writers.h"
#include "tests/core/test_util.h"

namespace pbvr::core::io {
namespace {

using test::TempDir;

// Compares two arrays element by element and names the first difference instead of printing
// both (the shipped arrays have up to 750k entries).
template <class T>
void expect_same_values(const char* what, const std::vector<T>& expected, const std::vector<T>& actual) {
  ASSERT_EQ(actual.size(), expected.size()) << what << ": lengths differ";
  const auto [e, a] = std::mismatch(expected.begin(), expected.end(), actual.begin());
  EXPECT_TRUE(e == expected.end()) << what << ": first difference at index " << (e - expected.begin());
}

void expect_same_array(const std::string& what, const DataArray& expected, const DataArray& actual) {
  EXPECT_EQ(scalar_type_name(actual.type), scalar_type_name(expected.type)) << what;
  EXPECT_EQ(actual.components, expected.components) << what;
  EXPECT_EQ(actual.tuples, expected.tuples) << what;
  expect_same_values(what.c_str(), expected.bytes, actual.bytes);
}

// `actual` (read back) is the same mesh as `expected`: points bit-exact with the same scalar
// type, cells, ghost marks, and the same fields (the file groups node fields before cell fields,
// so fields are matched by name and association, not by position).
void expect_same_mesh(const Mesh& expected, const Mesh& actual) {
  expect_same_array("points", expected.points, actual.points);
  std::vector<std::uint8_t> expected_types, actual_types;
  for (CellType t : expected.cell_types) expected_types.push_back(static_cast<std::uint8_t>(vtk_id(t)));
  for (CellType t : actual.cell_types) actual_types.push_back(static_cast<std::uint8_t>(vtk_id(t)));
  expect_same_values("cell types", expected_types, actual_types);
  expect_same_values("offsets", expected.offsets, actual.offsets);
  expect_same_values("connectivity", expected.connectivity, actual.connectivity);
  expect_same_values("ghost marks", expected.ghost_cells, actual.ghost_cells);
  ASSERT_EQ(actual.fields.size(), expected.fields.size());
  for (const Field& f : expected.fields) {
    const auto match = std::find_if(actual.fields.begin(), actual.fields.end(), [&](const Field& g) {
      return g.name == f.name && g.association == f.association;
    });
    ASSERT_TRUE(match != actual.fields.end()) << association_name(f.association) << " field '" << f.name << "' is missing";
    expect_same_array(cat(association_name(f.association), " field '", f.name, "'"), f.data, match->data);
  }
}

Mesh read_back(const std::filesystem::path& path) {
  auto loaded = read_mesh(path);
  EXPECT_TRUE(loaded.ok()) << loaded.status().message;
  return loaded.ok() ? std::move(loaded->mesh) : Mesh{};
}

std::set<std::string> listing(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

// Every mesh file of the shipped vtk/ folder (by the extensions read_mesh accepts) and one MFEM
// step, a .pvtu of hexahedra, wedges, pyramids and tetrahedra with node and cell fields.
std::vector<std::filesystem::path> shipped_meshes() {
  const auto& extensions = supported_extensions();
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(test::data_file("vtk"))) {
    if (std::find(extensions.begin(), extensions.end(), entry.path().extension().string()) != extensions.end()) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  files.push_back(test::data_file("mfem/tinyzoo/Cycle000010/data.pvtu"));
  return files;
}

TEST(WriterRoundTrip, ShippedMeshesReadBackIdentically) {
  const auto files = shipped_meshes();
  // data/README.md lists 12 meshes under vtk/; fewer means the data set is incomplete.
  ASSERT_GE(files.size(), 13u);
  TempDir dir;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    auto original = read_mesh(file);
    ASSERT_TRUE(original.ok()) << original.status().message;
    ASSERT_GT(original->mesh.cell_count(), 0);
    for (const bool compress : {false, true}) {
      SCOPED_TRACE(compress ? "compressed" : "uncompressed");
      const auto out = dir / cat(file.stem().string(), compress ? ".zlib.vtu" : ".raw.vtu");
      const Status written = write_vtu(original->mesh.view(), out, {.compress = compress});
      ASSERT_TRUE(written.ok()) << written.message;
      EXPECT_EQ(test::read_text(out).find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos, compress);
      expect_same_mesh(original->mesh, read_back(out));
    }
  }
}

template <class T>
std::vector<T> extremes() {
  return {std::numeric_limits<T>::lowest(), std::numeric_limits<T>::max(), T{0}, T{1}, static_cast<T>(-1), T{42}};
}

template <class T>
FieldView node_field(const std::string& name, const std::vector<T>& values) {
  return {name, Association::node, {view_of(values)}};
}

// A borrowed view with what the shipped files lack: planar float32 coordinates (empty z),
// narrow index arrays with start offsets (not CSR), every scalar type with its extreme values,
// non-finite and signed-zero floats, split and interleaved components, ghost marks with other
// bits than DUPLICATECELL, and names that need XML escaping. Written and read back, it must equal
// to_mesh() of the same view: two paths from a view to an owning mesh.
TEST(WriterRoundTrip, BorrowedViewMatchesToMesh) {
  const std::vector<float> x = {0, 1, 1, 0, 2, 2}, y = {0, 0, 1, 1, 0, 1};
  const std::vector<std::int32_t> types = {vtk_id(CellType::quad), vtk_id(CellType::triangle), vtk_id(CellType::line)};
  const std::vector<std::int32_t> starts = {0, 4, 7};
  const std::vector<std::uint16_t> connectivity = {0, 1, 2, 3, 1, 4, 5, 2, 5};
  const std::vector<std::int32_t> ghosts = {0, 1, 32};
  const auto i8 = extremes<std::int8_t>();
  const auto u8 = extremes<std::uint8_t>();
  const auto i16 = extremes<std::int16_t>();
  const auto u16 = extremes<std::uint16_t>();
  const auto i32 = extremes<std::int32_t>();
  const auto u32 = extremes<std::uint32_t>();
  const auto i64 = extremes<std::int64_t>();
  const auto u64 = extremes<std::uint64_t>();
  const auto f32 = extremes<float>();
  const std::vector<double> f64 = {std::numeric_limits<double>::quiet_NaN(), -0.0, std::numeric_limits<double>::denorm_min(),
                                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), std::numbers::pi};
  const std::vector<double> vx = {1, 2, 3, 4, 5, 6}, vy = {-1, -2, -3, -4, -5, -6}, vz = {0.5, 0.25, 0.125, 0, 0, 1e300};
  const std::vector<float> pairs = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};  // interleaved u0 v0 u1 v1 ...
  const std::vector<std::int8_t> material = {-7, 0, 7};

  MeshView view;
  view.coords = {view_of(x), view_of(y), ArrayView{}};
  view.node_count = 6;
  view.cell_count = 3;
  view.types = view_of(types);
  view.offsets = view_of(starts);
  view.connectivity = view_of(connectivity);
  view.ghost_cells = view_of(ghosts);
  view.fields = {node_field("i8", i8),   node_field("u8", u8),   node_field("i16", i16), node_field("u16", u16),
                 node_field("i32", i32), node_field("u32", u32), node_field("i64", i64), node_field("u64", u64),
                 node_field("f32", f32), node_field("f64 special", f64),
                 {"split", Association::node, {view_of(vx), view_of(vy), view_of(vz)}}};
  const auto pair_bytes = reinterpret_cast<const std::byte*>(pairs.data());
  view.fields.push_back({"interleaved", Association::node,
                         {ArrayView{pair_bytes, ScalarType::float32, 6, 8}, ArrayView{pair_bytes + 4, ScalarType::float32, 6, 8}}});
  view.fields.push_back({"a<b>&\"c'", Association::cell, {view_of(material)}});

  const Mesh expected = to_mesh(view);
  ASSERT_EQ(expected.points.type, ScalarType::float32);
  TempDir dir;
  for (const bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "compressed" : "uncompressed");
    const auto out = dir / (compress ? "view.zlib.vtu" : "view.vtu");
    const Status written = write_vtu(view, out, {.compress = compress});
    ASSERT_TRUE(written.ok()) << written.message;
    expect_same_mesh(expected, read_back(out));
  }
}

// Coordinates of different types (here int32, float32, float64) are written as float64, as
// to_mesh() stores them.
TEST(WriterRoundTrip, MixedCoordinateTypesAreWidened) {
  const std::vector<std::int32_t> x = {0, 1, 0, 0};
  const std::vector<float> y = {0, 0, 1.5f, 0};
  const std::vector<double> z = {0, 0, 0, 1.0 / 3.0};
  const std::vector<std::int64_t> tet = {0, 1, 2, 3};
  MeshView view;
  view.coords = {view_of(x), view_of(y), view_of(z)};
  view.node_count = 4;
  view.cell_count = 1;
  view.shape = CellType::tetra;
  view.connectivity = view_of(tet);
  const Mesh expected = to_mesh(view);
  ASSERT_EQ(expected.points.type, ScalarType::float64);
  TempDir dir;
  const Status written = write_vtu(view, dir / "mixed.vtu");
  ASSERT_TRUE(written.ok()) << written.message;
  expect_same_mesh(expected, read_back(dir / "mixed.vtu"));
}

// 2^17 float64 values are exactly one 1 MiB zlib block, and the points exactly three: the header's
// last-block size is then a full block, the case VTK writes as 0 and we write as the block size.
TEST(WriterRoundTrip, ArraysOfWholeZlibBlocks) {
  constexpr std::int64_t kNodes = std::int64_t{1} << 17;
  Mesh mesh;
  std::vector<double> xyz, t;
  for (std::int64_t i = 0; i < kNodes; ++i) {
    xyz.insert(xyz.end(), {static_cast<double>(i), std::sqrt(static_cast<double>(i)), 0.0});
    t.push_back(std::sin(static_cast<double>(i)));
  }
  mesh.points = DataArray::from(xyz, 3);
  for (std::int64_t i = 0; i + 1 < kNodes; ++i) {
    const std::int64_t ids[] = {i, i + 1};
    mesh.add_cell(CellType::line, ids);
  }
  mesh.fields.push_back({"T", Association::node, DataArray::from(t)});
  TempDir dir;
  const Status written = write_vtu(mesh.view(), dir / "blocks.vtu", {.compress = true});
  ASSERT_TRUE(written.ok()) << written.message;
  expect_same_mesh(mesh, read_back(dir / "blocks.vtu"));
}

Mesh unit_tet() { return test::single_cell(CellType::tetra, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}); }
Mesh unit_pyramid() { return test::single_cell(CellType::pyramid, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}}); }

TEST(WriterOverwrite, VtuIsReplacedOnlyWithOverwrite) {
  TempDir dir;
  const auto path = dir / "mesh.vtu";
  ASSERT_TRUE(write_vtu(unit_tet().view(), path).ok());
  const std::string first = test::read_text(path);

  const Status refused = write_vtu(unit_pyramid().view(), path);
  EXPECT_EQ(refused.code, Code::io_error);
  EXPECT_NE(refused.message.find(path.string()), std::string::npos) << refused.message;
  EXPECT_EQ(test::read_text(path), first);

  const Status replaced = write_vtu(unit_pyramid().view(), path, {.overwrite = true});
  ASSERT_TRUE(replaced.ok()) << replaced.message;
  expect_same_mesh(unit_pyramid(), read_back(path));
  EXPECT_EQ(listing(dir.path()), std::set<std::string>{"mesh.vtu"});
}

TEST(WriterOverwrite, PvdIsReplacedOnlyWithOverwrite) {
  TempDir dir;
  const auto path = dir / "series.pvd";
  const PvdEntry one[] = {{0.0, "a.vtu"}};
  const PvdEntry two[] = {{0.0, "a.vtu"}, {1.0, "b.vtu"}};
  ASSERT_TRUE(write_pvd(path, one).ok());
  const std::string first = test::read_text(path);

  const Status refused = write_pvd(path, two);
  EXPECT_EQ(refused.code, Code::io_error);
  EXPECT_NE(refused.message.find(path.string()), std::string::npos) << refused.message;
  EXPECT_EQ(test::read_text(path), first);

  ASSERT_TRUE(write_pvd(path, two, {.overwrite = true}).ok());
  auto series = read_series(path);
  ASSERT_TRUE(series.ok()) << series.status().message;
  EXPECT_EQ(series->steps.size(), 2u);
  EXPECT_EQ(listing(dir.path()), std::set<std::string>{"series.pvd"});
}

// A rename that cannot happen (the target is a directory) fails naming the target and removes the
// temporary file it wrote.
TEST(WriterOverwrite, FailedRenameLeavesNoTemporaryFile) {
  TempDir dir;
  const auto target = dir / "taken.vtu";
  std::filesystem::create_directory(target);
  const Status failed = write_vtu(unit_tet().view(), target, {.overwrite = true});
  EXPECT_EQ(failed.code, Code::io_error);
  EXPECT_NE(failed.message.find(target.string()), std::string::npos) << failed.message;
  EXPECT_EQ(listing(dir.path()), std::set<std::string>{"taken.vtu"});
}

TEST(WriterOverwrite, MissingDirectoryIsAnErrorNamingTheFile) {
  TempDir dir;
  const auto target = dir / "no" / "such" / "mesh.vtu";
  const Status failed = write_vtu(unit_tet().view(), target);
  EXPECT_EQ(failed.code, Code::io_error);
  EXPECT_NE(failed.message.find(target.string()), std::string::npos) << failed.message;
  EXPECT_TRUE(listing(dir.path()).empty());
}

// Structural errors in a borrowed view are reported before anything is read through its indices.
TEST(WriterErrors, ViewWithOutOfRangeNodeIsRefused) {
  Mesh tet = unit_tet();
  tet.connectivity[2] = 4;
  TempDir dir;
  const Status refused = write_vtu(tet.view(), dir / "bad.vtu");
  EXPECT_EQ(refused.code, Code::invalid_argument);
  EXPECT_NE(refused.message.find("cell 0"), std::string::npos) << refused.message;
  EXPECT_TRUE(listing(dir.path()).empty());
}

// One file array holds one scalar type, so a field whose components differ in type is refused.
TEST(WriterErrors, FieldWithMixedComponentTypesIsRefused) {
  const Mesh tet = unit_tet();
  const std::vector<float> u = {1, 2, 3, 4};
  const std::vector<double> v = {5, 6, 7, 8};
  MeshView view = tet.view();
  view.fields.push_back({"uv", Association::node, {view_of(u), view_of(v)}});
  TempDir dir;
  const Status refused = write_vtu(view, dir / "uv.vtu");
  EXPECT_EQ(refused.code, Code::invalid_argument);
  EXPECT_NE(refused.message.find("field 'uv'"), std::string::npos) << refused.message;
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(WriterSeries, PvdReadsBackWithTimesFilesAndSteps) {
  TempDir dir;
  std::filesystem::create_directory(dir / "steps");
  const Mesh meshes[] = {unit_tet(), unit_pyramid(),
                         test::single_cell(CellType::wedge, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}})};
  // 0.1 has no short binary form (the time must be written with enough digits), and '&' must be
  // escaped in the file attribute.
  const PvdEntry entries[] = {{0.0, "steps/t0.vtu"}, {2.5e-7, "steps/t&1.vtu"}, {0.1, "t2.vtu"}};
  for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(write_vtu(meshes[i].view(), dir / entries[i].file.string()).ok());
  const Status written = write_pvd(dir / "run.pvd", entries);
  ASSERT_TRUE(written.ok()) << written.message;

  auto series = read_series(dir / "run.pvd");
  ASSERT_TRUE(series.ok()) << series.status().message;
  ASSERT_EQ(series->steps.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(entries[i].file.string());
    EXPECT_EQ(series->steps[i].time, entries[i].time);
    EXPECT_EQ(series->steps[i].files, std::vector<std::filesystem::path>{dir / entries[i].file});
    auto step = read_series_step(*series, i);
    ASSERT_TRUE(step.ok()) << step.status().message;
    expect_same_mesh(meshes[i], step->mesh);
  }
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"run.pvd", "steps", "t2.vtu"}));
}

// A time that would not read back ("nan", "inf") is refused, and nothing is written.
TEST(WriterSeries, NonFiniteTimeIsRefused) {
  TempDir dir;
  const PvdEntry entries[] = {{0.0, "a.vtu"}, {std::numeric_limits<double>::quiet_NaN(), "b.vtu"}};
  const Status refused = write_pvd(dir / "run.pvd", entries);
  EXPECT_EQ(refused.code, Code::invalid_argument);
  EXPECT_NE(refused.message.find("b.vtu"), std::string::npos) << refused.message;
  EXPECT_TRUE(listing(dir.path()).empty());
}

// VTK's reader, run by /usr/bin/python3, describes the file as JSON: counts, cell type histogram,
// point bounds, a position-weighted connectivity checksum, and each array's size and ranges.
constexpr const char* kVtkDescribe = R"(import json, sys
import vtk
reader = vtk.vtkXMLUnstructuredGridReader()
reader.SetFileName(sys.argv[1])
reader.Update()
grid = reader.GetOutput()
histogram = {}
for i in range(grid.GetNumberOfCells()):
    t = str(grid.GetCellType(i))
    histogram[t] = histogram.get(t, 0) + 1
connectivity = grid.GetCells().GetConnectivityArray()
checksum = sum((i % 7 + 1) * connectivity.GetValue(i) for i in range(connectivity.GetNumberOfValues()))
arrays = []
for association, data in (("node", grid.GetPointData()), ("cell", grid.GetCellData())):
    for a in range(data.GetNumberOfArrays()):
        array = data.GetArray(a)
        arrays.append({"name": array.GetName(), "association": association,
                       "components": array.GetNumberOfComponents(), "tuples": array.GetNumberOfTuples(),
                       "type_size": array.GetDataTypeSize(),
                       "ranges": [list(array.GetRange(c)) for c in range(array.GetNumberOfComponents())]})
print(json.dumps({"nodes": grid.GetNumberOfPoints(), "cells": grid.GetNumberOfCells(),
                  "point_type_size": grid.GetPoints().GetData().GetDataTypeSize(),
                  "bounds": list(grid.GetBounds()), "cell_types": histogram,
                  "connectivity_checksum": checksum, "arrays": arrays}))
)";

bool python_has_vtk() { return test::run_command("/usr/bin/python3 -c 'import vtk'").status == 0; }

void expect_vtk_reads_like_us(const Mesh& mesh, const std::filesystem::path& vtu, const std::filesystem::path& script) {
  const test::CommandResult run = test::run_command(cat("/usr/bin/python3 ", script.string(), " ", vtu.string()));
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json vtk = nlohmann::json::parse(run.out);

  EXPECT_EQ(vtk["nodes"], mesh.node_count());
  EXPECT_EQ(vtk["cells"], mesh.cell_count());
  EXPECT_EQ(vtk["point_type_size"], scalar_size(mesh.points.type));
  for (int c = 0; c < 3; ++c) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::int64_t i = 0; i < mesh.node_count(); ++i) {
      lo = std::min(lo, mesh.points.get(i, c));
      hi = std::max(hi, mesh.points.get(i, c));
    }
    EXPECT_EQ(vtk["bounds"][2 * c].get<double>(), lo) << "axis " << c;
    EXPECT_EQ(vtk["bounds"][2 * c + 1].get<double>(), hi) << "axis " << c;
  }
  nlohmann::json histogram = nlohmann::json::object();
  for (CellType t : mesh.cell_types) {
    const std::string key = std::to_string(vtk_id(t));
    histogram[key] = histogram.value(key, 0) + 1;
  }
  EXPECT_EQ(vtk["cell_types"], histogram);
  std::int64_t checksum = 0;
  for (std::size_t i = 0; i < mesh.connectivity.size(); ++i) checksum += static_cast<std::int64_t>(i % 7 + 1) * mesh.connectivity[i];
  EXPECT_EQ(vtk["connectivity_checksum"], checksum);

  ASSERT_EQ(vtk["arrays"].size(), mesh.fields.size());
  for (const nlohmann::json& array : vtk["arrays"]) {
    const std::string name = array["name"];
    SCOPED_TRACE(name);
    const Field* f = mesh.find_field(name);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(array["association"], association_name(f->association));
    EXPECT_EQ(array["components"], f->data.components);
    EXPECT_EQ(array["tuples"], f->data.tuples);
    EXPECT_EQ(array["type_size"], scalar_size(f->data.type));
    for (int c = 0; c < f->data.components; ++c) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::int64_t i = 0; i < f->data.tuples; ++i) {
        lo = std::min(lo, f->data.get(i, c));
        hi = std::max(hi, f->data.get(i, c));
      }
      EXPECT_EQ(array["ranges"][c][0].get<double>(), lo) << "component " << c;
      EXPECT_EQ(array["ranges"][c][1].get<double>(), hi) << "component " << c;
    }
  }
}

// Our files must be what VTK reads, not only what our own reader reads: the MFEM step (mixed
// types, Float64 points, an Int32 cell field) and bluntfin (Float32, several zlib blocks per array).
TEST(WriterVtk, VtkReadsOurFilesLikeWeDo) {
  if (!python_has_vtk()) GTEST_SKIP() << "/usr/bin/python3 cannot import vtk (Debian package python3-vtk9)";
  TempDir dir;
  const auto script = dir / "describe.py";
  test::write_text(script, kVtkDescribe);
  const std::pair<const char*, bool> cases[] = {{"mfem/tinyzoo/Cycle000010/data.pvtu", false},
                                                {"mfem/tinyzoo/Cycle000010/data.pvtu", true},
                                                {"vtk/bluntfin_tets.vtu", true},
                                                {"vtk/can.vtu", false}};
  for (const auto& [file, compress] : cases) {
    SCOPED_TRACE(cat(file, compress ? " compressed" : " uncompressed"));
    auto loaded = read_mesh(test::data_file(file));
    ASSERT_TRUE(loaded.ok()) << loaded.status().message;
    const auto out = dir / cat(std::filesystem::path(file).stem().string(), compress ? ".zlib.vtu" : ".raw.vtu");
    const Status written = write_vtu(loaded->mesh.view(), out, {.compress = compress});
    ASSERT_TRUE(written.ok()) << written.message;
    expect_vtk_reads_like_us(loaded->mesh, out, script);
  }
}

}  // namespace
}  // namespace pbvr::core::io
