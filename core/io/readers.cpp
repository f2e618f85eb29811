#include "core/io/readers.h"

#include <algorithm>
#include <cctype>

#include "core/io/parse.h"
#include "core/io/pieces.h"
#include "core/io/vtk_legacy.h"
#include "core/io/vtk_xml.h"
#include "core/mesh/validate.h"
#ifdef PBVR_WITH_OPENVDB
#include "core/io/vdb.h"
#endif

namespace pbvr::core::io {

namespace {

std::string extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Every reader's output goes through the structural check, so nothing downstream indexes
// out of range whatever the file said.
Result<LoadedMesh> checked(Result<LoadedMesh> loaded, const std::filesystem::path& path) {
  if (!loaded.ok()) return loaded;
  PBVR_TRY(check_structure(loaded->mesh.view(), path.string()));
  return loaded;
}

}  // namespace

const std::vector<std::string>& supported_extensions() {
  static const std::vector<std::string> kExtensions = {
      ".vtu", ".vts", ".vtr", ".vti", ".pvtu", ".pvd", ".vtk",
#ifdef PBVR_WITH_OPENVDB
      ".vdb",
#endif
  };
  return kExtensions;
}

bool is_series(const std::filesystem::path& path) { return extension(path) == ".pvd"; }

Result<LoadedMesh> read_mesh(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string ext = extension(path);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return error(Code::io_error, DataLoc{.file = path.string()}, "no such file");
  if (std::filesystem::is_directory(path, ec)) return error(Code::io_error, DataLoc{.file = path.string()}, "is a directory");
  if (ext == ".vtu" || ext == ".vts" || ext == ".vtr" || ext == ".vti") return checked(read_vtk_xml(path), path);
  if (ext == ".pvtu") return checked(read_pvtu(path, options), path);
  if (ext == ".vtk") return checked(read_vtk_legacy(path), path);
  if (ext == ".pvd") {
    PBVR_ASSIGN_OR_RETURN(const Series series, read_series(path));
    return read_series_step(series, 0, options);
  }
#ifdef PBVR_WITH_OPENVDB
  if (ext == ".vdb") return checked(read_vdb(path, options.vdb_grid), path);
#endif
  std::string list;
  for (const auto& e : supported_extensions()) list += (list.empty() ? "" : " ") + e;
  return error(Code::unsupported, DataLoc{.file = path.string()}, cat("unknown file type '", ext, "' (pbvr reads ", list, ")"));
}

Result<Series> read_series(const std::filesystem::path& pvd) { return read_pvd(pvd); }

Result<LoadedMesh> read_series_step(const Series& series, std::size_t step, const ReadOptions& options) {
  if (step >= series.steps.size()) {
    return error(Code::invalid_argument, DataLoc{.file = series.file.string()},
                 cat("step ", step, " requested, the series has ", series.steps.size()));
  }
  const SeriesStep& s = series.steps[step];
  LoadedMesh out;
  std::vector<Mesh> parts;
  std::vector<std::string> names;
  // Several parts: a share of them, each read whole; one file: a share of its pieces.
  const auto [first, last] = piece_share(s.files.size(), options.part, options.parts);
  ReadOptions part_options = options;
  if (s.files.size() > 1) part_options.parts = 1;
  out.share = last - first < s.files.size();
  for (std::size_t k = first; k < last; ++k) {
    const std::filesystem::path& file = s.files[k];
    if (is_series(file)) return error(Code::invalid_argument, DataLoc{.file = series.file.string()}, cat("step file ", file.string(), " is itself a series"));
    auto read = read_mesh(file, part_options);
    // The part's message names the part; the series and step say where it was listed.
    if (!read.ok()) return error(read.status().code, DataLoc{.file = series.file.string(), .step = static_cast<std::int64_t>(step)}, read.status().message);
    LoadedMesh part = std::move(read).value();
    out.format = part.format;
    out.share = out.share || part.share;
    for (auto& note : part.notes) out.notes.push_back(s.files.size() > 1 ? cat(file.filename().string(), ": ", note) : note);
    parts.push_back(std::move(part.mesh));
    names.push_back(file.string());
  }
  return guarded(series.file.string(), [&]() -> Result<LoadedMesh> {
    out.mesh = combine_pieces(std::move(parts), names, true, out.notes);
    return checked(std::move(out), series.file);
  });
}

}  // namespace pbvr::core::io
