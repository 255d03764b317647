// baresa register-sequence: a sequence of scans as one latent path
// (model/sequence_registration.hpp), written as the library's sequence folder
// (model/sequence_folder.hpp). This file parses the options, checks the inputs before any work,
// claims each sequence's folder and prints the outcome.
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
  so.fps = args.number_positive("--fps", 15.0);
  so.temporal_weight = args.number_nonnegative("--temporal-weight", so.temporal_weight);
  so.window = static_cast<int>(args.integer_in("--window", so.window, 1, 64));
  so.free_shape = args.flag("--free-shape");
  so.search_ratio = args.number_nonnegative("--search-ratio", so.search_ratio);
  so.refine = !args.flag("--no-refine");
  so.progress = !common.quiet;
  const int sheet_every = static_cast<int>(args.integer_positive("--sheet-every", 4));
  const auto inputs = args.positionals();
  args.finish();
  if (inputs.size() < 2) throw UsageError("expected MODEL and at least one SEQUENCE (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (so.fps > 1000) throw UsageError("--fps: expected at most 1000, got " + std::to_string(so.fps));
  const std::vector<std::string> sequences(inputs.begin() + 1, inputs.end());
  const LatentModel model = LatentModel::load(inputs[0]);  // the first argument is checked first
  for (const auto& s : sequences) sequence_frame_files(s);  // refused before any work
  check_output_directory(*out_dir);
  const batch::Shard shard = shard_text ? batch::parse_shard(*shard_text, "--shard") : batch::shard_from_environment();
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  json results = json::array();
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    if (!shard.owns(i)) continue;
    // One sequence: DIR holds its frames; several: DIR/<name>/ each (claimed, like batches).
    const bool several = sequences.size() > 1;
    const std::string name = fs::path(sequences[i]).stem().string();
    const std::string out = several ? (fs::path(*out_dir) / name).string() : *out_dir;
    if (several) fs::create_directories(*out_dir);
    std::string holder;
    const std::optional<batch::Claim> claim =
        several ? batch::Claim::acquire((fs::path(*out_dir) / (name + ".claim")).string(), &holder) : std::nullopt;
    if (several && !claim) {
      if (!common.json) std::printf("%s: skipped (claimed by %s)\n", sequences[i].c_str(), holder.c_str());
      continue;
    }
    SequenceFolderOptions fo;
    fo.model_path = inputs[0];
    fo.png = !no_png;
    fo.sheet_every = sheet_every;
    fo.staging_begins = [](const std::string& d) { track_unfinished_folder(d, ""); };
    fo.staging_ends = [](const std::string& d) { release_unfinished_folder(d); };
    fo.uninterrupted = [](const std::function<void()>& step) { without_removal(step); };
    const SequenceFolderOutcome o = register_sequence_folder(model, context, sequences[i], out, so, fo);
    results.push_back({{"sequence", sequences[i]}, {"out", out}, {"frames", o.frames}, {"resumed", o.resumed},
                       {"registered", o.registered}, {"bridged", o.bridged}, {"seconds", o.seconds}});
    if (!common.json)
      std::printf("%s: %d frames (%d resumed, %d registered, %d bridged) in %.1f s -> %s\n", sequences[i].c_str(),
                  o.frames, o.resumed, o.registered, o.bridged, o.seconds, out.c_str());
  }
  if (common.json) std::cout << json{{"sequences", results}, {"device", context.device}}.dump(2) << "\n";
  return 0;
}

const CommandRegistration reg(
    {"register-sequence", "a sequence of scans (a 4D capture) as one latent path",
     "usage: baresa register-sequence MODEL SEQUENCE... --out DIR [--fps F] [--temporal-weight TAU]\n"
     "                       [--window W] [--free-shape] [--search-ratio R] [--sheet-every K]\n"
     "                       [--schedule NAME|FILE] [--align none|rigid|similarity] [--truncate|--dense]\n"
     "                       [--shard I/N] [--no-refine] [--no-png] [--json]\n\n"
     "Registers the frames of each SEQUENCE (a folder: its .obj/.ply files in name order but\n"
     "*_registration.*; or a list file, one scan path per line, relative to the list) as one latent\n"
     "path alpha_0..alpha_{T-1}: every frame's code fits its scan (the data term of register's last\n"
     "stage), consecutive codes are tied by the metric's path energy, mu * E(alpha_k, alpha_{k+1})\n"
     "with mu = TAU * (fps / 15)^2, and one shape code serves the whole sequence. The first frame is\n"
     "registered like `register`; every later one starts from the previous code extrapolated by the\n"
     "last step and runs register's stages coarse to fine from the one its motion calls for (sigma\n"
     "at most 0.1 m); it is searched like `register` only when its fit is then worse than R times the\n"
     "median so far, and a search that turns the body by more than 90 degrees from the sequence's\n"
     "heading is not kept; the last W frames are solved jointly, and a frame leaving that window is\n"
     "final. Every registered frame gets register's vertex-space refinement (refined.obj). A\n"
     "missing or unreadable frame is reported and bridged: its code is the path energy's choice\n"
     "between its neighbours.\n\n"
     "  --out DIR        DIR/frame_0000/.. as `register` writes one scan, refined.obj included (a\n"
     "                   bridged frame: code.npy,\n"
     "                   registered.obj, result.json with status bridged), each result.json with a\n"
     "                   \"sequence\" entry; DIR/codes.npy (T, n + m), DIR/summary.json and summary.csv\n"
     "                   (per frame: data term, energy to the previous frame, seconds, searched),\n"
     "                   DIR/contact_sheet.png; several sequences: DIR/<name>/ each\n"
     "  --fps F          frames per second of the capture (default 15)\n"
     "  --temporal-weight TAU  weight of the path energy at 15 fps (default 1; 0: frames tied\n"
     "                   only by their predictions)\n"
     "  --window W       frames solved jointly, 1..64 (default 4)\n"
     "  --free-shape     every frame its own shape code\n"
     "  --search-ratio R global search of a frame whose data term exceeds R x the median (default 2;\n"
     "                   0: never)\n"
     "  --sheet-every K  every K-th frame on the contact sheet (default 4)\n" +
         registration_options_help("") +
         "  --shard I/N      several sequences: only sequence i with i % N == I (default: SLURM_ARRAY_TASK_ID\n"
         "                   / SLURM_ARRAY_TASK_COUNT when set, else all)\n"
         "  --no-refine      no vertex-space refinement of the frames (no refined.obj)\n"
         "  --no-png         no compare.png or contact_sheet.png\n"
         "Resumes: DIR/batch.json records the model's fingerprint (another model is refused); frames\n"
         "whose result.json exists are final and are not solved again, the run goes on after them.\n"
         "--json: sequences [{sequence, out, frames, resumed, registered, bridged, seconds}], device.\n",
     run_register_sequence});

}  // namespace
}  // namespace baresa::cli
