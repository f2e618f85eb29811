// pbvr devices: the Vulkan devices, what each lacks, and which one pbvr uses.
#include <iostream>

#include "examples/cli/args.h"
#include "examples/cli/commands.h"
#include "vk/device.h"

namespace pbvr::cli {

int run_devices(std::span<char* const> argv) {
  static constexpr OptionSpec kSpecs[] = {{"device", true}};
  auto args = parse_args(argv, kSpecs, "devices");
  if (!args.ok()) return report_failure(args.status().message);
  auto devices = vk::enumerate_devices();
  if (!devices.ok()) return report_failure(devices.status().message);
  auto chosen = vk::choose_device(*devices, args->get("device").value_or(""));
  for (const auto& d : *devices) {
    std::cout << (chosen.ok() && *chosen == d.index ? "* " : "  ") << d.index << ": " << d.name << " (" << d.type_name()
              << ", Vulkan " << VK_API_VERSION_MAJOR(d.api_version) << "." << VK_API_VERSION_MINOR(d.api_version) << ")";
    if (!d.usable()) {
      std::cout << " - lacks";
      for (const auto& m : d.missing) std::cout << " " << m;
    }
    std::cout << "\n";
  }
  if (!chosen.ok()) return report_failure(chosen.status().message);
  std::cout << "pbvr uses device " << *chosen << " (select with PBVR_DEVICE=index|name or --device)\n";
  return 0;
}

}  // namespace pbvr::cli
