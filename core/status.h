// Errors returned with the data they concern (style.md §4): library code never exits, aborts or
// throws across a module edge; it returns Status or Result<T>.
#pragma once

#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace pbvr::core {

enum class Code : int {
  ok = 0,
  invalid_argument,
  io_error,
  unsupported,
  out_of_memory,
  device_error,
  internal,
};

std::string_view code_name(Code code);

// Concatenates anything that streams into one string: cat("cell ", 41, " (", name, ")").
template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream out;
  out.precision(9);
  (out << ... << args);
  return out.str();
}

// Where a problem is: prints only the fields it has, e.g.
//   pipe.vtu:812: cell 41207 (hexahedron): node 9001
struct DataLoc {
  std::string file;
  std::int64_t line = -1;
  int rank = -1;
  std::int64_t step = -1;
  std::string field;
  std::int64_t cell = -1;
  std::string cell_type;
  std::int64_t node = -1;

  std::string to_string() const;
};

struct [[nodiscard]] Status {
  Code code = Code::ok;
  std::string message;

  bool ok() const { return code == Code::ok; }
  static Status success() { return {}; }
};

// "loc: text", or "text" when the location is empty.
Status error(Code code, const DataLoc& loc, std::string_view text);
inline Status error(Code code, std::string_view text) { return error(code, DataLoc{}, text); }

// A value or the Status that says why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (status_.ok()) status_ = {Code::internal, "Result constructed from an ok Status without a value"};
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace pbvr::core

#define PBVR_CONCAT_INNER(a, b) a##b
#define PBVR_CONCAT(a, b) PBVR_CONCAT_INNER(a, b)

// Returns the Status of `expr` (a Status) from the enclosing function when it is not ok.
#define PBVR_TRY(expr)                                          \
  do {                                                          \
    ::pbvr::core::Status pbvr_try_status_ = (expr);             \
    if (!pbvr_try_status_.ok()) return pbvr_try_status_;        \
  } while (false)

// `PBVR_ASSIGN_OR_RETURN(auto mesh, read_mesh(path));` declares `mesh` from a Result or returns
// its Status.
#define PBVR_ASSIGN_OR_RETURN(lhs, expr) \
  PBVR_ASSIGN_OR_RETURN_IMPL(PBVR_CONCAT(pbvr_result_, __LINE__), lhs, expr)
#define PBVR_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()
