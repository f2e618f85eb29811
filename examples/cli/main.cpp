// pbvr: particle-based volume rendering of unstructured meshes.
#include <iostream>
#include <span>
#include <string>
#include <string_view>

#include "core/io/readers.h"
#include "examples/cli/commands.h"
#include "examples/cli/huge_pages.h"
namespace {

constexpr std::string_view kUsage = R"(usage: pbvr <command> [options]

commands:
  info FILE [--json] [--vdb-grid NAME]
                                     describe a mesh or a .pvd series: counts, fields, bounds,
                                     validation report
  convert IN OUT.vtu [--force] [--compress] [--merge-nodes] [--merge-tolerance D] [--vdb-grid NAME]
                                     write any readable mesh as VTK XML .vtu; --merge-tolerance
                                     implies --merge-nodes (default: 1e-6 of the bounding-box
                                     diagonal); --vdb-grid picks the grid of a .vdb
  reference FILE [--field NAME] [--tf TF.json|PRESET ...] [--range lo,hi|data] [--step N]
            [--eye x,y,z] [--target x,y,z] [--up x,y,z] [--fovy DEG | --ortho HEIGHT]
            [--size WxH] [--dt DT] [--subpixel L] [--tolerance T] [--background r,g,b]
            [--color-space preset|linear] -o OUT.exr|OUT.png [--force] [--quiet]
                                     render the exact emission-absorption integral (CPU ray caster)
  render FILE [the reference options] [--mode node|cell] [--repetitions R] [--subpixel L]
            [--seed S] [--auto RMSE|PSNRdB] [--device SEL] [--report FILE.json]
            node mode: [--density claim|dual] [--tf-at particle|node] [--shading] [--radius-cap PX]
            [--line-radius W] [--line-radius-px P] [--merge-nodes auto|on|off]
            cell mode: [--sampler uniform|metropolis|rejection] [--radius W | --radius-pixels P]
            [--max-particles N]
                                     particle-based volume rendering on Vulkan; several --tf give
                                     one image per TF (OUT_0, OUT_1, ...), the TF-change path
  replay SERIES.pvd [--field NAME] [--tf TF.json|PRESET] [--range lo,hi|data] [camera, --size, --dt,
            --background, --color-space as for reference] [--mode node|cell] [--tf-at particle|node]
            [cell mode options as for render]
            [--repetitions R] [--subpixel L] [--seed S]
            [--steps a:b:c] [--exr] [--device SEL] [--distribute steps|image] -o DIR [--force]
                                     re-render a time series through the in-situ adaptor: images,
                                     Cinema index (DIR/pbvr.cdb) and step log as a solver's run
  compare A.exr B.exr [--json]       RMSE and PSNR over RGB
  devices [--device SEL]             the Vulkan devices and which one pbvr uses
  help                               this text
  version                            the pbvr version

reference and render show a phase that runs longer than 2 s on stderr (its name, the share done,
the time so far) when stderr is a terminal; --quiet turns that off

under mpirun -np N: render splits the mesh among the ranks and composites their particles per
repetition (the image one rank gives); replay --distribute steps deals the steps to the ranks
(DIR/rankR each), --distribute image renders each step on all ranks together (into DIR)
)";

}  // namespace

int main(int argc, char** argv) {
  pbvr::cli::prefer_huge_pages(argv);
  if (argc < 2) return pbvr::cli::report_failure("no command given; 'pbvr help' lists them");
  const std::string_view command = argv[1];
  const std::span<char* const> rest(argv + 2, static_cast<std::size_t>(argc - 2));
  // The library returns Status; what can still throw here (allocation, the JSON printer) must end
  // in the same one-line report, not in std::terminate.
  try {
    if (command == "info") return pbvr::cli::run_info(rest);
    if (command == "convert") return pbvr::cli::run_convert(rest);
    if (command == "reference") return pbvr::cli::run_reference(rest);
    if (command == "render") return pbvr::cli::run_render(rest);
    if (command == "replay") return pbvr::cli::run_replay(rest);
    if (command == "compare") return pbvr::cli::run_compare(rest);
    if (command == "devices") return pbvr::cli::run_devices(rest);
  } catch (const std::exception& e) {
    return pbvr::cli::report_failure(std::string(command) + ": " + e.what());
  }
  if (command == "help" || command == "--help" || command == "-h") {
    std::cout << kUsage << "\nfiles:";
    for (const auto& extension : pbvr::core::io::supported_extensions()) std::cout << " " << extension;
    std::cout << "\n";
    return 0;
  }
  if (command == "version" || command == "--version") {
    std::cout << "pbvr " << PBVR_VERSION << "\n";
    return 0;
  }
  return pbvr::cli::report_failure("unknown command '" + std::string(command) + "'; 'pbvr help' lists them");
}
