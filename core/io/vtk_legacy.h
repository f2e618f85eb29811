// Legacy VTK reader (internal to core/io; use readers.h).
#pragma once

#include <filesystem>

#include "core/io/readers.h"

namespace pbvr::core::io {

// ASCII and BINARY; UNSTRUCTURED_GRID (versions before 5 and the 5.x OFFSETS/CONNECTIVITY
// form), STRUCTURED_GRID, STRUCTURED_POINTS, RECTILINEAR_GRID.
Result<LoadedMesh> read_vtk_legacy(const std::filesystem::path& path);

}  // namespace pbvr::core::io
