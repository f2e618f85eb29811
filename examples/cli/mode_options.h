// The particle process of pbvr render and pbvr replay: --mode node|cell, where node particles
// read the TF (--tf-at particle|node) and the cell mode's options (--sampler, --radius |
// --radius-pixels, --max-particles); an option of the other mode is refused rather than silently
// ignored.
#pragma once

#include <initializer_list>
#include <vector>

#include "examples/cli/args.h"
#include "vk/cell_renderer.h"

namespace pbvr::cli {

struct ModeChoice {
  bool cell = false;
  bool node_tf_at_particle = true;  // --tf-at
  vk::CellSettings cells;
};

// The valued options mode_options() reads.
std::vector<OptionSpec> mode_option_specs();

// `node_only`: the command's other options that apply to the node mode only.
core::Result<ModeChoice> mode_options(const Args& args, std::initializer_list<const char*> node_only);

}  // namespace pbvr::cli
