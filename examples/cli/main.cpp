// pbvr: particle-based volume rendering of unstructured meshes.
#include <cstdio>
#include <iostream>
#include <span>
#include <string_view>

#include "examples/cli/commands.h"

namespace {

constexpr std::string_view kUsage = R"(usage: pbvr <command> [options]

commands:
  info FILE [--json]                 describe a mesh or a .pvd series: counts, fields, bounds,
                                     validation report
  convert IN OUT.vtu [--force] [--compress] [--merge-nodes[=TOL]]
                                     write any readable mesh as VTK XML .vtu
  help                               this text
  version                            the pbvr version

files: .vtu .vts .vtr .vti .pvtu .pvd .vtk .vdb
)";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string_view command = argv[1];
  const std::span<char* const> rest(argv + 2, static_cast<std::size_t>(argc - 2));
  if (command == "info") return pbvr::cli::run_info(rest);
  if (command == "convert") return pbvr::cli::run_convert(rest);
  if (command == "help" || command == "--help" || command == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "version" || command == "--version") {
    std::cout << "pbvr " << PBVR_VERSION << "\n";
    return 0;
  }
  std::cerr << "pbvr: unknown command '" << command << "'\n" << kUsage;
  return 2;
}
