// The adaptor's options in C++ (what pbvr_options in insitu/pbvr.h becomes, and what pbvr replay
// fills from its flags), and the output file-name template.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/image/scene_setup.h"
#include "core/status.h"
#include "vk/cell_renderer.h"

namespace pbvr::insitu {

enum class Mode { node, cell };

// Where a step's work can fail, for the fault hook of the tests.
enum class Phase { mesh_setup, scalars, render, write };

struct Options {
  Mode mode = Mode::node;
  vk::CellSettings cells;  // mode cell: sampler, radius (world or pixels), particle budget
  std::filesystem::path output_dir;
  std::string file_template = "pbvr_{cycle:06d}";
  std::optional<std::string> field;  // NAME[:component]; default: the first node field
  std::string tf = "viridis";        // preset file (watched) or built-in name
  std::string device;                // selector; empty: $PBVR_DEVICE or the best
  int width = 512, height = 512;
  int repetitions = 16;
  int subpixel_level = 1;
  bool png = true, exr = false;
  bool save_data = false;
  bool overwrite = false;
  int max_failures = 3;
  std::uint32_t seed = 0;
  core::CameraOverrides camera;
  core::TfRange range;
  bool validation = false;
  double time_budget_s = 0.0;
  std::optional<double> dt;
  glm::dvec3 background{0.0};
  bool node_tf_at_particle = true;  // where node particles read the TF (core::ParticleSettings)
  // The TF's colours composited as given (ParaView's way) or in linear light (core/color/color.h);
  // PNG output follows.
  core::ColorConvention colors = core::ColorConvention::preset;
  // Watcher period; nothing: no watcher thread.
  std::optional<double> steering_interval_s = 1.0;
  // Tests only: called at the start of each phase of a step; a failing Status fails the step
  // there, as a device loss or an allocation failure would.
  std::function<core::Status(Phase)> fault;
};

// Checks ranges and the template; invalid_argument naming the option.
core::Status check_options(const Options& options);

// A parsed file-name template: "pbvr_{cycle:06d}" -> "pbvr_000012" for cycle 12.
class FileTemplate {
 public:
  // Literal text and {cycle}, {cycle:[0]Nd}, {time}, {time:[.N](f|e|g)}; at least one {cycle};
  // no '/' (files go into the output folders). invalid_argument naming the placeholder otherwise.
  static core::Result<FileTemplate> parse(std::string_view text);
  std::string format(std::int64_t cycle, double time) const;

 private:
  struct Piece {
    std::string literal;       // text, when printf_format is empty
    std::string printf_format; // "%06lld" or "%.3f"
    bool is_cycle = false;
  };
  std::vector<Piece> pieces_;
};

}  // namespace pbvr::insitu
