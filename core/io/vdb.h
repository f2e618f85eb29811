// OpenVDB reader (internal to core/io; use readers.h).
#pragma once

#include <filesystem>

#include "core/io/readers.h"

namespace pbvr::core::io {

// Float and double grids. Voxel values are NODE samples: OpenVDB defines a voxel's value as a
// point sample at its integer index coordinate (the transform maps index (i,j,k) to that
// point, and OpenVDB's own samplers interpolate trilinearly between these samples), so each
// voxel becomes a mesh node and the cells are the hexahedra between neighbouring voxels.
// Every hexahedron with at least one active corner is a cell; its inactive corners take the
// tree's value there (the background, for fog volumes 0), so a volume fades out over one voxel
// exactly as OpenVDB interpolates it. Further float/double grids with the same transform become
// node fields sampled at the same voxels; others are skipped with a note.
//
// Grids and fields go by the names OpenVDB lists them under: their own, with "[N]" appended where
// several share one (counted in file order; unnamed grids are "[0]", "[1]", ...). `grid_name`
// (either form) picks the geometry grid; empty picks the file's first float/double grid. Under a
// mirroring transform (negative determinant) the hexahedra's node order is mirrored too, so their
// volumes stay positive. A truncated file is an io_error, found at the first missing byte.
Result<LoadedMesh> read_vdb(const std::filesystem::path& path, const std::string& grid_name);

}  // namespace pbvr::core::io
