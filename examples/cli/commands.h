// The pbvr subcommands. Each returns the process exit status and prints a one-line reason to
// stderr on failure.
#pragma once

#include <span>
#include <string>

namespace pbvr::cli {

int run_info(std::span<char* const> args);
int run_convert(std::span<char* const> args);
int run_reference(std::span<char* const> args);
int run_render(std::span<char* const> args);
int run_replay(std::span<char* const> args);
int run_compare(std::span<char* const> args);
int run_devices(std::span<char* const> args);

// Prints "pbvr: <message>" to stderr and returns the exit status for it.
int report_failure(const std::string& message);

}  // namespace pbvr::cli
