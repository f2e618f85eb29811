#include "core/status.h"

namespace pbvr::core {

std::string_view code_name(Code code) {
  switch (code) {
    case Code::ok: return "ok";
    case Code::invalid_argument: return "invalid_argument";
    case Code::io_error: return "io_error";
    case Code::unsupported: return "unsupported";
    case Code::out_of_memory: return "out_of_memory";
    case Code::device_error: return "device_error";
    case Code::internal: return "internal";
  }
  return "unknown";
}

std::string DataLoc::to_string() const {
  std::string out;
  auto part = [&out](const std::string& text) {
    if (!out.empty()) out += ": ";
    out += text;
  };
  if (!file.empty()) out = line >= 0 ? cat(file, ":", line) : file;
  if (rank >= 0) part(cat("rank ", rank));
  if (step >= 0) part(cat("step ", step));
  if (!field.empty()) part(cat("field '", field, "'"));
  if (cell >= 0) part(cell_type.empty() ? cat("cell ", cell) : cat("cell ", cell, " (", cell_type, ")"));
  if (node >= 0) part(cat("node ", node));
  return out;
}

Status error(Code code, const DataLoc& loc, std::string_view text) {
  std::string where = loc.to_string();
  return {code, where.empty() ? std::string(text) : cat(where, ": ", text)};
}

}  // namespace pbvr::core
