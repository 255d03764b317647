// baresa generate: random bodies from Gaussian mixtures of initial latent velocities of
// retrieval results, shot from the template (model/generation.hpp, docs/theory.md §5.7).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/path_folder.hpp>
#include <baresa/model/path_pictures.hpp>
#include <baresa/core/output_folder.hpp>
#include <chrono>
#include <climits>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

int run_generate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto fit_path = args.option("--fit");
  const bool overwrite = args.flag("--overwrite");
  GenerationOptions go;
  go.count = args.int_value("--count", go.count);
  go.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", 1));  // an unsigned 64-bit seed
  go.steps = args.int_value("--steps", go.steps);
  const std::string comps = args.option("--components", "10,6");
  const bool no_png = args.flag("--no-png");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) throw UsageError("expected MODEL (see --help)");
  if (!out_dir || !fit_path) throw UsageError("--fit RESULTS and --out DIR are required");
  const auto comma = comps.find(',');
  if (comma == std::string::npos) throw UsageError("--components: expected P,S (e.g. 10,6)");
  const long long P = parse_integer(comps.substr(0, comma), "--components");
  const long long S = parse_integer(comps.substr(comma + 1), "--components");
  if (P < INT_MIN || P > INT_MAX || S < INT_MIN || S > INT_MAX)
    throw UsageError("--components: expected P,S (e.g. 10,6), got '" + comps + "'");
  go.pose_components = static_cast<int>(P);
  go.shape_components = static_cast<int>(S);
  go.steps_option = "--steps";
  go.seed_option = "--seed";
  go.progress = !common.quiet;
  check_generation_options(go);  // the library's ranges, before any file is read

  const LatentModel model = LatentModel::load(files[0]);
  const GenerationCodes vel = read_generation_codes(*fit_path, model);
  OutputFolder folder(*out_dir, overwrite, "--overwrite");
  go.compute = shooting_compute(common.device);
  progress("generate: " + std::to_string(vel.codes.size()) + " codes from " + *fit_path);
  GenerationResult res;
  try {
    res = generate_bodies(model, vel.codes, go);
  } catch (const ShootingError& e) {  // numerical (a body too far to shoot is an InputError)
    std::cerr << "baresa generate: numerical failure: " << e.what() << "\n";
    return 1;
  }
  // Mixture components widened for too few fits: said on stderr even with --quiet.
  for (const auto& [part, fit] : {std::pair{"pose", &res.pose_fit}, std::pair{"shape", &res.shape_fit}})
    if (*fit)
      for (const auto& w : (*fit)->warnings) std::cerr << "baresa generate: warning: " << part << " mixture: " << w << "\n";
  std::vector<Eigen::VectorXd> codes, velocities;
  for (const auto& b : res.bodies) {
    codes.push_back(b.code);
    velocities.push_back(b.velocity);
  }

  PathFolderContents contents;
  contents.prefix = "body";
  for (const Eigen::VectorXd& code : codes) contents.meshes.push_back(model.decode_mesh(code));
  contents.code_files = {{"codes.npy", codes}, {"velocities.npy", velocities}};
  if (!no_png) contents.picture = generation_picture(go.count);
  contents.start = t0;
  json doc;
  doc["model"] = files[0];
  doc.update(generation_report_json(model, res, vel, go));
  doc["fit"]["input"] = *fit_path;
  doc = write_path_folder(folder.staging(), contents, doc);
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else std::cout << "generate: " << go.count << " bodies in " << *out_dir << "\n";
  return 0;
}

// --help: the "### baresa generate" section of docs/commands.md.
const CommandRegistration reg({"generate", "random bodies: Gaussian mixtures of initial latent velocities, shot from the template", "", run_generate});

}  // namespace
}  // namespace baresa::cli
