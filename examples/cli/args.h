// Command-line parsing for the pbvr subcommands: "--name value", "--name=value", flags, and
// positional arguments; unknown options are errors.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace pbvr::cli {

struct OptionSpec {
  std::string_view name;  // without the leading "--"
  bool takes_value;
  char short_name = 0;    // "-o" for "--output", when not 0
};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>, std::less<>> options;

  bool has(std::string_view name) const { return options.find(name) != options.end(); }
  std::optional<std::string> get(std::string_view name) const;
  std::vector<std::string> all(std::string_view name) const;
};

core::Result<Args> parse_args(std::span<char* const> argv, std::span<const OptionSpec> specs, std::string_view command);

// --name as an integer in [lo, hi], or `fallback` when not given; invalid_argument naming it.
core::Result<int> int_option(const Args& args, const char* name, int fallback, int lo, int hi);
// --name as a finite number >= 0, or `fallback` when not given.
core::Result<double> real_option(const Args& args, const char* name, double fallback);

}  // namespace pbvr::cli
