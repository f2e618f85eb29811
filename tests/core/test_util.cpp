#include "tests/core/test_util.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace pbvr::test {

std::filesystem::path data_dir() {
  const std::filesystem::path dir = PBVR_DATA_DIR;
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error("test data directory " + dir.string() + " is missing (set PBVR_DATA_DIR)");
  }
  return dir;
}

std::filesystem::path data_file(const std::string& relative) { return data_dir() / relative; }

TempDir::TempDir() {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::ostringstream name;
    name << "pbvr-test-" << std::hex << rd() << rd();
    path_ = std::filesystem::temp_directory_path() / name.str();
    if (std::filesystem::create_directory(path_)) return;
  }
  throw std::runtime_error("cannot create a temporary directory");
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void write_text(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

core::Mesh single_cell(core::CellType type, const std::vector<glm::dvec3>& points) {
  core::Mesh m;
  std::vector<double> xyz;
  for (const auto& p : points) xyz.insert(xyz.end(), {p.x, p.y, p.z});
  m.points = core::DataArray::from(xyz, 3);
  std::vector<std::int64_t> ids(points.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::int64_t>(i);
  m.add_cell(type, ids);
  return m;
}

CommandResult run_command(const std::string& command_line) {
  TempDir dir;
  const auto out = dir / "stdout", err = dir / "stderr";
  const std::string full = command_line + " >" + out.string() + " 2>" + err.string();
  const int raw = std::system(full.c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

std::string cli() { return PBVR_CLI; }

}  // namespace pbvr::test
