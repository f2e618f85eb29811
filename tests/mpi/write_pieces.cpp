// pbvr_test_write_pieces MESH OUT_DIR PIECES: MESH split into PIECES parts as a parallel writer
// leaves them (core/mesh/partition.h: each part's cells and the ghost layer around its nodes,
// marked vtkGhostType), written as OUT_DIR/piece_K.vtu with the fields, OUT_DIR/step.pvtu over
// them, and OUT_DIR/series.pvd listing that step at times 0 and 1 (a two-step series).
#include <fstream>
#include <iostream>
#include <string>

#include "core/io/readers.h"
#include "core/io/writers.h"
#include "core/mesh/partition.h"

int main(int argc, char** argv) {
  namespace core = pbvr::core;
  if (argc != 4) {
    std::cerr << "usage: pbvr_test_write_pieces MESH OUT_DIR PIECES\n";
    return 2;
  }
  const std::filesystem::path out = argv[2];
  const int pieces = std::stoi(argv[3]);
  auto loaded = core::io::read_mesh(argv[1]);
  if (!loaded.ok()) {
    std::cerr << loaded.status().message << "\n";
    return 1;
  }
  const core::Mesh& whole = loaded->mesh;
  auto cell_part = core::spatial_partition(whole.view(), pieces);
  if (!cell_part.ok()) {
    std::cerr << cell_part.status().message << "\n";
    return 1;
  }
  std::filesystem::create_directories(out);
  std::string sources;
  for (int k = 0; k < pieces; ++k) {
    auto part = core::extract_part(whole.view(), *cell_part, k);
    if (!part.ok()) {
      std::cerr << part.status().message << "\n";
      return 1;
    }
    core::restrict_fields(whole, *part);
    const std::string name = "piece_" + std::to_string(k) + ".vtu";
    if (auto s = core::io::write_vtu(part->mesh.view(), out / name, {.overwrite = true, .compress = false}); !s.ok()) {
      std::cerr << s.message << "\n";
      return 1;
    }
    sources += "    <Piece Source=\"" + name + "\"/>\n";
  }
  std::ofstream(out / "step.pvtu") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                                   << "  <PUnstructuredGrid GhostLevel=\"1\">\n    <PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
                                   << sources << "  </PUnstructuredGrid>\n</VTKFile>\n";
  std::ofstream(out / "series.pvd") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n"
                                    << "    <DataSet timestep=\"0\" file=\"step.pvtu\"/>\n    <DataSet timestep=\"1\" file=\"step.pvtu\"/>\n"
                                    << "  </Collection>\n</VTKFile>\n";
  return 0;
}
