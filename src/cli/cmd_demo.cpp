// baresa demo: the library's demo (eval/demo.hpp) on built-in data only, its folder written
// through a staging folder, the registration folders by register's writer, and its summary.
#include <baresa/eval/demo.hpp>
#include <baresa/core/output_folder.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/registration_folder.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;

void print_summary(const eval::DemoResult& r, const std::string& out) {
  std::printf("\nretrieval (noisy holed scans of held-out identities in held-out poses):\n");
  std::printf("  %-4s %-9s %-14s %-14s %-14s %-8s %-12s %-10s\n", "scan", "vertices", "vertex err mm", "template mm",
              "model best mm", "ratio", "Chamfer mm", "sqrt(D)");
  for (std::size_t i = 0; i < r.registrations.size(); ++i) {
    const eval::DemoRegistration& d = r.registrations[i];
    std::printf("  %-4s %-9lld %-14.2f %-14.2f %-14.2f %-8.2f %-12.2f %-10.4g\n", r.subjects[i].name.c_str(),
                static_cast<long long>(r.subjects[i].scan.V.rows()), 1e3 * d.error, 1e3 * d.template_error,
                1e3 * d.best_error, d.error / d.best_error, 1e3 * d.scan_fit.chamfer, d.scan_fit.sqrt_varifold);
  }
  std::printf("interpolation: E = %.4g (linear model's straight line: %.4g), end errors %.2f / %.2f mm\n",
              r.interpolation.energy, r.linear_energy, 1e3 * r.start_error, 1e3 * r.end_error);
  const eval::DemoTransfer& t = r.transfer;
  std::printf("transfer: %zu frames, mean vertex error to the true re-shaped motion %.2f mm (model's best %.2f mm, "
              "ratio %.2f)\n",
              t.frames.size(), 1e3 * t.mean_error(), 1e3 * t.mean_best_error(), t.mean_error() / t.mean_best_error());
  std::printf("total %.1f s; outputs in %s (contact_sheet.png, summary.json)\n", r.seconds.at("total"), out.c_str());
}

int run_demo(Args& args) {
  const CommonOptions common = common_options(args);
  const std::string out = args.option("--out", "build/demo");
  eval::DemoOptions options;
  options.resolution = args.integer("--resolution", options.resolution);
  options.alignment = alignment_option(args, "none");
  const auto schedule = args.option("--schedule");  // default: the trained model's own
  options.direct_bases = args.flag("--direct-bases");
  const bool overwrite = args.flag("--overwrite");
  const auto files = args.positionals();
  args.finish();
  if (!files.empty()) throw UsageError("demo takes no positional arguments");
  // Everything that can be checked is checked before the training: the options, the schedule,
  // the folder.
  eval::check_demo_options(options);
  if (schedule) options.schedule = load_latent_schedule(*schedule);
  options.device = common.device;
  options.progress = !common.quiet;
  OutputFolder folder(out, overwrite, "--overwrite");
  eval::DemoResult r = eval::run_demo(options);
  const fs::path d(folder.staging());
  for (std::size_t i = 0; i < r.subjects.size(); ++i) {
    const std::string name = r.subjects[i].name;
    fs::create_directories(d / ("register_" + name));
    write_registration_folder((d / ("register_" + name)).string(), r.model, r.registrations[i].result,
                       r.registration_options, r.context, r.subjects[i].scan,
                       (fs::path(out) / ("scan_" + name + ".ply")).string(), (fs::path(out) / "model").string(), true);
  }
  eval::write_demo(folder.staging(), out, r);
  folder.commit();
  if (common.json)
    std::cout << eval::demo_summary_json(r, out).dump(2) << "\n";
  else
    print_summary(r, out);
  return 0;
}

// --help: the "### baresa demo" section of docs/commands.md.
const CommandRegistration reg({"demo", "BaRe-ESA on built-in data: model, scan retrieval, interpolation, transfer", "", run_demo});

}  // namespace
}  // namespace baresa::cli
