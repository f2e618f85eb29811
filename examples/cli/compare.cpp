// pbvr compare A.exr B.exr [--json]: RMSE and PSNR over RGB (docs/method.md §6).
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/image/image.h"
#include "examples/cli/args.h"
#include "examples/cli/commands.h"

namespace pbvr::cli {

int run_compare(std::span<char* const> argv) {
  static constexpr OptionSpec kSpecs[] = {{"json", false}};
  auto args = parse_args(argv, kSpecs, "compare");
  if (!args.ok()) return report_failure(args.status().message);
  if (args->positional.size() != 2) return report_failure("usage: pbvr compare A.exr B.exr [--json]");
  auto a = core::read_exr(args->positional[0]);
  if (!a.ok()) return report_failure(a.status().message);
  auto b = core::read_exr(args->positional[1]);
  if (!b.ok()) return report_failure(b.status().message);
  auto d = core::compare_rgb(*a, *b);
  if (!d.ok()) return report_failure(d.status().message);
  if (args->has("json")) {
    std::cout << nlohmann::json{{"rmse", d->rmse}, {"psnr", std::isfinite(d->psnr) ? nlohmann::json(d->psnr) : nlohmann::json("inf")},
                                {"max_abs", d->max_abs}}.dump() << "\n";
  } else {
    std::cout << "rmse " << d->rmse << ", psnr " << d->psnr << " dB, max |difference| " << d->max_abs << "\n";
  }
  return 0;
}

}  // namespace pbvr::cli
