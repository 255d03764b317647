// baresa register: latent code retrieval of scans (model/registration.hpp), one or a batch.
#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"
#include "cli/output_folder.hpp"
#include "cli/registration_folder.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void print_result(const json& doc) {
  std::printf("registered %s: E = %.6g, sqrt(D) (sigma 0.025) = %.4g, Chamfer = %.4g mm, %.1f s on %s\n",
              doc["scan"].get<std::string>().c_str(), doc["energy"].get<double>(),
              doc["sqrt_varifold"].get<double>(), 1e3 * doc["chamfer"].get<double>(), doc["seconds"].get<double>(),
              doc["device"].get<std::string>().c_str());
  // Lengths are the model's metres (result.json "units"); say so when the scan has other units.
  const double unit = doc.value("metres_per_scan_unit", 1.0);
  if (std::abs(unit - 1.0) > 1e-3)
    std::printf("  lengths in the model's metres (shown in mm); the scan's unit is %.4g m (fitted scale)\n", unit);
  std::printf("  start: %s (%s)\n", doc["start"].get<std::string>().c_str(), doc["start_reason"].get<std::string>().c_str());
  if (!doc["refinement"].is_null())
    std::printf("  refined (refined.obj): sqrt(D) (sigma 0.025) = %.4g, Chamfer = %.4g mm, %.1f s; %s\n",
                doc["refinement"]["sqrt_varifold"].get<double>(), 1e3 * doc["refinement"]["chamfer"].get<double>(),
                doc["refinement"]["seconds"].get<double>(), doc["refinement"]["reason"].get<std::string>().c_str());
  std::printf("  %-8s %-8s %-9s %-8s %-3s %-12s %-12s %-5s %-8s\n", "stage", "sigma", "lambda", "kernel", "N", "E",
              "D/<T,T>", "iter", "seconds");
  bool repeated = false;
  for (const auto& s : doc["stages"]) {
    // A stage's repeat after the alignment refinement is marked "(re)".
    const bool repeat = s.value("role", "schedule") != "schedule";
    repeated = repeated || repeat;
    const std::string index = std::to_string(s["index"].get<int>() + 1) + (repeat ? " (re)" : "");
    std::printf("  %-8s %-8.4g %-9.3g %-8s %-3d %-12.6g %-12.6g %-5d %-8.2f\n", index.c_str(),
                s["sigma"].get<double>(), s["lambda"].get<double>(), s["kernel"].get<std::string>().c_str(),
                s["N"].get<int>(), s["energy"].get<double>(), s["data"].get<double>(), s["iterations"].get<int>(),
                s["seconds"].get<double>());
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
    OutputFolder folder(*out_dir, overwrite);
    const LatentContext context = make_latent_context(model, ro.h2_compute);
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    const json doc = write_registration(folder.staging(), model, r, ro, context, scan, inputs[0], files[0], !no_png);
    folder.commit();
    print_warnings(doc);
    if (common.json) std::cout << doc.dump(2) << "\n";
    else {
      print_result(doc);
      std::printf("  wrote %zu files to %s\n", doc["files"].size(), out_dir->c_str());
    }
    return 0;
  }

  const std::vector<batch::Item> all = collect_scans(inputs);
  if (all.empty()) throw InputError(inputs[0] + ": no .obj or .ply scans found");
  const batch::Shard shard = shard_text ? batch::parse_shard(*shard_text, "--shard") : batch::shard_from_environment();
  check_output_directory(*out_dir);
  batch::open_folder(*out_dir, "register", model.fingerprint(), json{{"model", files[0]}}.dump());
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  const auto t0 = std::chrono::steady_clock::now();
  int failed = 0, done = 0, skipped = 0;
  std::set<std::string> unreadable;
  for (const BatchOutcome& o : check_scans(model, all, shard, *out_dir, ro.alignment)) {
    ++failed;
    unreadable.insert(o.name);
    std::fprintf(stderr, "baresa register: %s\n", o.reason.c_str());
    if (!common.json) std::printf("%s: %s\n", o.name.c_str(), o.status.c_str());
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!shard.owns(i) || unreadable.count(all[i].name)) continue;
    progress("register: scan " + std::to_string(i + 1) + "/" + std::to_string(all.size()) + " " + all[i].name);
    const BatchOutcome o = register_one(model, context, all[i], *out_dir, ro, files[0], !no_png);
    if (o.status == "done") {
      ++done;
      if (o.result) print_warnings(*o.result);
    }
    else if (o.status == "failed") {
      ++failed;
      std::fprintf(stderr, "baresa register: %s\n", o.reason.c_str());  // the reason names the file
    } else
      ++skipped;
    if (!common.json) std::printf("%s: %s\n", o.name.c_str(), o.status.c_str());
  }
  const json summary = write_summary(*out_dir, all);
  const json doc = {{"shard", {shard.index, shard.count}},
                    {"done", done},
                    {"skipped", skipped},
                    {"failed", failed},
                    {"model_fingerprint", model.fingerprint()},
                    {"device", context.device},
                    {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
                    {"summary", summary}};
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("shard %d/%d: %d registered, %d skipped, %d failed; %d of %zu scans finished (%s/summary.csv)\n",
                shard.index, shard.count, done, skipped, failed, summary["done"].get<int>(), all.size(),
                out_dir->c_str());
  return failed ? 2 : 0;
}

const CommandRegistration reg(
    {"register", "latent code retrieval of scans with a model (one, several, or a folder)",
     "usage: baresa register MODEL SCAN... --out DIR [--schedule NAME|FILE] [--points N]\n"
     "                       [--align none|rigid|similarity] [--truncate|--dense] [--shard I/N] [--batch]\n"
     "                       [--overwrite] [--no-refine] [--no-png] [--json]\n\n"
     "Finds the latent code of each SCAN (any connectivity, noise, holes; in metres, like the\n"
     "model: a scan 1000x the model's size is refused as millimetres unless --align similarity):\n"
     "the scan is aligned to the template (rigid by default), then a latent path alpha_0 = 0 (the\n"
     "template), alpha_1..alpha_{N-1} minimises E + lambda * D_sigma(F(alpha_{N-1}), SCAN) / <SCAN,SCAN>\n"
     "through the stages of a schedule; the code is alpha_{N-1}. The first stages start from the\n"
     "best bodies and headings of a global search (the template and training codes turned about the\n"
     "vertical, ranked on coarse data); the best of each heading half-plane (front and back) run on\n"
     "until sigma 0.05 m, where the lowest objective wins. A runner-up within the decision margin\n"
     "is a warning on stderr (result.json: runner_up, warnings). Then a vertex-space match from the\n"
     "latent body under a stiff elastic metric refines the fit below what the model spans (kept only\n"
     "when it lowers the data term with a bounded strain; otherwise refined.obj is the latent body).\n\n"
     "  --out DIR        one scan: DIR/registered.obj (template connectivity, scan frame), code.npy\n"
     "                   (n + m), path_00.obj.., refined.obj (the vertex-space refinement, scan frame),\n"
     "                   compare.png (scan | registration coloured by its\n"
     "                   distance to the scan in mm), result.json (written last)\n"
     "                   several scans or a folder (every .obj/.ply but *_registration.*):\n"
     "                   DIR/<scan name>/ each, DIR/summary.csv and summary.json, DIR/batch.json\n" +
         registration_options_help() +
         "  --shard I/N      batch: only scans i with i % N == I (default: SLURM_ARRAY_TASK_ID /\n"
         "                   SLURM_ARRAY_TASK_COUNT when set, else all)\n"
         "  --batch          batch layout even for a single scan\n" +
         std::string(overwrite_help()) +
         "  --no-refine      no vertex-space refinement (no refined.obj; result.json refinement null)\n"
         "  --no-png         no compare.png\n"
         "One scan: a non-empty DIR is refused unless --overwrite; a failed run leaves nothing.\n"
         "Batches resume: DIR/batch.json records the model's fingerprint (another model is refused);\n"
         "a scan whose result.json exists is skipped; a scan is claimed by creating DIR/<name>.claim\n"
         "exclusively, so processes sharing DIR never do one scan twice (a claim of a dead process on\n"
         "the same host is taken over); a failed scan's reason is kept in DIR/<name>.failed and in the\n"
         "summary (status failed, reason), and it is tried again on the next run. Exit 2 if any scan\n"
         "of this run failed.\n"
         "--json: one scan: result.json; a batch: shard, done, skipped, failed, model_fingerprint,\n"
         "device, seconds, summary.\n",
     run_register});

}  // namespace
}  // namespace baresa::cli
