// baresa register: latent code retrieval of scans (model/registration.hpp), one or a batch.
#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/core/output_folder.hpp>
#include <baresa/model/registration_folder.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The headline from result.json's object (its fit figures are the report's), the stage table
// from the result's stages.
void print_result(const json& doc, const RegistrationResult& r) {
  std::printf("registered %s: E = %.6g, sqrt(D) (sigma 0.025) = %.4g, Chamfer = %.4g mm, %.1f s on %s\n",
              doc["scan"].get<std::string>().c_str(), doc["energy"].get<double>(),
              doc["sqrt_varifold"].get<double>(), 1e3 * doc["chamfer"].get<double>(), doc["seconds"].get<double>(),
              doc["device"].get<std::string>().c_str());
  // Lengths are the model's metres (result.json "units"); say so when the scan has other units.
  const double unit = doc.value("metres_per_scan_unit", 1.0);
  if (std::abs(unit - 1.0) > 1e-3)
    std::printf("  lengths in the model's metres (shown in mm); the scan's unit is %.4g m (fitted scale)\n", unit);
  if (!doc["view_fit"].is_null())
    std::printf("  one camera's view: against the %lld faces it sees, sqrt(D) = %.4g, Chamfer = %.4g mm (above: the "
                "whole body)\n",
                doc["view_fit"]["faces"].get<long long>(), doc["view_fit"]["sqrt_varifold"].get<double>(),
                1e3 * doc["view_fit"]["chamfer"].get<double>());
  std::printf("  scan farther than %.0f mm from the body: %.2f %% of its area (warning above %.1f %%)\n",
              1e3 * doc["unexplained"]["distance"].get<double>(), 100.0 * doc["unexplained"]["fraction"].get<double>(),
              100.0 * doc["unexplained"]["warning_above"].get<double>());
  std::printf("  start: %s (%s)\n", doc["start"].get<std::string>().c_str(), doc["start_reason"].get<std::string>().c_str());
  if (!doc["refinement"].is_null())
    std::printf("  refined (refined.obj): sqrt(D) (sigma 0.025) = %.4g, Chamfer = %.4g mm, %.1f s; %s\n",
                doc["refinement"]["sqrt_varifold"].get<double>(), 1e3 * doc["refinement"]["chamfer"].get<double>(),
                doc["refinement"]["seconds"].get<double>(), doc["refinement"]["reason"].get<std::string>().c_str());
  std::printf("  %-8s %-8s %-9s %-8s %-3s %-12s %-12s %-5s %-8s\n", "stage", "sigma", "lambda", "kernel", "N", "E",
              "D/<T,T>", "iter", "seconds");
  bool repeated = false;
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    // A stage's repeat after the alignment refinement is marked "(re)".
    const StageReport& s = r.stages[i];
    const bool repeat = static_cast<int>(i) == r.realigned_stage;
    repeated = repeated || repeat;
    const std::string index = std::to_string(s.index + 1) + (repeat ? " (re)" : "");
    std::printf("  %-8s %-8.4g %-9.3g %-8s %-3d %-12.6g %-12.6g %-5d %-8.2f\n", index.c_str(), s.sigma,
                s.stage.lambda, to_string(s.stage.kernel), s.points, s.energy, s.end_data, s.iterations, s.seconds);
  }
  if (repeated) std::printf("  (re): the last stage repeated after the alignment refinement\n");
}

// The library's warnings on stderr, one line each (also in result.json's "warnings").
void print_warnings(const json& doc) {
  for (const auto& w : doc["warnings"])
    std::fprintf(stderr, "baresa register: warning: %s: %s\n", doc["scan"].get<std::string>().c_str(),
                 w.get<std::string>().c_str());
}

int run_register(Args& args) {
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto shard_text = args.option("--shard");
  const bool no_png = args.flag("--no-png");
  const bool batch_flag = args.flag("--batch");
  const bool overwrite = args.flag("--overwrite");
  RegistrationOptions ro = registration_options(args, common);
  ro.refine = !args.flag("--no-refine");
  const auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected MODEL and at least one SCAN (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  const std::vector<std::string> inputs(files.begin() + 1, files.end());
  const bool batch_mode = batch_flag || shard_text || inputs.size() > 1 || fs::is_directory(inputs[0]);
  if (batch_mode && overwrite)
    throw UsageError("--overwrite applies to one scan; a batch folder resumes (use a new folder to start over)");
  for (const auto& in : inputs)
    if (!fs::exists(in)) throw InputError(in + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);

  if (!batch_mode) {
    // One scan: every input and the output folder are checked before any work.
    const Mesh scan = read_scan(inputs[0], model, ro.alignment);
    OutputFolder folder(*out_dir, overwrite, "--overwrite");
    const LatentContext context = make_latent_context(model, ro.h2_compute);
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    const json doc = write_registration_folder(folder.staging(), model, r, ro, context, scan, inputs[0], files[0], !no_png);
    folder.commit();
    print_warnings(doc);
    if (common.json) std::cout << doc.dump(2) << "\n";
    else {
      print_result(doc, r);
      std::printf("  wrote %zu files to %s\n", doc["files"].size(), out_dir->c_str());
    }
    return 0;
  }

  const std::vector<batch::Item> all = collect_scans(inputs);
  if (all.empty()) throw InputError(inputs[0] + ": no .obj or .ply scans found");
  const batch::Shard shard = shard_text ? batch::parse_shard(*shard_text, "--shard") : batch::shard_from_environment();
  const BatchRun run = register_batch(model, all, shard, *out_dir, ro, files[0], !no_png, [&](const BatchOutcome& o) {
    if (o.status == "failed") std::fprintf(stderr, "baresa register: %s\n", o.reason.c_str());  // it names the file
    if (o.result) print_warnings(*o.result);
    if (!common.json) std::printf("%s: %s\n", o.name.c_str(), o.status.c_str());
  });
  const json& summary = run.summary;
  const json doc = {{"shard", {shard.index, shard.count}},
                    {"done", run.done},
                    {"skipped", run.skipped},
                    {"failed", run.failed},
                    {"model_fingerprint", model.fingerprint()},
                    {"device", run.device},
                    {"seconds", run.seconds},
                    {"summary", summary}};
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("shard %d/%d: %d registered, %d skipped, %d failed; %d of %zu scans finished (%s/summary.csv)\n",
                shard.index, shard.count, run.done, run.skipped, run.failed, summary["done"].get<int>(), all.size(),
                out_dir->c_str());
  return run.failed ? 2 : 0;
}

// --help: the "### baresa register" section of docs/commands.md.
const CommandRegistration reg({"register", "latent code retrieval of scans with a model (one, several, or a folder)", "", run_register});

}  // namespace
}  // namespace baresa::cli
