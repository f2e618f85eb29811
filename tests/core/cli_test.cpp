// The pbvr command-line tool, run as a process: `info --json` against the counts in
// data/README.md, the one-line error contract, and `convert` (no overwrite without --force,
// node merging, output type).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "core/geometry/geometry.h"
#include "core/image/image.h"
#include "core/io/readers.h"
#include "tests/core/test_util.h"

namespace pbvr::test {
namespace {

using nlohmann::json;

std::string quoted(const std::filesystem::path& path) { return core::cat("'", path.string(), "'"); }

// `pbvr info FILE --json`, which must succeed with nothing on stderr and one JSON object on stdout.
json info_json(const std::filesystem::path& file) {
  const CommandResult r = run_command(cli() + " info " + quoted(file) + " --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return json::parse(r.out);
}

// A failed command: non-zero exit, nothing on stdout, and exactly one line on stderr, "pbvr: ..."
// containing `named`.
void expect_one_line_failure(const CommandResult& r, const std::string& named) {
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("pbvr: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
  EXPECT_NE(r.err.find(named), std::string::npos) << "'" << named << "' not in: " << r.err;
}

const json* find_field(const json& j, const std::string& name) {
  for (const json& f : j["fields"]) {
    if (f["name"] == name) return &f;
  }
  return nullptr;
}

TEST(CliInfo, BluntfinJson) {
  const auto file = data_file("vtk/bluntfin_tets.vtu");
  const json j = info_json(file);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["nodes"], 40960);
  EXPECT_EQ(j["cells"], 187395);
  EXPECT_EQ(j["cell_types"], json({{"tetra", 187395}}));
  for (const char* name : {"Density", "Momentum", "StagnationEnergy", "Pressure"}) {
    const json* f = find_field(j, name);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_EQ((*f)["association"], "node");
    EXPECT_EQ((*f)["components"], std::string(name) == "Momentum" ? 3 : 1) << name;
  }
  EXPECT_EQ(j["validation"]["zero_volume_cells"]["count"], 77);
  EXPECT_EQ(j["validation"]["inverted_cells"]["count"], 0);

  // The bounds are those of the mesh the library reads: two paths to the same numbers.
  auto loaded = core::io::read_mesh(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message;
  const core::Bounds b = core::bounds(loaded->mesh.view());
  EXPECT_EQ(j["bounds"]["min"], json({b.lo.x, b.lo.y, b.lo.z}));
  EXPECT_EQ(j["bounds"]["max"], json({b.hi.x, b.hi.y, b.hi.z}));
}

TEST(CliInfo, SeriesJsonDescribesStepsAndTheFirstStep) {
  const json j = info_json(data_file("mfem/tinyzoo/heat.pvd"));
  ASSERT_TRUE(j.contains("series"));
  const json& steps = j["series"]["steps"];
  ASSERT_EQ(steps.size(), 5u);
  const double times[] = {0, 0.01, 0.02, 0.03, 0.04};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(steps[i]["time"].get<double>(), times[i]) << "step " << i;
    ASSERT_EQ(steps[i]["files"].size(), 1u);
    EXPECT_EQ(std::filesystem::path(steps[i]["files"][0].get<std::string>()).parent_path().filename().string(),
              core::cat("Cycle0000", i < 2 ? "0" : "", i * 5));
  }
  EXPECT_EQ(j["nodes"], 12664);
  EXPECT_EQ(j["cells"], 2344);
  EXPECT_EQ(j["cell_types"], json({{"hexahedron", 512}, {"wedge", 512}, {"pyramid", 216}, {"tetra", 1104}}));
  ASSERT_NE(find_field(j, "T"), nullptr);
}

TEST(CliErrors, MissingFile) {
  TempDir dir;
  const auto missing = dir / "absent.vtu";
  expect_one_line_failure(run_command(cli() + " info " + quoted(missing)), missing.string());
  expect_one_line_failure(run_command(cli() + " convert " + quoted(missing) + " " + quoted(dir / "out.vtu")), missing.string());
}

TEST(CliErrors, UnknownOptionAndCommand) {
  const auto file = data_file("vtk/tetraMesh.vtk");
  expect_one_line_failure(run_command(cli() + " info " + quoted(file) + " --bogus"), "--bogus");
  expect_one_line_failure(run_command(cli() + " convert " + quoted(file) + " out.vtu --bogus=1"), "--bogus");
  expect_one_line_failure(run_command(cli() + " frobnicate"), "frobnicate");
}

// Options of the other particle mode are refused before any work, as are bad mode values.
TEST(CliErrors, RenderModeOptions) {
  TempDir dir;
  const std::string base = cli() + " render " + quoted(data_file("vtk/tetraMesh.vtk")) + " -o " + quoted(dir / "x.png");
  expect_one_line_failure(run_command(base + " --mode voxel"), "--mode: 'voxel' is neither node nor cell");
  expect_one_line_failure(run_command(base + " --sampler metropolis"), "--sampler applies to --mode cell only");
  expect_one_line_failure(run_command(base + " --mode cell --density claim"), "--density applies to --mode node only");
  expect_one_line_failure(run_command(base + " --mode cell --shading"), "--shading applies to --mode node only");
  expect_one_line_failure(run_command(base + " --tf-at cell"), "--tf-at: 'cell' is neither particle nor node");
  expect_one_line_failure(run_command(base + " --mode cell --tf-at node"), "--tf-at applies to --mode node only");
  expect_one_line_failure(run_command(base + " --mode cell --radius 0.1 --radius-pixels 2"), "--radius and --radius-pixels exclude each other");
  expect_one_line_failure(run_command(base + " --mode cell --sampler gibbs"), "--sampler: 'gibbs' is not uniform, metropolis or rejection");
  expect_one_line_failure(run_command(base + " --auto 0"), "--auto: '0' is neither an RMSE (0.005) nor a PSNR (46dB)");
  expect_one_line_failure(run_command(base + " --auto fastdB"), "--auto: 'fastdB' is neither an RMSE (0.005) nor a PSNR (46dB)");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(CliErrors, MalformedFiles) {
  TempDir dir;
  const auto garbage = dir / "garbage.vtu";
  write_text(garbage, "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"3\"");
  const std::string whole = read_text(data_file("vtk/can.vtu"));
  const auto truncated = dir / "truncated.vtu";
  write_text(truncated, whole.substr(0, whole.size() / 2));
  const auto legacy = dir / "broken.vtk";
  write_text(legacy, "# vtk DataFile Version 3.0\nbroken\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0\n");
  for (const auto& file : {garbage, truncated, legacy}) {
    SCOPED_TRACE(file.string());
    expect_one_line_failure(run_command(cli() + " info " + quoted(file)), file.string());
    expect_one_line_failure(run_command(cli() + " info " + quoted(file) + " --json"), file.string());
  }
}

// Field names come from the file and may be any bytes; the JSON printed must still be valid
// (nlohmann::json throws on invalid UTF-8 unless told to replace it).
TEST(CliInfo, NonUtf8FieldNameStillPrintsJson) {
  TempDir dir;
  const auto file = dir / "latin1.vtu";
  write_text(file,
             "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">"
             "<PointData><DataArray type=\"Float32\" Name=\"temp\xe9rature\" format=\"ascii\">1 2 3 4</DataArray></PointData>"
             "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>"
             "<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>"
             "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4</DataArray>"
             "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray></Cells>"
             "</Piece></UnstructuredGrid></VTKFile>\n");
  const json j = info_json(file);
  ASSERT_EQ(j["fields"].size(), 1u);
  EXPECT_EQ(j["fields"][0]["name"], "temp\xef\xbf\xbdrature");
  EXPECT_EQ(j["fields"][0]["range"], json({1.0, 4.0}));
}

TEST(CliConvert, WritesWhatInfoReadsAndNeverOverwritesWithoutForce) {
  TempDir dir;
  const auto in = data_file("vtk/notch_stress_fixed.vtk");
  const auto out = dir / "notch.vtu";
  const CommandResult first = run_command(cli() + " convert " + quoted(in) + " " + quoted(out));
  ASSERT_EQ(first.status, 0) << first.err;
  const json before = info_json(in), after = info_json(out);
  for (const char* key : {"nodes", "cells", "cell_types", "bounds"}) EXPECT_EQ(after[key], before[key]) << key;
  ASSERT_EQ(after["fields"].size(), before["fields"].size());
  for (const json& f : before["fields"]) {
    const json* g = find_field(after, f["name"]);
    ASSERT_NE(g, nullptr) << f["name"];
    EXPECT_EQ(*g, f);
  }

  const std::string written = read_text(out);
  const auto other = data_file("vtk/tetraMesh.vtk");
  expect_one_line_failure(run_command(cli() + " convert " + quoted(other) + " " + quoted(out)), out.string());
  EXPECT_EQ(read_text(out), written);

  const CommandResult forced = run_command(cli() + " convert " + quoted(other) + " " + quoted(out) + " --force --compress");
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_EQ(info_json(out)["cells"], info_json(other)["cells"]);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), std::filesystem::directory_iterator{}), 1)
      << "temporary files left behind";
}

// --report is checked with the images before any work: an existing report without --force is
// refused and no image is written; a report that names an image's file is refused even with
// --force, and the image is left as it was.
TEST(CliRender, ReportIsCheckedBeforeAnyWork) {
  TempDir dir;
  const auto in = data_file("vtk/tetraMesh.vtk");
  const auto image = dir / "out.png", report = dir / "report.json";
  write_text(report, "{}\n");
  const std::string render = cli() + " render " + quoted(in) + " --size 16x16 --repetitions 1 -o " + quoted(image);
  expect_one_line_failure(run_command(render + " --report " + quoted(report)), report.string());
  EXPECT_FALSE(std::filesystem::exists(image));
  EXPECT_EQ(read_text(report), "{}\n");
  write_text(image, "mine");
  expect_one_line_failure(run_command(render + " --report " + quoted(dir / "." / "out.png") + " --force"), "--report and -o");
  EXPECT_EQ(read_text(image), "mine");
  const CommandResult ok = run_command(render + " --report " + quoted(report) + " --force");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(json::parse(read_text(report)).contains("renders"));
}

// --color-space: a constant grey 0.5 over black gives 0.5 A per pixel (A the pixel's opacity) when
// the preset's colours are composited as given (the default, as ParaView does) and 0.214 A when
// they are decoded from sRGB first (--color-space linear): ((0.5 + 0.055) / 1.055)^2.4.
TEST(CliReference, ColorSpacePresetOrLinear) {
  TempDir dir;
  const auto tf = dir / "grey.json";
  write_text(tf, R"([{"Name": "grey", "RGBPoints": [0, 0.5, 0.5, 0.5, 1, 0.5, 0.5, 0.5], "Points": [0, 0.2, 0.5, 0, 1, 0.2, 0.5, 0]}])");
  const std::string base = cli() + " reference " + quoted(data_file("vtk/tetraMesh.vtk")) + " --size 16x16 --tf " + quoted(tf);
  const CommandResult preset = run_command(base + " -o " + quoted(dir / "preset.exr"));
  ASSERT_EQ(preset.status, 0) << preset.err;
  const CommandResult linear = run_command(base + " --color-space linear -o " + quoted(dir / "linear.exr"));
  ASSERT_EQ(linear.status, 0) << linear.err;
  const auto a = core::read_exr(dir / "preset.exr"), b = core::read_exr(dir / "linear.exr");
  ASSERT_TRUE(a.ok() && b.ok());
  int covered = 0;
  for (int j = 0; j < 16; ++j) {
    for (int i = 0; i < 16; ++i) {
      const float alpha = a->pixel(i, j).a;
      EXPECT_NEAR(a->pixel(i, j).g, 0.5 * alpha, 1e-5) << i << "," << j;
      EXPECT_NEAR(b->pixel(i, j).g, 0.21404114048223255 * alpha, 1e-5) << i << "," << j;
      covered += alpha > 0.05;
    }
  }
  EXPECT_GT(covered, 10);
  expect_one_line_failure(run_command(base + " --color-space srgb -o " + quoted(dir / "x.exr")), "--color-space: colour space 'srgb' is neither preset nor linear");
}

// Progress goes to a terminal only, and not with --quiet: under a pseudo-terminal (script(1))
// each phase that ran longer than $PBVR_PROGRESS_AFTER (0 here) leaves its line, with the share of
// repetitions done; with stderr a pipe, or with --quiet, there is none.
TEST(CliRender, ProgressOnATerminalOnlyAndNotWithQuiet) {
  TempDir dir;
  const std::string render = cli() + " render " + quoted(data_file("vtk/tetraMesh.vtk")) + " --size 16x16 --repetitions 4 --force -o " +
                             quoted(dir / "out.png");
  const auto on_terminal = [](const std::string& command) {
    return run_command("PBVR_PROGRESS_AFTER=0 script -qec \"" + command + "\" /dev/null");
  };
  const CommandResult shown = on_terminal(render);
  ASSERT_EQ(shown.status, 0) << shown.out << shown.err;
  EXPECT_NE(shown.out.find("pbvr: reading tetraMesh.vtk"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("pbvr: rendering viridis 100%"), std::string::npos) << shown.out;
  const CommandResult quiet = on_terminal(render + " --quiet");
  ASSERT_EQ(quiet.status, 0) << quiet.out << quiet.err;
  EXPECT_EQ(quiet.out.find("pbvr: rendering"), std::string::npos) << quiet.out;
  EXPECT_NE(quiet.out.find("wrote "), std::string::npos) << quiet.out;
  const CommandResult piped = run_command("PBVR_PROGRESS_AFTER=0 " + render);
  ASSERT_EQ(piped.status, 0) << piped.err;
  EXPECT_EQ(piped.err.find("pbvr: rendering"), std::string::npos) << piped.err;
}

// MFEM writes every element with its own node copies; merging must remove every coincident node
// and keep every cell.
TEST(CliConvert, MergeNodesRemovesCoincidentNodes) {
  TempDir dir;
  const auto in = data_file("mfem/tinyzoo/Cycle000000/data.pvtu");
  const auto out = dir / "merged.vtu";
  const json before = info_json(in);
  ASSERT_GT(before["validation"]["coincident_nodes"].get<std::int64_t>(), 0);
  const CommandResult r = run_command(cli() + " convert " + quoted(in) + " " + quoted(out) + " --merge-nodes");
  ASSERT_EQ(r.status, 0) << r.err;
  const json after = info_json(out);
  EXPECT_LT(after["nodes"].get<std::int64_t>(), before["nodes"].get<std::int64_t>());
  EXPECT_EQ(after["nodes"].get<std::int64_t>(),
            before["nodes"].get<std::int64_t>() - before["validation"]["coincident_nodes"].get<std::int64_t>());
  EXPECT_EQ(after["validation"]["coincident_nodes"], 0);
  EXPECT_EQ(after["cells"], before["cells"]);
  EXPECT_EQ(after["cell_types"], before["cell_types"]);
}

TEST(CliConvert, RefusesOtherOutputTypesAndBadTolerances) {
  TempDir dir;
  const auto in = data_file("vtk/tetraMesh.vtk");
  const auto vtk = dir / "out.vtk";
  expect_one_line_failure(run_command(cli() + " convert " + quoted(in) + " " + quoted(vtk)), vtk.string());
  for (const char* tolerance : {"abc", "1e-3x", "-1", "nan"}) {
    expect_one_line_failure(run_command(cli() + " convert " + quoted(in) + " " + quoted(dir / "out.vtu") + " --merge-tolerance " + tolerance),
                            std::string("'") + tolerance + "'");
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace pbvr::test
