// baresa extrapolate: discrete geodesic shooting in a latent model (match/shooting.hpp,
// model/latent_shooting.hpp) from two consecutive frames, or the linear model.
#include <baresa/model/extrapolation.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/path_folder.hpp>
#include <baresa/model/path_pictures.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/core/output_folder.hpp>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

int run_extrapolate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const bool overwrite = args.flag("--overwrite");
  args.exclusive({"--linear", "--max-iterations"});
  args.exclusive({"--linear", "--tolerance"});
  const int K = args.int_value("--steps", 10);
  const bool linear = args.flag("--linear");
  const bool no_png = args.flag("--no-png");
  ShootingOptions so;
  so.tolerance = args.number("--tolerance", so.tolerance);
  so.max_iterations = args.int_value("--max-iterations", so.max_iterations);
  so.substeps = args.int_value("--substeps", 0);  // 0: automatic
  const RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 3) throw UsageError("expected MODEL A B (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  so.progress = !common.quiet;
  so.label = "extrapolate";
  so.substeps_option = "--substeps";  // the hints name this command's options
  so.tolerance_option = "--tolerance";
  so.keep_partial = true;  // a step that fails ends the path: the frames so far are written (exit 3)
  check_extrapolation_options(K, so, ro);  // the library's ranges, before any file is read

  const LatentModel model = LatentModel::load(files[0]);
  // Every input and the output folder are checked before any work.
  LatentInput a = read_latent_input(files[1], model, ro.alignment, true);
  LatentInput b = read_latent_input(files[2], model, ro.alignment, true);
  OutputFolder folder(*out_dir, overwrite, "--overwrite");
  const Extrapolation x = extrapolate(model, a, b, K, linear, so, ro, common.device);
  const PathCodes& codes = x.codes;
  const std::optional<ShootingFailure>& failure = x.failure;
  if (failure && failure->kind == to_string(ShootingError::Kind::Numerical))
    std::cerr << "baresa extrapolate: numerical failure: " << failure->message << "\n";
  json doc;
  doc["model"] = files[0];
  doc["inputs"] = json::array({{{"input", files[1]}, {"kind", input_kind_label(a)}, {"seconds", x.a_seconds}},
                               {{"input", files[2]}, {"kind", input_kind_label(b)}, {"seconds", x.b_seconds}}});
  doc.update(x.report);

  PathFolderContents contents;
  for (std::size_t k = 0; k < codes.size(); ++k) contents.meshes.push_back(Mesh{x.placed.frames[k], model.faces()});
  contents.code_files = {{"codes.npy", codes}};
  if (!no_png)
    contents.picture = extrapolation_picture(files[1], files[2], static_cast<int>(codes.size()), static_cast<int>(K));
  contents.start = t0;
  doc = write_path_folder(folder.staging(), contents, doc);
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::cout << "extrapolate: " << codes.size() << " frames (" << (linear ? "linear" : "BaRe-ESA shooting")
              << ") from " << files[1] << " [" << input_kind_label(a) << "] and " << files[2] << " [" << input_kind_label(b) << "] in "
              << *out_dir << (failure ? " (stopped early)" : "") << "\n";
  if (failure) {
    std::cerr << "baresa extrapolate: stopped at step " << failure->step << " of " << K << " (" << failure->kind
              << "); wrote the " << codes.size() << " frames before it: " << failure->message << "\n";
    return kExitPartialPath;
  }
  return 0;
}

// --help: the "### baresa extrapolate" section of docs/commands.md.
const CommandRegistration reg({"extrapolate", "extrapolate a motion from two frames by discrete geodesic shooting in a latent model", "", run_extrapolate});

}  // namespace
}  // namespace baresa::cli
