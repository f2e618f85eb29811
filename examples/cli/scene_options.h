// Options every image-making command shares (pbvr reference now, pbvr render next): the mesh
// and its field, transfer functions, camera, image size, dt, output.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/image/scene_setup.h"
#include "core/io/readers.h"
#include "core/mesh/mesh.h"
#include "examples/cli/args.h"

namespace pbvr::cli {

// The option specs of scene_options(), to be listed with a command's own.
std::vector<OptionSpec> scene_option_specs();

struct SceneOptions {
  std::filesystem::path input;
  std::optional<std::string> field;     // --field NAME[:component]; default: the first node field
  std::vector<std::string> tf_specs;    // --tf, repeatable; default: the built-in "viridis"
  std::optional<std::array<double, 2>> range;  // --range lo,hi; "data" = the field's range
  bool range_from_data = false;
  std::size_t step = 0;                 // --step for .pvd series
  int width = 512, height = 512;        // --size WxH
  std::optional<double> dt;             // --dt; default: the mean edge length
  std::filesystem::path output;         // -o / --output
  bool overwrite = false;               // --force
  bool quiet = false;                   // --quiet: no progress on stderr
  glm::dvec3 background{0.0};           // --background r,g,b (in the images' convention)
  // --color-space preset|linear: the TFs' colours composited as given (ParaView's way, the
  // default) or in linear light; PNG output encodes accordingly (core/color/color.h).
  core::ColorConvention colors = core::ColorConvention::preset;
  // Camera flags; anything not given comes from the default camera.
  core::CameraOverrides camera;
};

// What -o names: one image file (refused when it exists, unless --force), or the directory a
// command writes a series of outputs into (the command checks those itself).
enum class OutputKind { image_file, directory };

core::Result<SceneOptions> scene_options(const Args& args, OutputKind output = OutputKind::image_file);

// What the options resolve to on a loaded mesh.
struct Scene {
  core::io::LoadedMesh loaded;
  core::FieldSelector field;
  core::ScalarField scalar;
  std::vector<core::TransferFunction> tfs;
  core::Camera camera;
  double dt = 0.0;
  std::vector<std::string> notes;  // what was chosen by default, for the user
};

core::Result<Scene> load_scene(const SceneOptions& options);

// OUT with _0, _1, ... before the extension when there are several images.
std::filesystem::path numbered_output(const std::filesystem::path& output, std::size_t index, std::size_t count);

// An output file may be written: it does not exist, or `overwrite` (--force) says to replace it.
// Checked before any work; the writers check again when they rename into place.
core::Status check_new_output(const std::filesystem::path& path, bool overwrite);

}  // namespace pbvr::cli
