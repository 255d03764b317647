// baresa generate: random bodies from Gaussian mixtures of initial latent velocities of
// retrieval results, shot from the template (model/generation.hpp, docs/theory.md §5.7).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/output_folder.hpp"
#include "cli/registration_folder.hpp"
#include "core/json_input.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int run_generate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto fit_path = args.option("--fit");
  const bool overwrite = args.flag("--overwrite");
  const long long count = args.integer_in("--count", 8, 1, 100000);
  const long long seed = args.integer_nonnegative("--seed", 1);
  const long long K = args.integer_in("--steps", 4, 1, 1000);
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
  if (P < 1 || S < 1) throw UsageError("--components: both counts must be >= 1");

  const LatentModel model = LatentModel::load(files[0]);
  const GenerationCodes vel = read_generation_codes(*fit_path, model);
  OutputFolder folder(*out_dir, overwrite);
  GenerationOptions go;
  go.count = static_cast<int>(count);
  go.seed = static_cast<std::uint64_t>(seed);
  go.steps = static_cast<int>(K);
  go.pose_components = static_cast<int>(P);
  go.shape_components = static_cast<int>(S);
  go.compute = shooting_compute(common.device);
  // Hints name what generate offers: more --steps (shorter steps), another --seed.
  go.shooting.substeps_option = go.shooting.tolerance_option = "";
  go.shooting.too_far_hint = "the sampled velocity is too long for the model to shoot in " + std::to_string(K) +
                             " steps; ask for more --steps (now " + std::to_string(K) + ") or another --seed";
  go.progress = !common.quiet;
  progress("generate: " + std::to_string(vel.codes.size()) + " codes from " + *fit_path);
  GenerationResult res;
  try {
    res = generate_bodies(model, vel.codes, go);
  } catch (const ShootingError& e) {
    // A body the model cannot shoot is the input's fault (exit 2); a numerical failure is
    // named as such (exit 1).
    if (e.input_fault()) throw InputError(e.what());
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

  const fs::path d(folder.staging());
  json written = json::array();
  std::vector<Mesh> bodies;
  for (long long i = 0; i < count; ++i) {
    bodies.push_back(model.decode_mesh(codes[i]));
    const std::string name = strip_name(static_cast<int>(i), "body", "obj");
    write_mesh((d / name).string(), bodies.back());
    written.push_back(name);
  }
  write_codes((d / "codes.npy").string(), codes);
  write_codes((d / "velocities.npy").string(), velocities);
  written.push_back("codes.npy");
  written.push_back("velocities.npy");
  if (!no_png) {
    RenderOptions rend;
    rend.columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
    const int rows = static_cast<int>((count + rend.columns - 1) / rend.columns);
    rend.width = std::min(200 * rend.columns, 4000);
    rend.height = std::min(320 * rows + 40, 6000);
    rend.title = std::to_string(count) + " bodies sampled from the model (body_NNN.obj)";
    for (long long k = 0; k < count; ++k) rend.cell_labels.push_back("body " + std::to_string(k));
    write_png((d / "contact_sheet.png").string(), render(bodies, rend));
    written.push_back("contact_sheet.png");
  }
  written.push_back("result.json");
  json doc;
  doc["model"] = files[0];
  doc.update(json::parse(generation_report_json(model, res, vel, go)));
  doc["fit"]["input"] = *fit_path;
  doc["files"] = written;
  doc["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else std::cout << "generate: " << count << " bodies in " << *out_dir << "\n";
  return 0;
}

const CommandRegistration reg({
    "generate",
    "random bodies: Gaussian mixtures of initial latent velocities, shot from the template",
    "usage: baresa generate MODEL --fit RESULTS --out DIR [--count C] [--seed S]\n"
    "                       [--components P,S] [--steps K] [--overwrite] [--no-png] [--json]\n"
    "\n"
    "RESULTS: a folder of retrieval results (`baresa register` sub-folders with code.npy and\n"
    "result.json; the code is code.npy, or the last row of result.json's \"path_codes\"), one such\n"
    "folder, or a (k, n+m) .npy of codes. The initial latent velocity of a code beta is that of the\n"
    "K-segment discrete geodesic from the template to beta (the boundary value problem with both\n"
    "ends fixed): v = K (alpha_1 - alpha_0). Mixtures (EM, k-means++ start, full covariances with\n"
    "a floor) are fitted to the pose part and the shape part separately; each body draws a pose\n"
    "and a shape velocity v and is shot from alpha_0 = 0 (the template), alpha_1 = v / K in K\n"
    "steps, the discretisation v came from (a velocity of the data is shot back onto its code);\n"
    "the body is alpha_K.\n"
    "  --count C          bodies, 1..100000 (default 8)\n"
    "  --seed S           seed >= 0 (default 1); the same seed gives the same bodies bit for bit\n"
    "  --components P,S   mixture components for pose and shape (default 10,6; fewer when there\n"
    "                     are fewer results)\n"
    "  --steps K          shooting steps, 1..1000 (default 4, the paper's N = 5)\n" +
        std::string(overwrite_help()) +
        "Writes DIR/body_000.obj .., codes.npy (C, n+m: alpha_K of each body), velocities.npy (C, n+m),\n"
        "contact_sheet.png and result.json (last: fits, per-body residuals). A non-empty DIR is\n"
        "refused unless --overwrite; a failed run leaves nothing.\n",
    run_generate,
});

}  // namespace
}  // namespace baresa::cli
