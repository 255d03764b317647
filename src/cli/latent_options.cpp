#include "cli/latent_options.hpp"

namespace baresa::cli {

PreAlignment alignment_option(Args& args, const std::string& fallback) {
  const std::string align = args.option("--align", fallback);
  if (align != "none" && align != "rigid" && align != "similarity")
    throw UsageError("--align: expected none, rigid or similarity, got '" + align + "'");
  return pre_alignment_from_string(align);
}

RegistrationOptions registration_options(Args& args, const CommonOptions& common, const std::string& points_name) {
  args.retired("--no-truncate", "--dense");
  RegistrationOptions ro;
  // Without --schedule the schedule stays empty: register_scan takes the model's own.
  if (const auto schedule = args.option("--schedule")) ro.schedule = load_latent_schedule(*schedule);
  // No name: the command has no such option (its paths have their own points).
  if (!points_name.empty()) ro.points = args.int_value(points_name, ro.points);
  ro.alignment = alignment_option(args, "rigid");
  ro.view = scan_view_mode_from_string(args.option("--view", "auto"));
  ro.truncate = args.truncation(true);
  ro.progress = !common.quiet;
  ro.alignment_options.progress = !common.quiet;
  ro.varifold_compute.device = common.device;
  ro.h2_compute.device = common.device;
  check_registration_options(ro);  // the library's ranges, before any file is read
  return ro;
}

}  // namespace baresa::cli
