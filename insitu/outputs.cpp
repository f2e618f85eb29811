#include "insitu/outputs.h"

namespace pbvr::insitu {

namespace {

using core::cat;
using core::Code;
using core::error;

constexpr const char* kIndex = "pbvr.cdb/data.csv";
constexpr const char* kLog = "pbvr_log.jsonl";
constexpr const char* kSeries = "pbvr.pvd";

// RFC 4180: a value with a comma, quote or line break is quoted, quotes doubled.
std::string csv_value(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out(1, '"');
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace

core::Result<RunOutputs> RunOutputs::open(const std::filesystem::path& dir, bool png, bool exr, bool overwrite) {
  RunOutputs out;
  out.dir_ = dir;
  out.cdb_ = dir / "pbvr.cdb";
  out.png_ = png;
  out.exr_ = exr;
  out.overwrite_ = overwrite;
  std::error_code ec;
  for (const char* name : {kIndex, kLog, kSeries}) {
    if (!overwrite && std::filesystem::exists(dir / name, ec)) {
      return error(Code::io_error, cat((dir / name).string(), ": the output of an earlier run; set overwrite to replace it"));
    }
  }
  std::filesystem::create_directories(out.cdb_ / "image", ec);
  if (ec) return error(Code::io_error, cat((out.cdb_ / "image").string(), ": cannot create the folder: ", ec.message()));
  out.log_.open(dir / kLog, std::ios::out | std::ios::trunc);
  if (!out.log_) return error(Code::io_error, cat((dir / kLog).string(), ": cannot be opened for writing"));
  out.csv_ = cat("time,cycle,field,tf,FILE", png && exr ? ",FILE_exr" : "", "\n");
  return out;
}

std::filesystem::path RunOutputs::image_path(const std::string& name, const char* extension) const {
  return cdb_ / "image" / (name + extension);
}

core::Status RunOutputs::add_row(double time, std::int64_t cycle, const std::string& field, const std::string& tf,
                                 const std::vector<std::filesystem::path>& files) {
  std::string row = cat(time, ",", cycle, ",", csv_value(field), ",", csv_value(tf));
  // Paths relative to the .cdb folder, as Cinema viewers resolve them.
  for (const auto& f : files) {
    row += ',';
    row += csv_value(std::filesystem::relative(f, cdb_).generic_string());
  }
  csv_ += row;
  csv_ += '\n';
  return core::io::write_file_atomically(dir_ / kIndex, csv_, true);
}

core::Status RunOutputs::log(const std::string& json_line) {
  log_ << json_line << '\n';
  log_.flush();
  if (!log_) return error(Code::io_error, cat((dir_ / kLog).string(), ": write failed"));
  return core::Status::success();
}

core::Status RunOutputs::save_step(const core::MeshView& mesh, double time, const std::string& name) {
  const std::filesystem::path relative = std::filesystem::path("data") / (name + ".vtu");
  std::error_code ec;
  std::filesystem::create_directories(dir_ / "data", ec);
  if (ec) return error(Code::io_error, cat((dir_ / "data").string(), ": cannot create the folder: ", ec.message()));
  PBVR_TRY(core::io::write_vtu(mesh, dir_ / relative, {.overwrite = overwrite_, .compress = false}));
  series_.push_back({time, relative});
  return core::io::write_pvd(dir_ / kSeries, series_, {.overwrite = true, .compress = false});
}

}  // namespace pbvr::insitu
