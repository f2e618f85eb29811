#include "examples/cli/mode_options.h"

namespace pbvr::cli {

using core::cat;
using core::Code;
using core::error;

namespace {
constexpr const char* kCellOnly[] = {"sampler", "radius", "radius-pixels", "max-particles"};
}  // namespace

std::vector<OptionSpec> mode_option_specs() {
  std::vector<OptionSpec> specs = {{"mode", true}, {"tf-at", true}};
  for (const char* name : kCellOnly) specs.push_back({name, true});
  return specs;
}

core::Result<ModeChoice> mode_options(const Args& args, std::initializer_list<const char*> node_only) {
  const std::string mode = args.get("mode").value_or("node");
  if (mode != "node" && mode != "cell") return error(Code::invalid_argument, cat("--mode: '", mode, "' is neither node nor cell"));
  ModeChoice choice;
  choice.cell = mode == "cell";
  for (const char* name : node_only) {
    if (choice.cell && args.has(name)) return error(Code::invalid_argument, cat("--", name, " applies to --mode node only"));
  }
  if (choice.cell && args.has("tf-at")) return error(Code::invalid_argument, "--tf-at applies to --mode node only");
  const std::string tf_at = args.get("tf-at").value_or("particle");
  if (tf_at != "particle" && tf_at != "node") return error(Code::invalid_argument, cat("--tf-at: '", tf_at, "' is neither particle nor node"));
  choice.node_tf_at_particle = tf_at == "particle";
  for (const char* name : kCellOnly) {
    if (!choice.cell && args.has(name)) return error(Code::invalid_argument, cat("--", name, " applies to --mode cell only"));
  }
  if (args.has("radius") && args.has("radius-pixels")) return error(Code::invalid_argument, "--radius and --radius-pixels exclude each other");
  vk::CellSettings& c = choice.cells;
  const std::string sampler = args.get("sampler").value_or("uniform");
  if (sampler == "uniform") c.sampler = vk::Sampler::uniform;
  else if (sampler == "metropolis") c.sampler = vk::Sampler::metropolis;
  else if (sampler == "rejection") c.sampler = vk::Sampler::rejection;
  else return error(Code::invalid_argument, cat("--sampler: '", sampler, "' is not uniform, metropolis or rejection"));
  PBVR_ASSIGN_OR_RETURN(c.radius, real_option(args, "radius", 0.0));
  PBVR_ASSIGN_OR_RETURN(c.radius_pixels, real_option(args, "radius-pixels", 1.0));
  PBVR_ASSIGN_OR_RETURN(const double budget, real_option(args, "max-particles", 0.0));
  if (c.radius < 0.0 || !(c.radius_pixels > 0.0)) return error(Code::invalid_argument, "--radius and --radius-pixels must be positive");
  if (!(budget >= 0.0)) return error(Code::invalid_argument, cat("--max-particles: ", budget, " is negative"));
  c.max_particles = static_cast<std::uint64_t>(budget);
  return choice;
}

}  // namespace pbvr::cli
