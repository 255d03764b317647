// baresa register-sequence: a sequence of scans as one latent path
// (model/sequence_registration.hpp), written as the library's sequence folder
// (model/sequence_folder.hpp). This file parses the options, checks the inputs before any work,
// and prints each sequence's outcome (register_sequence_folders claims their folders).
#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/unfinished_outputs.hpp>
#include <baresa/model/sequence_folder.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int run_register_sequence(Args& args) {
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto shard_text = args.option("--shard");
  const bool no_png = args.flag("--no-png");
  SequenceOptions so;
  so.registration = registration_options(args, common, "");
  so.fps = args.number("--fps", 15.0);
  so.temporal_weight = args.number("--temporal-weight", so.temporal_weight);
  so.window = args.int_value("--window", so.window);
  so.free_shape = args.flag("--free-shape");
  so.search_ratio = args.number("--search-ratio", so.search_ratio);
  so.refine = !args.flag("--no-refine");
  so.progress = !common.quiet;
  SequenceFolderOptions fo;
  fo.sheet_every = args.int_value("--sheet-every", 4);
  const auto inputs = args.positionals();
  args.finish();
  if (inputs.size() < 2) throw UsageError("expected MODEL and at least one SEQUENCE (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  check_sequence_options(so);  // the library's ranges, before any file is read
  check_sequence_folder_options(fo);
  const std::vector<std::string> sequences(inputs.begin() + 1, inputs.end());
  const LatentModel model = LatentModel::load(inputs[0]);  // the first argument is checked first
  for (const auto& s : sequences) sequence_frame_files(s);  // refused before any work
  check_output_directory(*out_dir);
  const batch::Shard shard = shard_text ? batch::parse_shard(*shard_text, "--shard") : batch::shard_from_environment();
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  fo.model_path = inputs[0];
  fo.png = !no_png;
  fo.staging_begins = [](const std::string& d) { track_unfinished_folder(d, ""); };
  fo.staging_ends = [](const std::string& d) { release_unfinished_folder(d); };
  fo.uninterrupted = [](const std::function<void()>& step) { without_removal(step); };
  json results = json::array();
  register_sequence_folders(model, context, sequences, *out_dir, shard, so, fo, [&](const SequenceRun& r) {
    const SequenceFolderOutcome& o = r.outcome;
    if (r.claimed_by) {
      if (!common.json) std::printf("%s: skipped (claimed by %s)\n", r.sequence.c_str(), r.claimed_by->c_str());
      return;
    }
    results.push_back({{"sequence", r.sequence}, {"out", r.out}, {"frames", o.frames}, {"resumed", o.resumed},
                       {"registered", o.registered}, {"bridged", o.bridged}, {"seconds", o.seconds}});
    if (!common.json)
      std::printf("%s: %d frames (%d resumed, %d registered, %d bridged) in %.1f s -> %s\n", r.sequence.c_str(),
                  o.frames, o.resumed, o.registered, o.bridged, o.seconds, r.out.c_str());
  });
  if (common.json) std::cout << json{{"sequences", results}, {"device", context.device}}.dump(2) << "\n";
  return 0;
}

// --help: the "### baresa register-sequence" section of docs/commands.md.
const CommandRegistration reg({"register-sequence", "a sequence of scans (a 4D capture) as one latent path", "",
                               run_register_sequence});

}  // namespace
}  // namespace baresa::cli
