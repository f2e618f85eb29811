// Mesh readers: VTK XML (.vtu .vts .vtr .vti, .pvtu, .pvd series), legacy VTK (.vtk) and
// OpenVDB (.vdb). Every reader returns a mesh that passed check_structure(), or a Status
// naming the file and the problem; none throws, aborts or allocates more than the file can
// justify.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/status.h"

namespace pbvr::core::io {

struct LoadedMesh {
  Mesh mesh;
  std::string format;               // "VTK XML UnstructuredGrid", "legacy VTK STRUCTURED_GRID", ...
  std::vector<std::string> notes;   // conversions and skips, one sentence each
  bool share = false;               // only ReadOptions' share of a partitioned file's pieces was read
};

struct ReadOptions {
  std::string vdb_grid;  // which grid of a .vdb defines the mesh; empty: the first float grid
  // One reader's share of a partitioned file's P pieces (a .pvtu's, or a series step's parts):
  // pieces [P part / parts, P (part + 1) / parts) when P >= parts (LoadedMesh::share), else all.
  int part = 0, parts = 1;
};

// Reads any supported file by its extension. A .pvd reads its first time step (see
// read_series for the others).
Result<LoadedMesh> read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

// A time series (.pvd collection): steps in time order, each with the files of its parts.
struct SeriesStep {
  double time = 0.0;
  std::vector<std::filesystem::path> files;
};
struct Series {
  std::filesystem::path file;
  std::vector<SeriesStep> steps;
};

bool is_series(const std::filesystem::path& path);
Result<Series> read_series(const std::filesystem::path& pvd);
// One step, its parts combined into one mesh.
Result<LoadedMesh> read_series_step(const Series& series, std::size_t step, const ReadOptions& options = {});

// The extensions read_mesh accepts, for messages and help.
const std::vector<std::string>& supported_extensions();

}  // namespace pbvr::core::io
