// baresa train: pose and shape bases of a latent model by tangent PCA (training.hpp).
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/training.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/core/output_folder.hpp>
#include <chrono>
#include <climits>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

// Above 80 lines: the command's option list (about 30 options of three data sources, each
// read once, in --help order) followed by one library call per source; every check beyond the
// options' own grammar is the library's (check_body_training_data, train_latent_model).
int run_train(Args& args, const std::string& command_line) {
  const CommonOptions common = common_options(args);
  args.retired("--samples", "--frame-pairs");
  args.retired("--geodesic-iterations", "--max-iterations");
  const bool overwrite = args.flag("--overwrite");
  const auto sequences_first = args.option("--sequences");
  const auto hdf5 = args.option("--hdf5");
  const auto body = args.option("--body");
  const auto identities = args.option("--identities");  // a count, with --body
  const auto identities_dir = args.option("--identities-dir");  // a folder, with --sequences/--hdf5
  const auto template_path = args.option("--template");
  const std::string out = args.required("--out");
  const std::string motions = args.option("--motions", "train");
  const int resolution = args.int_value("--resolution", 2500);  // the mannequin's range: synth::make_mannequin
  const bool lowres = args.flag("--lowres");
  const auto params = args.option("--params");
  TrainingOptions o;
  // Ranges: check_training_options and check_body_training_data (the library's).
  o.pose_dims = args.int_value("--pose-dims", 130);
  o.shape_dims = args.int_value("--shape-dims", 40);
  o.max_samples = args.int_value("--frame-pairs", 0);  // 0: as many as fit
  o.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", 0));
  const long long shape_seed = args.integer_nonnegative("--shape-seed", -1);  // -1: --seed + 1
  const int shape_identities = args.int_value("--shape-identities", 0);
  const double fps = args.number("--fps", 60.0);
  const int frames = args.int_value("--frames", 0);  // 0: the whole motion
  const int random_motions = args.int_value("--random-motions", 0);
  const long long motion_seed = args.integer_nonnegative("--motion-seed", -1);  // -1: --seed
  const int geo_iterations = args.int_value("--max-iterations", o.geodesic.lbfgs.max_iterations);
  const int geo_points = args.int_value("--geodesic-points", 3);
  const std::string orth = args.option("--shape-orthogonal", "yes");
  std::vector<std::string> seq_dirs;
  if (sequences_first) seq_dirs.push_back(*sequences_first);
  for (const auto& p : args.positionals()) seq_dirs.push_back(p);  // --sequences A B C
  args.finish();

  if (!seq_dirs.empty() && !sequences_first) throw UsageError("unexpected argument '" + seq_dirs[0] + "' (see --help)");
  const int sources = (sequences_first ? 1 : 0) + (hdf5 ? 1 : 0) + (body ? 1 : 0);
  if (sources != 1) throw UsageError("give exactly one of --sequences DIR..., --hdf5 FILE, --body mannequin|DIR");
  if (orth != "yes" && orth != "no") throw UsageError("--shape-orthogonal must be yes or no");
  if (!body)
    for (const char* only : {"--resolution", "--motions", "--fps", "--frames", "--shape-seed", "--shape-identities",
                             "--lowres", "--random-motions", "--motion-seed"})
      if (args.given(only)) throw UsageError(std::string(only) + " applies to --body only");
  // --identities is a count in every command; the folder of the file sources has its own name.
  if (!body && identities) throw UsageError("--identities is a count (with --body); the folder is --identities-dir DIR");
  if (body && identities_dir) throw UsageError("--identities-dir applies to --sequences and --hdf5; --body takes --identities K");
  o.shape_orthogonal_to_pose = orth == "yes";
  o.geodesic.lbfgs.max_iterations = geo_iterations;
  o.geodesic.points = {geo_points};
  o.progress = !common.quiet;
  // Without --params the metric is chosen on the data (metric_choice.hpp); with it, fixed.
  if (params) o.metric = parse_h2_parameters(*params, "--params");
  o.choose_metric = !params;
  o.geodesic_compute.device = common.device;
  check_training_options(o);  // the library's ranges, before any file is read
  o.provenance_json = json{{"command", command_line}}.dump();

  OutputFolder folder(out, overwrite, "--overwrite");  // checked before any work
  const auto t0 = std::chrono::steady_clock::now();
  TrainingReport rep;
  LatentModel model;
  json data;
  if (body) {
    if (!identities) throw UsageError("--body needs --identities K (a count)");
    BodyTrainingData d;
    const long long count = parse_integer(*identities, "--identities");
    if (count < INT_MIN || count > INT_MAX)
      throw UsageError("--identities: expected an integer, got '" + *identities + "' (out of range)");
    d.identities = static_cast<int>(count);
    d.seed = o.seed;
    d.shape_seed = shape_seed >= 0 ? static_cast<std::uint64_t>(shape_seed) : o.seed + 1;
    d.motions = motions;
    if (motion_seed >= 0 && random_motions == 0) throw UsageError("--motion-seed needs --random-motions N");
    d.random_motions = random_motions;
    d.motion_seed = motion_seed >= 0 ? static_cast<std::uint64_t>(motion_seed) : o.seed;
    d.fps = fps;
    d.frames = frames;
    d.shape_identities = shape_identities;
    if (template_path) throw UsageError("--template applies to --sequences and --hdf5 input only");
    check_body_training_data(*body, d);  // before the body is built
    progress("train: opening body " + *body);
    const synth::BodySource src = synth::open_body(*body, lowres, resolution);
    model = train_latent_model(src, d, o, &rep);
    data = {{"body", *body}, {"identities", d.identities}, {"motions", motions}, {"shape_seed", d.shape_seed},
            {"random_motions", d.random_motions},
            {"motion_seed", d.random_motions > 0 ? json(d.motion_seed) : json(nullptr)}};
  } else {
    if (o.shape_dims > 0 && !identities_dir) throw UsageError("a shape basis needs --identities-dir DIR (or --shape-dims 0)");
    Mesh tmpl;
    if (template_path) tmpl = read_mesh(*template_path);
    else if (!seq_dirs.empty()) tmpl = read_sequence_folder_template(seq_dirs[0]);
    else throw UsageError("--hdf5 needs --template MESH (the registrations' template)");
    std::unique_ptr<SequenceSet> seqs;
    if (o.pose_dims > 0 || !seq_dirs.empty() || hdf5)
      seqs = hdf5 ? open_dfaust_hdf5(*hdf5, tmpl) : open_sequence_folders(seq_dirs, tmpl);
    std::vector<Vertices> ids;
    if (identities_dir && o.shape_dims > 0) ids = read_identity_folder(*identities_dir, tmpl);
    model = train_latent_model(tmpl, *seqs, ids, o, &rep);
    data = {{"sequences", hdf5 ? json(*hdf5) : json(seq_dirs)}, {"identities_dir", identities_dir ? json(*identities_dir) : json(nullptr)}};
  }
  model.save(folder.staging());
  folder.commit();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mib = ru.ru_maxrss / 1024.0;
  if (common.json) {
    json doc = {{"out", out}};
    doc.update(training_report_json(model, rep, o));
    doc["seconds"] = seconds;
    doc["peak_rss_mib"] = peak_mib;
    doc["data"] = data;
    std::cout << doc.dump(2) << "\n";
  } else {
    std::printf("wrote %s: %d pose + %d shape dimensions on %lld vertices (%.1f s, peak %.0f MiB)\n", out.c_str(),
                model.pose_dims(), model.shape_dims(), static_cast<long long>(model.num_vertices()), seconds, peak_mib);
    for (const auto& n : model.notes) std::printf("note: %s\n", n.c_str());
  }
  return 0;
}

// This process's command line for provenance (Linux /proc; "baresa train" elsewhere).
std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (all.empty()) return "baresa train";
  std::string out;
  for (char c : all) out += c == '\0' ? ' ' : c;
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

int run(Args& args) { return run_train(args, command_line()); }

// --help: the "### baresa train" section of docs/commands.md.
const CommandRegistration reg({"train", "train a latent model's pose and shape bases (tangent PCA under the H2 metric)", "", run});

}  // namespace
}  // namespace baresa::cli
