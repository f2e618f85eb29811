// VTK XML readers (internal to core/io; use readers.h).
#pragma once

#include <filesystem>

#include "core/io/readers.h"

namespace pbvr::core::io {

Result<LoadedMesh> read_vtk_xml(const std::filesystem::path& path);  // .vtu .vts .vtr .vti
// Its pieces combined, or only a share of them (ReadOptions::part, parts).
Result<LoadedMesh> read_pvtu(const std::filesystem::path& path, const ReadOptions& options = {});
Result<Series> read_pvd(const std::filesystem::path& path);

}  // namespace pbvr::core::io
