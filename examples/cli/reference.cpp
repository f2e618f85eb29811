// pbvr reference FILE --field NAME --tf TF.json [--range lo,hi|data] [camera] --size WxH --dt DT
//                -o OUT.exr|OUT.png [--subpixel L] [--tolerance T] [--background r,g,b] [--force]
#include <iostream>

#include "core/reference/reference.h"
#include "examples/cli/commands.h"
#include "examples/cli/progress.h"
#include "examples/cli/scene_options.h"

namespace pbvr::cli {

int run_reference(std::span<char* const> argv) {
  std::vector<OptionSpec> specs = scene_option_specs();
  specs.push_back({"subpixel", true});
  specs.push_back({"tolerance", true});
  auto args = parse_args(argv, specs, "reference");
  if (!args.ok()) return report_failure(args.status().message);
  auto options = scene_options(*args);
  if (!options.ok()) return report_failure(options.status().message);
  core::ReferenceOptions reference;
  if (auto l = args->get("subpixel")) {
    try {
      reference.subpixel_level = std::stoi(*l);
    } catch (const std::exception&) {
      return report_failure(core::cat("--subpixel: '", *l, "' is not an integer"));
    }
  }
  if (auto t = args->get("tolerance")) {
    try {
      reference.tolerance = std::stod(*t);
    } catch (const std::exception&) {
      return report_failure(core::cat("--tolerance: '", *t, "' is not a number"));
    }
  }
  Progress progress(Progress::wanted(options->quiet));
  progress.begin(core::cat("reading ", options->input.filename().string()));
  auto scene = load_scene(*options);
  progress.end();
  if (!scene.ok()) return report_failure(scene.status().message);
  for (const auto& note : scene->notes) std::cerr << "pbvr: " << note << "\n";
  reference.dt = scene->dt;
  reference.background = options->background;
  progress.begin("building the ray caster's cell tree");
  auto prepared = core::ReferenceScene::build(scene->loaded.mesh.view(), scene->scalar);
  progress.end();
  if (!prepared.ok()) return report_failure(prepared.status().message);
  for (std::size_t k = 0; k < scene->tfs.size(); ++k) {
    core::ReferenceStats stats;
    progress.begin(core::cat("ray casting ", scene->tfs[k].name));
    auto image = prepared->render(scene->tfs[k], scene->camera, reference, &stats);
    progress.end();
    if (!image.ok()) return report_failure(image.status().message);
    const auto out = numbered_output(options->output, k, scene->tfs.size());
    if (auto s = core::write_image(*image, out, options->overwrite, options->colors); !s.ok()) return report_failure(s.message);
    std::cout << "wrote " << out.string() << " (" << image->width << "x" << image->height << ", " << stats.rays << " rays, "
              << stats.cell_intervals << " cell pieces, " << stats.seconds << " s)\n";
  }
  return 0;
}

}  // namespace pbvr::cli
