// The adaptor in C++: file templates, options, the TF source and watcher, and whole runs on a
// 3x3x3-box tet mesh at 48x48 with R = 2 (what the solver sees, counted through Stats and the
// JSON-lines log). The device runs with validation; any message fails the test.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/image/image.h"
#include "core/io/readers.h"
#include "core/mesh/generate.h"
#include "insitu/adaptor.h"
#include "tests/core/test_util.h"

namespace pbvr::insitu {
namespace {

using core::Code;
using test::read_text;
using test::TempDir;
using test::write_text;

// A ramp preset over [0, 1] in ParaView's format, named `name`.
std::string preset(const std::string& name, double top_alpha) {
  return core::cat(R"([{"Name": ")", name, R"(", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 1, 1, 1, 0.5, 0],)",
                   R"( "Points": [0, 0, 0.5, 0, 1, )", top_alpha, R"(, 0.5, 0]}])");
}

// Write, then rename: how a user replaces the steering TF so it is never seen half-written.
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  write_text(tmp, text);
  std::filesystem::rename(tmp, path);
}

// The 3x3x3 box in tetrahedra with node field T (a wave that moves with `phase`) and cell field q.
core::Mesh box(double phase) {
  core::Mesh m = core::box_mesh({3, 3, 3}, glm::dvec3(0.0), glm::dvec3(1.0), core::BoxCells::tetrahedra);
  std::vector<double> t(static_cast<std::size_t>(m.node_count()));
  for (std::int64_t i = 0; i < m.node_count(); ++i) {
    const double* p = m.points.data_as<double>() + 3 * i;
    t[i] = 0.5 + 0.5 * std::sin(3.0 * p[0] + 2.0 * p[1] + p[2] + phase);
  }
  m.fields.push_back({"T", core::Association::node, core::DataArray::from(t)});
  m.fields.push_back({"q", core::Association::cell, core::DataArray::from(std::vector<double>(m.cell_count(), 1.0))});
  return m;
}

StepInput step(const core::Mesh& mesh, std::int64_t version, std::int64_t cycle) {
  return {mesh.view(), version, {}, cycle, 0.25 * static_cast<double>(cycle), 0.5};
}

std::vector<nlohmann::json> log_lines(const std::filesystem::path& dir) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(read_text(dir / "pbvr_log.jsonl"));
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

int count_events(const std::vector<nlohmann::json>& lines, const std::string& event) {
  int n = 0;
  for (const auto& l : lines) n += l["event"] == event ? 1 : 0;
  return n;
}

class AdaptorTest : public ::testing::Test {
 protected:
  Options options() const {
    Options o;
    o.output_dir = dir_.path() / "out";
    o.width = o.height = 48;
    o.repetitions = 2;
    o.validation = true;
    o.steering_interval_s.reset();
    return o;
  }
  // An adaptor the fixture owns and checks for validation messages when the test ends.
  Adaptor* checked(Options o) {
    auto a = Adaptor::create(std::move(o));
    EXPECT_TRUE(a.ok()) << a.status().message;
    if (!a.ok()) return nullptr;
    adaptors_.push_back(std::move(a).value());
    return adaptors_.back().get();
  }
  void TearDown() override {
    for (const auto& a : adaptors_) EXPECT_EQ(a->stats().validation_messages, 0);
    adaptors_.clear();
  }
  TempDir dir_;
  std::vector<std::unique_ptr<Adaptor>> adaptors_;
};

TEST(FileTemplate, FormatsCycleAndTime) {
  auto t = FileTemplate::parse("run_{cycle:06d}_t{time:.3f}");
  ASSERT_TRUE(t.ok()) << t.status().message;
  EXPECT_EQ(t->format(12, 0.5), "run_000012_t0.500");
  EXPECT_EQ(FileTemplate::parse("s{cycle}")->format(7, 0.0), "s7");
  EXPECT_EQ(FileTemplate::parse("{cycle:4d}{time:g}")->format(7, 1.5), "   71.5");
  // A wide field is formatted whole, never cut (it was, at 63 characters).
  const auto wide = FileTemplate::parse("x{cycle:99d}");
  ASSERT_TRUE(wide.ok()) << wide.status().message;
  EXPECT_EQ(wide->format(12, 0.0), "x" + std::string(97, ' ') + "12");
}

TEST(FileTemplate, RefusesWhatItCannotFormat) {
  for (const char* bad : {"img", "img_{step}", "{cycle:x}", "{cycle:06d", "a}{cycle}", "dir/{cycle}", "{time:.f}{cycle}", "{cycle:123d}",
                          "{cycle:99d}{cycle:99d}{cycle:9d}"}) {
    auto t = FileTemplate::parse(bad);
    EXPECT_FALSE(t.ok()) << bad;
    EXPECT_EQ(t.status().code, Code::invalid_argument) << bad;
  }
}

TEST(CheckOptions, NamesTheOption) {
  Options o;
  o.output_dir = "out";
  EXPECT_TRUE(check_options(o).ok());
  o.repetitions = 0;
  EXPECT_NE(check_options(o).message.find("repetitions"), std::string::npos);
  o.repetitions = 4;
  o.png = false;
  EXPECT_NE(check_options(o).message.find("outputs"), std::string::npos);
  o.png = true;
  o.camera.fovy = 30.0;
  o.camera.ortho = 2.0;
  EXPECT_FALSE(check_options(o).ok());
}

TEST(TfSource, AppliesRenamedFilesAndKeepsTheOldOneOnTornFiles) {
  TempDir dir;
  const auto path = dir / "tf.json";
  write_text(path, preset("first", 0.5));
  auto source = TfSource::open(path.string());
  ASSERT_TRUE(source.ok()) << source.status().message;
  EXPECT_TRUE(source->is_file());
  auto unchanged = source->poll();
  ASSERT_TRUE(unchanged.ok());
  EXPECT_FALSE(unchanged->has_value());

  write_atomically(path, preset("second", 0.9));
  auto changed = source->poll();
  ASSERT_TRUE(changed.ok()) << changed.status().message;
  ASSERT_TRUE(changed->has_value());
  EXPECT_EQ((*changed)->name, "second");
  EXPECT_EQ(source->revision(), 1);

  // A writer caught half-way: the file parses to nothing; the TF stays, and says so once.
  const std::string full = preset("third", 0.2);
  write_text(path, full.substr(0, full.size() / 2));
  auto torn = source->poll();
  EXPECT_FALSE(torn.ok());
  EXPECT_NE(torn.status().message.find(path.string()), std::string::npos) << torn.status().message;
  EXPECT_EQ(source->current().name, "second");
  EXPECT_TRUE(source->poll().ok());
  write_text(path, full);
  auto fixed = source->poll();
  ASSERT_TRUE(fixed.ok() && fixed->has_value());
  EXPECT_EQ((*fixed)->name, "third");
}

// A TF path that turns into a device (a symlink to /dev/zero) or a file beyond the bound is
// refused at once, without reading it, and the TF stays.
TEST(TfSource, RefusesDevicesAndHugeFiles) {
  TempDir dir;
  const auto path = dir / "tf.json";
  write_text(path, preset("first", 0.5));
  auto source = TfSource::open(path.string());
  ASSERT_TRUE(source.ok()) << source.status().message;
  const auto link = dir / "zero.json";
  std::filesystem::create_symlink("/dev/zero", link);
  std::filesystem::rename(link, path);
  auto device = source->poll();
  ASSERT_FALSE(device.ok());
  EXPECT_NE(device.status().message.find("not a regular file"), std::string::npos) << device.status().message;
  EXPECT_EQ(source->current().name, "first");
  EXPECT_FALSE(TfSource::open(path.string()).ok());

  std::filesystem::remove(path);
  write_text(path, "{}");
  std::filesystem::resize_file(path, core::kMaxTransferFunctionFileBytes + 1);  // sparse: nothing is written
  auto huge = source->poll();
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message.find("more than the"), std::string::npos) << huge.status().message;
  EXPECT_EQ(source->current().name, "first");
}

TEST(TfSource, BuiltinPresetIsNotWatched) {
  auto source = TfSource::open("inferno");
  ASSERT_TRUE(source.ok());
  EXPECT_TRUE(source->builtin());
  EXPECT_FALSE(source->poll()->has_value());
}

TEST(Watcher, ChecksOnItsOwnThreadWhenPoked) {
  std::thread::id checker;
  int checks = 0;
  // An interval far beyond the test: only check_now makes it run.
  Watcher watcher(std::chrono::hours(1), [&] {
    checker = std::this_thread::get_id();
    ++checks;
  });
  ASSERT_TRUE(watcher.check_now(std::chrono::seconds(30)));
  ASSERT_TRUE(watcher.check_now(std::chrono::seconds(30)));
  EXPECT_EQ(checks, 2);
  EXPECT_NE(checker, std::this_thread::get_id());
}

TEST_F(AdaptorTest, FieldsOnlyStepsDoNoPerMeshWork) {
  auto a = checked(options());
  ASSERT_TRUE(a);
  const core::Mesh m0 = box(0.0), m1 = box(0.5), m2 = box(1.0);
  ASSERT_TRUE(a->execute(step(m0, 7, 0)).ok()) << a->last_error();
  ASSERT_TRUE(a->execute(step(m1, 7, 1)).ok()) << a->last_error();
  ASSERT_TRUE(a->execute(step(m2, 7, 2)).ok()) << a->last_error();
  Stats s = a->stats();
  EXPECT_EQ(s.mesh_setups, 1u);
  EXPECT_EQ(s.scalar_updates, 2u);
  EXPECT_EQ(s.renders, 3u);
  // A new version is a new mesh.
  ASSERT_TRUE(a->execute(step(m2, 8, 3)).ok()) << a->last_error();
  EXPECT_EQ(a->stats().mesh_setups, 2u);

  const auto out = options().output_dir;
  EXPECT_TRUE(std::filesystem::exists(out / "pbvr.cdb/image/pbvr_000002.png"));
  const auto lines = log_lines(out);
  ASSERT_EQ(count_events(lines, "step"), 4);
  EXPECT_TRUE(lines[0]["mesh_setup"].get<bool>());
  EXPECT_FALSE(lines[1]["mesh_setup"].get<bool>());
  EXPECT_EQ(lines[1]["phases_s"]["mesh_setup"].get<double>(), 0.0);
  EXPECT_GT(lines[1]["phases_s"]["scalars"].get<double>(), 0.0);
  // The share of the solver's 0.5 s step.
  EXPECT_NEAR(lines[1]["render_share"].get<double>(), lines[1]["total_s"].get<double>() / 0.5, 1e-12);
  const std::string csv = read_text(out / "pbvr.cdb/data.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time,cycle,field,tf,FILE");
  EXPECT_NE(csv.find("\n0.5,2,T,viridis,image/pbvr_000002.png\n"), std::string::npos) << csv;
}

TEST_F(AdaptorTest, FieldsOnlyStepRendersWhatAFreshSetupRenders) {
  Options o = options();
  o.png = false;
  o.exr = true;
  o.range.range = std::array<double, 2>{0.0, 1.0};
  auto updated = checked(o);
  const core::Mesh m0 = box(0.0), m1 = box(0.7);
  ASSERT_TRUE(updated->execute(step(m0, 1, 0)).ok()) << updated->last_error();
  ASSERT_TRUE(updated->execute(step(m1, 1, 1)).ok()) << updated->last_error();
  o.output_dir = dir_.path() / "fresh";
  auto fresh = checked(o);
  ASSERT_TRUE(fresh->execute(step(m1, 1, 1)).ok()) << fresh->last_error();
  auto a = core::read_exr(dir_.path() / "out/pbvr.cdb/image/pbvr_000001.exr");
  auto b = core::read_exr(dir_.path() / "fresh/pbvr.cdb/image/pbvr_000001.exr");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(core::compare_rgb(*a, *b)->max_abs, 0.0);
}

TEST_F(AdaptorTest, MeshTurningBadAtStepKFailsThatStepOnly) {
  auto a = checked(options());
  const core::Mesh good = box(0.0);
  core::Mesh bad = box(0.3);
  bad.connectivity[4 * 5 + 2] = bad.node_count() + 3;  // cell 5 points past the nodes
  ASSERT_TRUE(a->execute(step(good, 1, 0)).ok());
  ASSERT_TRUE(a->execute(step(good, 1, 1)).ok());
  const core::Status s = a->execute(step(bad, 2, 2));
  EXPECT_EQ(s.code, Code::invalid_argument);
  EXPECT_NE(s.message.find("step 2"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("cell 5"), std::string::npos) << s.message;
  EXPECT_EQ(a->last_error(), s.message);
  // The solver goes on, and so does rendering.
  ASSERT_TRUE(a->execute(step(good, 3, 3)).ok()) << a->last_error();
  const Stats st = a->stats();
  EXPECT_EQ(st.failures, 1u);
  EXPECT_FALSE(st.disabled);
  EXPECT_EQ(count_events(log_lines(options().output_dir), "error"), 1);
}

TEST_F(AdaptorTest, ConsecutiveFailuresDisableRenderingWithOneMessage) {
  Options o = options();
  o.max_failures = 2;
  o.field = "missing";
  auto a = checked(o);
  const core::Mesh m = box(0.0);
  const core::Status first = a->execute(step(m, 1, 0));
  EXPECT_EQ(first.code, Code::invalid_argument);
  EXPECT_NE(first.message.find("field 'missing'"), std::string::npos) << first.message;
  EXPECT_FALSE(a->disabled());
  const core::Status second = a->execute(step(m, 1, 1));
  EXPECT_NE(second.message.find("rendering disabled after 2"), std::string::npos) << second.message;
  EXPECT_TRUE(a->disabled());
  for (int k = 2; k < 5; ++k) EXPECT_FALSE(a->execute(step(m, 1, k)).ok());
  const auto lines = log_lines(o.output_dir);
  EXPECT_EQ(count_events(lines, "disabled"), 1);
  EXPECT_EQ(count_events(lines, "error"), 2);
  EXPECT_EQ(a->stats().steps, 2u);
}

TEST_F(AdaptorTest, DeviceLossAndOutOfMemoryFailTheStepAndRecover) {
  Options o = options();
  int step_no = 0;
  o.fault = [&step_no](Phase phase) {
    if (step_no == 1 && phase == Phase::render) return core::error(Code::device_error, "vkQueueSubmit: VK_ERROR_DEVICE_LOST (injected)");
    if (step_no == 3 && phase == Phase::scalars) return core::error(Code::out_of_memory, "vkAllocateMemory: VK_ERROR_OUT_OF_DEVICE_MEMORY (injected)");
    return core::Status::success();
  };
  auto a = checked(o);
  const core::Mesh m = box(0.0);
  std::vector<Code> codes;
  for (step_no = 0; step_no < 5; ++step_no) codes.push_back(a->execute(step(m, 1, step_no)).code);
  EXPECT_EQ(codes, (std::vector<Code>{Code::ok, Code::device_error, Code::ok, Code::out_of_memory, Code::ok}));
  // After each failure the mesh was set up again (on a new device after the loss).
  EXPECT_EQ(a->stats().mesh_setups, 3u);
  EXPECT_EQ(a->stats().renders, 3u);
}

TEST_F(AdaptorTest, SteeringRerendersTheLatestStepFromTheWatcherThread) {
  const auto tf = dir_.path() / "steer.json";
  write_text(tf, preset("before", 0.6));
  Options o = options();
  o.tf = tf.string();
  o.steering_interval_s = 3600.0;  // only the test's pokes wake the watcher
  auto a = checked(o);
  const core::Mesh m = box(0.0);
  ASSERT_TRUE(a->execute(step(m, 1, 4)).ok()) << a->last_error();
  ASSERT_TRUE(a->run_watcher_check(std::chrono::seconds(60)));
  EXPECT_EQ(a->stats().steering_renders, 0u);  // nothing changed

  write_atomically(tf, preset("after", 0.9));
  ASSERT_TRUE(a->run_watcher_check(std::chrono::seconds(60)));
  Stats s = a->stats();
  EXPECT_EQ(s.tf_changes, 1u);
  EXPECT_EQ(s.steering_renders, 1u);
  const auto out = o.output_dir;
  EXPECT_TRUE(std::filesystem::exists(out / "pbvr.cdb/image/pbvr_000004_tf1.png"));
  EXPECT_NE(read_text(out / "pbvr.cdb/data.csv").find("\n1,4,T,after,image/pbvr_000004_tf1.png\n"), std::string::npos);

  // A torn write is reported and the TF kept: the next step renders with "after".
  write_text(tf, R"([{"Name": "torn", "RGBPoints": [0, 0)");
  ASSERT_TRUE(a->run_watcher_check(std::chrono::seconds(60)));
  EXPECT_NE(a->last_error().find("steer.json"), std::string::npos) << a->last_error();
  EXPECT_EQ(a->stats().steering_renders, 1u);
  ASSERT_TRUE(a->execute(step(m, 1, 5)).ok()) << a->last_error();
  const auto lines = log_lines(out);
  EXPECT_EQ(lines.back()["tf"], "after");
  EXPECT_EQ(count_events(lines, "steer"), 1);
  EXPECT_EQ(count_events(lines, "steer_error"), 1);
}

TEST_F(AdaptorTest, TfChangeSeenAtAStepAppliesToIt) {
  const auto tf = dir_.path() / "tf.json";
  write_text(tf, preset("one", 0.6));
  Options o = options();
  o.tf = tf.string();
  auto a = checked(o);
  const core::Mesh m = box(0.0);
  ASSERT_TRUE(a->execute(step(m, 1, 0)).ok());
  write_atomically(tf, preset("two", 0.6));
  ASSERT_TRUE(a->execute(step(m, 1, 1)).ok());
  EXPECT_EQ(log_lines(o.output_dir).back()["tf"], "two");
  EXPECT_EQ(a->stats().steering_renders, 0u);
}

TEST_F(AdaptorTest, RefusesAnEarlierRunsOutputUnlessOverwrite) {
  ASSERT_TRUE(Adaptor::create(options()).ok());
  auto again = Adaptor::create(options());
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code, Code::io_error);
  EXPECT_NE(again.status().message.find("earlier run"), std::string::npos) << again.status().message;
  Options o = options();
  o.overwrite = true;
  EXPECT_TRUE(Adaptor::create(o).ok());
}

// Mode cell: every step with cell particles (fields-only steps keep the cells on the device and
// render what a fresh setup renders), and a TF change re-renders the latest step at once with
// node particles, the cheap preview.
TEST_F(AdaptorTest, CellModeRendersStepsAndSteersWithTheNodePreview) {
  const auto tf = dir_.path() / "steer.json";
  write_text(tf, preset("before", 0.6));
  Options o = options();
  o.mode = Mode::cell;
  o.cells.radius_pixels = 1.5;
  o.tf = tf.string();
  o.range.range = std::array<double, 2>{0.0, 1.0};
  o.exr = true;
  o.steering_interval_s = 3600.0;
  auto a = checked(o);
  const core::Mesh m0 = box(0.0), m1 = box(0.7);
  ASSERT_TRUE(a->execute(step(m0, 1, 0)).ok()) << a->last_error();
  ASSERT_TRUE(a->execute(step(m1, 1, 1)).ok()) << a->last_error();
  EXPECT_EQ(a->stats().mesh_setups, 1u);
  EXPECT_EQ(a->stats().scalar_updates, 1u);
  auto lines = log_lines(o.output_dir);
  EXPECT_EQ(lines.back()["mode"], "cell");
  EXPECT_GT(lines.back()["particles_drawn"].get<std::uint64_t>(), 0u);

  Options fresh_options = o;
  fresh_options.output_dir = dir_.path() / "fresh";
  auto fresh = checked(fresh_options);
  ASSERT_TRUE(fresh->execute(step(m1, 1, 1)).ok()) << fresh->last_error();
  auto updated_image = core::read_exr(o.output_dir / "pbvr.cdb/image/pbvr_000001.exr");
  auto fresh_image = core::read_exr(fresh_options.output_dir / "pbvr.cdb/image/pbvr_000001.exr");
  ASSERT_TRUE(updated_image.ok() && fresh_image.ok());
  EXPECT_EQ(core::compare_rgb(*updated_image, *fresh_image)->max_abs, 0.0);
  double centre = 0.0;  // the box covers the centre: the mean opacity of its 9 x 9 pixels
  for (int j = 20; j < 29; ++j) {
    for (int i = 20; i < 29; ++i) centre += updated_image->pixel(i, j).a / 81.0;
  }
  EXPECT_GT(centre, 0.05);

  write_atomically(tf, preset("after", 0.9));
  ASSERT_TRUE(a->run_watcher_check(std::chrono::seconds(60)));
  EXPECT_EQ(a->stats().steering_renders, 1u);
  lines = log_lines(o.output_dir);
  EXPECT_EQ(lines.back()["event"], "steer");
  EXPECT_EQ(lines.back()["mode"], "node");
  EXPECT_TRUE(std::filesystem::exists(o.output_dir / "pbvr.cdb/image/pbvr_000001_tf1.exr"));
}

// A cell field has no node values: cell mode renders it, and steering re-renders with cells.
TEST_F(AdaptorTest, CellModeRendersACellFieldAndSteersWithCells) {
  const auto tf = dir_.path() / "steer.json";
  write_text(tf, preset("before", 0.6));
  Options o = options();
  o.mode = Mode::cell;
  o.field = "q";
  o.tf = tf.string();
  o.steering_interval_s = 3600.0;
  auto a = checked(o);
  ASSERT_TRUE(a->execute(step(box(0.0), 1, 0)).ok()) << a->last_error();
  write_atomically(tf, preset("after", 0.9));
  ASSERT_TRUE(a->run_watcher_check(std::chrono::seconds(60)));
  const auto lines = log_lines(o.output_dir);
  EXPECT_EQ(lines.back()["event"], "steer");
  EXPECT_EQ(lines.back()["mode"], "cell");
}

TEST(CheckOptions, CellModeNeedsARadius) {
  Options o;
  o.output_dir = "out";
  o.mode = Mode::cell;
  o.cells.radius_pixels = 0.0;
  const core::Status s = check_options(o);
  EXPECT_EQ(s.code, Code::invalid_argument);
  EXPECT_NE(s.message.find("needs a particle radius"), std::string::npos) << s.message;
}

TEST_F(AdaptorTest, SavedStepsFormAPvdSeries) {
  Options o = options();
  o.save_data = true;
  auto a = checked(o);
  const core::Mesh m0 = box(0.0), m1 = box(1.0);
  ASSERT_TRUE(a->execute(step(m0, 1, 0)).ok()) << a->last_error();
  ASSERT_TRUE(a->execute(step(m1, 1, 1)).ok()) << a->last_error();
  auto series = core::io::read_series(o.output_dir / "pbvr.pvd");
  ASSERT_TRUE(series.ok()) << series.status().message;
  ASSERT_EQ(series->steps.size(), 2u);
  EXPECT_DOUBLE_EQ(series->steps[1].time, 0.25);
  auto last = core::io::read_series_step(*series, 1);
  ASSERT_TRUE(last.ok()) << last.status().message;
  EXPECT_EQ(last->mesh.cell_count(), m1.cell_count());
  EXPECT_DOUBLE_EQ(last->mesh.find_field("T")->data.get(5, 0), m1.find_field("T")->data.get(5, 0));
}

TEST_F(AdaptorTest, UnsharedNodesAreMergedAndGhostCellsNotDrawn) {
  // Two tetrahedra sharing a face, each with its own copies of the face's nodes (as MFEM writes
  // elements), and a third far away marked DUPLICATECELL (another rank's): the image must be
  // that of the two tetrahedra on shared nodes alone.
  const std::vector<double> corners = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  const std::vector<double> t = {0, 1, 0.5, 0.2, 0.8};
  core::Mesh split;
  std::vector<double> points;
  std::vector<double> values;
  for (int node : {0, 1, 2, 3, 1, 2, 3, 4, 0, 1, 2, 3}) {
    points.insert(points.end(), corners.begin() + 3 * node, corners.begin() + 3 * node + 3);
    values.push_back(t[node]);
  }
  for (int k = 8 * 3; k < 12 * 3; k += 3) points[k] += 5.0;
  split.points = core::DataArray::from(points, 3);
  split.add_cell(core::CellType::tetra, std::vector<std::int64_t>{0, 1, 2, 3});
  split.add_cell(core::CellType::tetra, std::vector<std::int64_t>{7, 4, 5, 6});
  split.add_cell(core::CellType::tetra, std::vector<std::int64_t>{8, 9, 10, 11});
  split.fields.push_back({"T", core::Association::node, core::DataArray::from(values)});
  split.ghost_cells = {0, 0, 1};

  core::Mesh shared;
  shared.points = core::DataArray::from(corners, 3);
  shared.add_cell(core::CellType::tetra, std::vector<std::int64_t>{0, 1, 2, 3});
  shared.add_cell(core::CellType::tetra, std::vector<std::int64_t>{4, 1, 2, 3});
  shared.fields.push_back({"T", core::Association::node, core::DataArray::from(t)});

  Options o = options();
  o.png = false;
  o.exr = true;
  o.range.range = std::array<double, 2>{0.0, 1.0};
  o.camera.eye = glm::dvec3(2.0, 1.5, 3.0);
  o.camera.target = glm::dvec3(0.4);
  o.dt = 0.5;  // the default (mean edge length) would count the ghost's edges
  auto a = checked(o);
  ASSERT_TRUE(a->execute(step(split, 1, 0)).ok()) << a->last_error();
  o.output_dir = dir_.path() / "shared";
  auto b = checked(o);
  ASSERT_TRUE(b->execute(step(shared, 1, 0)).ok()) << b->last_error();
  auto ia = core::read_exr(dir_.path() / "out/pbvr.cdb/image/pbvr_000000.exr");
  auto ib = core::read_exr(dir_.path() / "shared/pbvr.cdb/image/pbvr_000000.exr");
  ASSERT_TRUE(ia.ok() && ib.ok());
  EXPECT_GT(log_lines(dir_.path() / "shared").back()["particles_drawn"].get<int>(), 0);
  EXPECT_EQ(core::compare_rgb(*ia, *ib)->max_abs, 0.0);
}

}  // namespace
}  // namespace pbvr::insitu
