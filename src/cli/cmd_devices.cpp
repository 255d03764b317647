#include <baresa/cl/context.hpp>
#include <baresa/cl/device.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_devices(Args& args) {
  const CommonOptions common = common_options(args);
  args.finish();
  const auto devices = cl::enumerate_devices();
  const auto& selected = cl::select_device(devices, common.device);
  if (common.json) {
    nlohmann::json out;
    out["selected"] = selected.index;
    out["devices"] = nlohmann::json::array();
    for (const auto& d : devices) {
      out["devices"].push_back({{"index", d.index},
                                {"platform", d.platform_name},
                                {"name", d.name},
                                {"vendor", d.vendor},
                                {"type", d.type_name()},
                                {"version", d.version},
                                {"driver", d.driver_version},
                                {"compute_units", d.compute_units},
                                {"global_memory_bytes", d.global_memory},
                                {"local_memory_bytes", d.local_memory},
                                {"max_work_group_size", d.max_work_group_size},
                                {"fp64", d.fp64},
                                {"selected", d.index == selected.index}});
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& d : devices) {
    std::printf("%c %d: %s\n", d.index == selected.index ? '*' : ' ', d.index, d.name.c_str());
    std::printf("     platform %s, %s, %u compute units, %.1f GiB, fp64 %s\n", d.platform_name.c_str(),
                d.type_name().c_str(), d.compute_units, static_cast<double>(d.global_memory) / (1u << 30),
                d.fp64 ? "yes" : "no");
    std::printf("     %s, driver %s\n", d.version.c_str(), d.driver_version.c_str());
  }
  std::printf("(* = selected; choose with --device INDEX|NAME or BARESA_DEVICE)\n");
  return 0;
}

// --help: the "### baresa devices" section of docs/commands.md.
const CommandRegistration reg({"devices", "list OpenCL platforms and devices", "", run_devices});

}  // namespace
}  // namespace baresa::cli
