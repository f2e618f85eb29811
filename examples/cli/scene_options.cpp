#include "examples/cli/scene_options.h"

#include <cmath>

#include "core/geometry/geometry.h"
#include "core/io/parse.h"

namespace pbvr::cli {

namespace {

using core::Code;
using core::cat;
using core::error;

core::Result<std::vector<double>> numbers(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double v = 0;
    if (!core::io::parse_number(item, v) || !std::isfinite(v)) {
      return error(Code::invalid_argument, cat("--", option, ": '", item, "' is not a number"));
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != count) return error(Code::invalid_argument, cat("--", option, " needs ", count, " comma-separated numbers, got '", text, "'"));
  return out;
}

core::Result<glm::dvec3> vec3_option(const Args& args, const char* name) {
  PBVR_ASSIGN_OR_RETURN(const auto v, numbers(name, *args.get(name), 3));
  return glm::dvec3(v[0], v[1], v[2]);
}

}  // namespace

std::vector<OptionSpec> scene_option_specs() {
  return {{"field", true},  {"tf", true},   {"range", true},  {"step", true},   {"size", true},
          {"dt", true},     {"output", true, 'o'}, {"force", false}, {"background", true},
          {"eye", true},    {"target", true}, {"up", true},     {"fovy", true},    {"ortho", true},
          {"quiet", false}, {"color-space", true}};
}

core::Result<SceneOptions> scene_options(const Args& args, OutputKind output) {
  SceneOptions o;
  if (args.positional.size() != 1) return error(Code::invalid_argument, "expected exactly one input file");
  o.input = args.positional[0];
  o.field = args.get("field");
  o.tf_specs = args.all("tf");
  if (auto r = args.get("range")) {
    if (*r == "data") {
      o.range_from_data = true;
    } else {
      PBVR_ASSIGN_OR_RETURN(const auto v, numbers("range", *r, 2));
      if (!(v[0] < v[1])) return error(Code::invalid_argument, cat("--range: lo must be below hi, got ", *r));
      o.range = std::array<double, 2>{v[0], v[1]};
    }
  }
  if (auto s = args.get("step")) {
    std::int64_t step = 0;
    if (!core::io::parse_number(*s, step) || step < 0) return error(Code::invalid_argument, cat("--step: '", *s, "' is not a step index"));
    o.step = static_cast<std::size_t>(step);
  }
  if (auto s = args.get("size")) {
    const auto x = s->find('x');
    std::int64_t w = 0, h = 0;
    if (x == std::string::npos || !core::io::parse_number(s->substr(0, x), w) || !core::io::parse_number(s->substr(x + 1), h) ||
        w < 1 || h < 1 || w > 16384 || h > 16384) {
      return error(Code::invalid_argument, cat("--size: '", *s, "' is not WIDTHxHEIGHT with both in [1, 16384]"));
    }
    o.width = static_cast<int>(w);
    o.height = static_cast<int>(h);
  }
  if (auto d = args.get("dt")) {
    double v = 0;
    if (!core::io::parse_number(*d, v) || !(v > 0) || !std::isfinite(v)) return error(Code::invalid_argument, cat("--dt: '", *d, "' is not a positive length"));
    o.dt = v;
  }
  const auto out = args.get("output");
  if (!out) return error(Code::invalid_argument, "-o OUT.exr|OUT.png is required");
  o.output = *out;
  o.overwrite = args.has("force");
  o.quiet = args.has("quiet");
  if (args.has("background")) {
    PBVR_ASSIGN_OR_RETURN(o.background, vec3_option(args, "background"));
  }
  if (auto c = args.get("color-space")) {
    auto colors = core::parse_color_convention(*c);
    if (!colors.ok()) return error(Code::invalid_argument, cat("--color-space: ", colors.status().message));
    o.colors = *colors;
  }
  if (args.has("eye")) {
    PBVR_ASSIGN_OR_RETURN(o.camera.eye, vec3_option(args, "eye"));
  }
  if (args.has("target")) {
    PBVR_ASSIGN_OR_RETURN(o.camera.target, vec3_option(args, "target"));
  }
  if (args.has("up")) {
    PBVR_ASSIGN_OR_RETURN(o.camera.up, vec3_option(args, "up"));
  }
  if (auto f = args.get("fovy")) {
    PBVR_ASSIGN_OR_RETURN(const auto v, numbers("fovy", *f, 1));
    o.camera.fovy = v[0];
  }
  if (auto h = args.get("ortho")) {
    PBVR_ASSIGN_OR_RETURN(const auto v, numbers("ortho", *h, 1));
    o.camera.ortho = v[0];
  }
  if (o.camera.fovy && o.camera.ortho) return error(Code::invalid_argument, "--fovy and --ortho exclude each other");
  // Refused before anything is loaded or rendered; the writers check again when they rename.
  const std::size_t images = output == OutputKind::image_file ? std::max<std::size_t>(o.tf_specs.size(), 1) : 0;
  for (std::size_t k = 0; k < images; ++k) PBVR_TRY(check_new_output(numbered_output(o.output, k, images), o.overwrite));
  return o;
}

core::Result<Scene> load_scene(const SceneOptions& o) {
  Scene scene;
  if (core::io::is_series(o.input)) {
    PBVR_ASSIGN_OR_RETURN(const core::io::Series series, core::io::read_series(o.input));
    PBVR_ASSIGN_OR_RETURN(scene.loaded, core::io::read_series_step(series, o.step));
  } else {
    if (o.step != 0) return error(Code::invalid_argument, cat("--step is for .pvd series; ", o.input.string(), " is one mesh"));
    PBVR_ASSIGN_OR_RETURN(scene.loaded, core::io::read_mesh(o.input));
  }
  const core::MeshView view = scene.loaded.mesh.view();
  if (o.field) {
    PBVR_ASSIGN_OR_RETURN(scene.field, core::parse_field_selector(*o.field));
  } else {
    const core::FieldView* first = core::default_field(view);
    if (first == nullptr) return error(Code::invalid_argument, core::DataLoc{.file = o.input.string()}, "the mesh has no fields to render");
    scene.field = {first->name, core::FieldSelector::kMagnitude};
    scene.notes.push_back(cat("field: ", first->name, " (the first; choose with --field)"));
  }
  auto scalar = core::select_scalar(view, scene.field);
  if (!scalar.ok()) return error(scalar.status().code, cat(o.input.string(), ": ", scalar.status().message));
  scene.scalar = std::move(scalar).value();

  std::vector<std::string> specs = o.tf_specs;
  if (specs.empty()) specs.push_back("viridis");
  for (const std::string& spec : specs) {
    std::vector<std::string> notes;
    PBVR_ASSIGN_OR_RETURN(core::TransferFunction tf, core::load_transfer_function(spec, &notes));
    for (auto& n : notes) scene.notes.push_back(cat(spec, ": ", n));
    std::string note;
    PBVR_ASSIGN_OR_RETURN(tf, core::fit_transfer_function(std::move(tf), core::is_builtin_tf_spec(spec), {o.range, o.range_from_data},
                                                          scene.scalar, scene.field.to_string(), &note));
    if (!note.empty()) scene.notes.push_back(cat(spec, ": ", note));
    tf.convention = o.colors;
    scene.tfs.push_back(std::move(tf));
  }

  PBVR_ASSIGN_OR_RETURN(scene.camera, core::scene_camera(core::bounds(view), o.width, o.height, o.camera));
  if (o.dt) {
    scene.dt = *o.dt;
  } else {
    scene.dt = core::mean_edge_length(view);
    if (!(scene.dt > 0.0)) return error(Code::invalid_argument, "the mesh has no edges to take dt from; give --dt");
    scene.notes.push_back(cat("dt: ", scene.dt, " (the mean edge length; choose with --dt)"));
  }
  return scene;
}

core::Status check_new_output(const std::filesystem::path& path, bool overwrite) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) return error(Code::io_error, cat(path.string(), ": exists; pass --force to replace it"));
  return core::Status::success();
}

std::filesystem::path numbered_output(const std::filesystem::path& output, std::size_t index, std::size_t count) {
  if (count <= 1) return output;
  std::filesystem::path p = output;
  p.replace_filename(cat(output.stem().string(), "_", index, output.extension().string()));
  return p;
}

}  // namespace pbvr::cli
