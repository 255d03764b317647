#include "cli/latent_options.hpp"

namespace baresa::cli {

RegistrationOptions registration_options(Args& args, const CommonOptions& common, const std::string& points_name) {
  args.retired("--no-truncate", "--dense");
  RegistrationOptions ro;
  // Without --schedule the schedule stays empty: register_scan takes the model's own.
  if (const auto schedule = args.option("--schedule")) ro.schedule = load_latent_schedule(*schedule);
  // No name: the command has no such option (its paths have their own points).
  if (!points_name.empty()) ro.steps = static_cast<int>(args.integer_in(points_name, 5, 2, 100));
  const std::string align = args.option("--align", "rigid");
  if (align != "none" && align != "rigid" && align != "similarity")
    throw UsageError("--align: expected none, rigid or similarity, got '" + align + "'");
  ro.alignment = pre_alignment_from_string(align);
  ro.truncate = args.truncation(true);
  ro.progress = !common.quiet;
  ro.alignment_options.progress = !common.quiet;
  ro.varifold_compute.device = common.device;
  ro.h2_compute.device = common.device;
  return ro;
}

std::string registration_options_help(const std::string& points_name) {
  std::string points = points_name + " N";
  points += std::string(points.size() < 17 ? 17 - points.size() : 1, ' ');  // the help's column
  return "  --schedule S     retrieval schedule (default: the model's own, calibrated by `train`; a model\n"
         "                   without one: latent): latent, latent-coarse, latent-tight, any `match`\n"
         "                   schedule name, or a JSON file (`baresa match --print-schedule NAME` prints one)\n" +
         (points_name.empty() ? std::string() : "  " + points + "retrieval path points, 2..100 (default 5)\n") +
         "  --align A        pre-alignment of a scan to the template: none, rigid (default), similarity\n"
         "                   (similarity also fits the scale: the only way to use a scan in other units)\n"
         "  --truncate | --dense  truncated varifold sums where 4 sigma < diagonal / 4 (default) | every pair\n";
}

}  // namespace baresa::cli
