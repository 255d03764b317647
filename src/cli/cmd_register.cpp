// baresa register: latent code retrieval of scans (model/registration.hpp), one or a batch.
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_cli.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void print_result(const json& doc) {
  std::printf("registered %s: E = %.6g, sqrt(D) (sigma 0.025) = %.4g, Chamfer = %.4g mm, %.1f s\n",
              doc["scan"].get<std::string>().c_str(), doc["energy"].get<double>(),
              doc["sqrt_varifold"].get<double>(), 1e3 * doc["chamfer"].get<double>(), doc["seconds"].get<double>());
  std::printf("  %-5s %-8s %-9s %-8s %-3s %-12s %-12s %-5s %-8s\n", "stage", "sigma", "lambda", "kernel", "N", "E",
              "D/<T,T>", "iter", "seconds");
  for (const auto& s : doc["stages"])
    std::printf("  %-5d %-8.4g %-9.3g %-8s %-3d %-12.6g %-12.6g %-5d %-8.2f\n", s["index"].get<int>() + 1,
                s["sigma"].get<double>(), s["lambda"].get<double>(), s["kernel"].get<std::string>().c_str(),
                s["N"].get<int>(), s["energy"].get<double>(), s["data"].get<double>(), s["iterations"].get<int>(),
                s["seconds"].get<double>());
}

int run_register(Args& args) {
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto shard = args.option("--shard");
  const bool no_png = args.flag("--no-png");
  const bool batch_flag = args.flag("--batch");
  const RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected MODEL and at least one SCAN (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  const std::vector<std::string> inputs(files.begin() + 1, files.end());
  for (const auto& in : inputs)
    if (!fs::exists(in)) throw InputError(in + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);
  const bool batch = batch_flag || shard || inputs.size() > 1 || fs::is_directory(inputs[0]);

  if (!batch) {
    // One scan: everything is read and checked before anything is written.
    const Mesh scan = read_mesh(inputs[0]);
    validate(scan, inputs[0]);
    if (scan.F.rows() == 0) throw InputError(inputs[0] + ": no faces");
    const RegistrationResult r = register_scan(model, scan, ro);
    std::error_code ec;
    fs::create_directories(*out_dir, ec);
    if (ec || !fs::is_directory(*out_dir)) throw InputError(*out_dir + ": cannot create output directory");
    const json doc = write_registration(*out_dir, model, r, scan, inputs[0], files[0], !no_png);
    if (common.json) std::cout << doc.dump(2) << "\n";
    else {
      print_result(doc);
      std::printf("  wrote %zu files to %s\n", doc["files"].size(), out_dir->c_str());
    }
    return 0;
  }

  const std::vector<BatchItem> all = collect_scans(inputs);
  if (all.empty()) throw InputError(inputs[0] + ": no .obj or .ply scans found");
  const auto [index, count] = shard_from(shard);
  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec || !fs::is_directory(*out_dir)) throw InputError(*out_dir + ": cannot create output directory");
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  std::vector<BatchOutcome> outcomes;
  int failed = 0, done = 0, skipped = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i % count) != index) continue;
    progress("register: scan " + std::to_string(i + 1) + "/" + std::to_string(all.size()) + " " + all[i].name);
    BatchOutcome o = register_one(model, context, all[i], *out_dir, ro, files[0], !no_png);
    if (o.status == "done") ++done;
    else if (o.status.rfind("failed", 0) == 0) {
      ++failed;
      std::fprintf(stderr, "baresa register: %s: %s\n", all[i].scan.c_str(), o.status.c_str() + 8);
    } else
      ++skipped;
    if (!common.json && !common.quiet) std::printf("%s: %s\n", o.name.c_str(), o.status.c_str());
    outcomes.push_back(std::move(o));
  }
  const json summary = write_summary(*out_dir, all);
  json doc = {{"shard", {index, count}}, {"done", done}, {"skipped", skipped}, {"failed", failed},
              {"summary", summary}};
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("shard %d/%d: %d registered, %d skipped, %d failed; %d of %zu scans finished (%s/summary.csv)\n",
                index, count, done, skipped, failed, summary["done"].get<int>(), all.size(), out_dir->c_str());
  return failed ? 2 : 0;
}

const CommandRegistration reg(
    {"register", "latent code retrieval of scans with a model (one, several, or a folder)",
     "usage: baresa register MODEL SCAN... --out DIR [--schedule NAME|FILE] [--points N]\n"
     "                       [--align none|rigid|similarity] [--no-truncate] [--shard I/N] [--batch]\n"
     "                       [--no-png] [--json]\n\n"
     "Finds the latent code of each SCAN (any connectivity, noise, holes): the scan is aligned to\n"
     "the template (rigid by default), then a latent path alpha_0 = 0 (the template), alpha_1..\n"
     "alpha_{N-1} minimises E + lambda * D_sigma(F(alpha_{N-1}), SCAN) / <SCAN,SCAN> through the\n"
     "stages of a schedule; the code is alpha_{N-1}.\n\n"
     "  --out DIR        one scan: DIR/registered.obj (template connectivity, scan frame), code.npy\n"
     "                   (n + m), path_00.obj.., compare.png (scan | registration coloured by the\n"
     "                   distance to the scan), result.json (written last)\n"
     "                   several scans or a folder (every .obj/.ply but *_registration.*):\n"
     "                   DIR/<scan name>/ each, DIR/summary.csv and summary.json\n"
     "  --schedule S     latent (default), latent-coarse, any `match` schedule name, or a JSON file\n"
     "  --points N       path points (default 5)\n"
     "  --align A        pre-alignment of the scan to the template: none, rigid (default), similarity\n"
     "  --no-truncate    dense varifold sums everywhere (default: truncated where 4 sigma < diagonal / 4)\n"
     "  --shard I/N      batch: only scans i with i % N == I (default: SLURM_ARRAY_TASK_ID /\n"
     "                   SLURM_ARRAY_TASK_COUNT when set, else all)\n"
     "  --batch          batch layout even for a single scan\n"
     "Batches resume: a scan whose result.json exists is skipped; a scan is claimed by creating\n"
     "DIR/<name>.claim exclusively, so processes sharing DIR never do one scan twice (a claim of a\n"
     "dead process on the same host is taken over). Exit 2 if any scan failed.\n",
     run_register});

}  // namespace
}  // namespace baresa::cli
