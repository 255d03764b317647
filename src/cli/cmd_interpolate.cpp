// baresa interpolate: the latent boundary value problem between two scans, meshes or codes.
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/path_folder.hpp>
#include <baresa/model/path_pictures.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/core/output_folder.hpp>
#include <chrono>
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

int run_interpolate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  args.retired("--iterations", "--max-iterations");
  args.exclusive({"--linear", "--max-iterations"});
  args.exclusive({"--linear", "--lambda"});
  args.exclusive({"--linear", "--sigma"});
  const auto out_dir = args.option("--out");
  const bool overwrite = args.flag("--overwrite");
  InterpolationOptions io;
  io.points = args.int_value("--points", 10);
  io.linear = args.flag("--linear");
  const bool no_png = args.flag("--no-png");
  io.lambda = args.number("--lambda", io.lambda);
  io.sigma = args.number("--sigma", io.sigma);
  io.iterations = args.int_value("--max-iterations", io.iterations);
  RegistrationOptions ro = registration_options(args, common, "--retrieval-points");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 3) throw UsageError("expected MODEL A B (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  io.progress = !common.quiet;
  io.varifold_compute.device = common.device;
  io.h2_compute.device = common.device;
  io.truncate = ro.truncate;
  check_interpolation_options(io);  // the library's ranges, before any file is read

  for (int i = 1; i <= 2; ++i)
    if (!fs::exists(files[i])) throw InputError(files[i] + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);
  // Every input and the output folder are checked before any work.
  // A mesh in the model's template connectivity is encoded exactly by least squares (a fixed
  // end, as `extrapolate` does); any other mesh is a scan whose code is retrieved.
  InterpolationEnd ends[2];
  std::optional<Mesh> scans[2];
  std::string kinds[2];
  for (int i = 0; i < 2; ++i) {
    LatentInput in = read_latent_input(files[i + 1], model, ro.alignment);
    kinds[i] = input_kind_label(in, true);
    if (in.scan) scans[i] = std::move(in.scan);
    else ends[i].code = std::move(in.code);
  }
  OutputFolder folder(*out_dir, overwrite, "--overwrite");
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  json ends_json = json::array();
  for (int i = 0; i < 2; ++i) {
    json e = {{"input", files[i + 1]}};
    if (scans[i]) {
      ro.label = i == 0 ? "register A" : "register B";
      const RegistrationResult r = register_scan(model, *scans[i], ro, &context);
      // The retrieved code, the scan as fitted (the data term; not for the linear model) and
      // its alignment (the frames are placed back on the scans).
      ends[i] = interpolation_end(r);
      if (io.linear) ends[i].scan.reset();
      e["retrieval_seconds"] = r.seconds;
      e["retrieved_code"] = std::vector<double>(r.code.data(), r.code.data() + r.code.size());
    }
    e["kind"] = kinds[i];
    ends_json.push_back(e);
  }
  const InterpolationResult res = interpolate(model, ends[0], ends[1], io, &context);

  PathFolderContents contents;
  for (int k = 0; k < io.points; ++k) contents.meshes.push_back(Mesh{res.frames[k], model.faces()});
  contents.code_files = {{"codes.npy", res.codes}};
  if (!no_png) contents.picture = interpolation_picture(files[1], files[2], io.points, io.linear);
  contents.start = t0;
  json doc = {{"model", files[0]}, {"ends", ends_json}};
  doc.update(interpolation_report_json(model, res, io, context));
  doc = write_path_folder(folder.staging(), contents, doc);
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("interpolated %s [%s] -> %s [%s]: K = %d%s, E = %.6g (straight line in codes: %.6g), %.1f s; wrote %zu files to %s\n",
                files[1].c_str(), kinds[0].c_str(), files[2].c_str(), kinds[1].c_str(), io.points,
                io.linear ? " (linear model)" : "", res.energy,
                res.straight_energy, doc["seconds"].get<double>(), doc["files"].size(), out_dir->c_str());
  return 0;
}

// --help: the "### baresa interpolate" section of docs/commands.md.
const CommandRegistration reg({"interpolate", "latent interpolation (boundary value problem) between two scans or codes", "", run_interpolate});

}  // namespace
}  // namespace baresa::cli
