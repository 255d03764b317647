// baresa synth sequences | identities | scans | export: synthetic bodies with known ground
// truth (synth/dataset_folders.hpp).
#include <baresa/core/output_folder.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/dataset_folders.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

// --count K (the one name for counts); --identities K, its old name, is refused with it.
// The ranges of every option below are the library's (synth::check_*_options: the writers
// refuse them before any work).
int count_option(Args& args) {
  args.retired("--identities", "--count");
  return args.int_value("--count", 1);
}

synth::DatasetSummary write_set(const std::string& verb, Args& args, const std::string& dir,
                                const synth::DatasetOptions& body) {
  if (verb == "sequences") {
    synth::SequenceSetOptions o;
    o.count = count_option(args);
    // With --random-motions and no --motions, only the random motions are written.
    o.random_motions = args.int_value("--random-motions", 0);
    o.motions = args.option("--motions", o.random_motions > 0 ? "none" : "all");
    o.fps = args.number("--fps", 60.0);
    o.frames = args.int_value("--frames", 0);  // 0: full length
    args.finish();
    return synth::write_sequence_set(dir, body, o);
  }
  if (verb == "identities") {
    synth::IdentitySetOptions o;
    o.count = args.int_value("--count", 1);
    o.pose = args.option("--pose", "rest");
    args.finish();
    return synth::write_identity_set(dir, body, o);
  }
  if (verb == "export") {
    synth::ExportOptions o;
    o.motions = args.option("--motions", "all");
    o.fps = args.number("--fps", 60.0);
    o.frames = args.int_value("--frames", 0);  // 0: full length
    args.finish();
    return synth::write_makehuman_export(dir, body, o);
  }
  synth::ScanSetOptions o;
  o.count = args.int_value("--count", 1);
  o.noise_mm = args.number("--noise", 0.0);
  o.holes = args.int_value("--holes", 0);
  o.partial = args.flag("--partial");
  o.voxel = args.number("--voxel", 0.01);
  o.hole_radius = args.number("--hole-radius", 0.05);
  o.cameras = args.int_value("--cameras", 4);
  o.motions = args.option("--motions", "all");
  o.topology = args.option("--topology", "");
  args.finish();
  args.needs("--cameras", "--partial");
  args.needs("--hole-radius", "--holes");
  return synth::write_scan_set(dir, body, o);
}

int run_synth(Args& args) {
  const auto start = std::chrono::steady_clock::now();
  // The verb comes first: baresa synth VERB ...
  const std::string verb = args.verb({"sequences", "identities", "scans", "export"});
  if (verb.empty()) throw UsageError("synth: expected sequences, identities, scans or export first (see --help)");
  const CommonOptions common = common_options(args);
  synth::DatasetOptions body;
  body.body = args.option("--body", "mannequin");
  body.lowres = args.flag("--lowres");
  if (args.given("--resolution") && body.body != "mannequin")
    throw UsageError("--resolution applies to --body mannequin only (a --body DIR has its own mesh)");
  body.resolution = args.int_value("--resolution", 2500);
  body.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", 0));
  const std::string out = args.required("--out");
  const bool overwrite = args.flag("--overwrite");
  body.format = args.option("--format", "ply");
  if (body.format != "ply" && body.format != "obj")
    throw UsageError("--format must be ply or obj, got '" + body.format + "'");
  // Written into a staging folder beside --out, put in its place when complete: a non-empty
  // --out is refused unless --overwrite (no stale scans beside a new manifest), and a run that
  // fails leaves nothing.
  OutputFolder folder(out, overwrite, "--overwrite");
  const synth::DatasetSummary written = write_set(verb, args, folder.staging(), body);
  folder.commit();
  json summary = written.summary;
  summary["out"] = out;
  summary["manifest"] = (std::filesystem::path(out) / "manifest.json").string();
  summary["files"] = written.files.size();
  add_host_compute_fields(summary, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (common.json) std::cout << summary.dump(2) << "\n";
  else std::printf("wrote %zu files to %s (manifest.json lists them)\n", written.files.size(), out.c_str());
  return 0;
}

// --help: the "### baresa synth" section of docs/commands.md.
const CommandRegistration reg({"synth", "synthetic bodies with ground truth: motion sequences, identities, scans", "", run_synth});

}  // namespace
}  // namespace baresa::cli
