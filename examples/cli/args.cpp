#include "examples/cli/args.h"

#include <cmath>

#include "core/io/parse.h"

namespace pbvr::cli {

std::optional<std::string> Args::get(std::string_view name) const {
  const auto it = options.find(name);
  if (it == options.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::all(std::string_view name) const {
  const auto it = options.find(name);
  return it == options.end() ? std::vector<std::string>{} : it->second;
}

core::Result<Args> parse_args(std::span<char* const> argv, std::span<const OptionSpec> specs, std::string_view command) {
  Args args;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string_view token = argv[i];
    std::string_view name;
    if (token.size() == 2 && token[0] == '-' && token[1] != '-') {
      for (const auto& s : specs) {
        if (s.short_name == token[1]) name = s.name;
      }
      if (name.empty()) return core::error(core::Code::invalid_argument, core::cat("unknown option ", token, " for 'pbvr ", command, "'"));
    } else if (token.size() >= 3 && token.substr(0, 2) == "--") {
      name = token.substr(2);
    } else {
      args.positional.emplace_back(token);
      continue;
    }
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string_view::npos) {
      inline_value = std::string(name.substr(eq + 1));
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (spec == nullptr) return core::error(core::Code::invalid_argument, core::cat("unknown option --", name, " for 'pbvr ", command, "'"));
    auto& values = args.options[std::string(name)];
    if (!spec->takes_value) {
      if (inline_value) return core::error(core::Code::invalid_argument, core::cat("--", name, " takes no value"));
      values.emplace_back();
      continue;
    }
    if (inline_value) {
      values.push_back(*inline_value);
    } else if (i + 1 < argv.size()) {
      values.emplace_back(argv[++i]);
    } else {
      return core::error(core::Code::invalid_argument, core::cat("--", name, " needs a value"));
    }
  }
  return args;
}

core::Result<int> int_option(const Args& args, const char* name, int fallback, int lo, int hi) {
  const auto v = args.get(name);
  if (!v) return fallback;
  std::int64_t x = 0;
  if (!core::io::parse_number(*v, x) || x < lo || x > hi) {
    return core::error(core::Code::invalid_argument, core::cat("--", name, ": '", *v, "' is not an integer in [", lo, ", ", hi, "]"));
  }
  return static_cast<int>(x);
}

core::Result<double> real_option(const Args& args, const char* name, double fallback) {
  const auto v = args.get(name);
  if (!v) return fallback;
  double x = 0;
  if (!core::io::parse_number(*v, x) || !std::isfinite(x) || x < 0) {
    return core::error(core::Code::invalid_argument, core::cat("--", name, ": '", *v, "' is not a non-negative number"));
  }
  return x;
}

}  // namespace pbvr::cli
