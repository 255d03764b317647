// baresa interpolate: the latent boundary value problem between two scans, meshes or codes.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/render/render.hpp>
#include <chrono>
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

int run_interpolate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const long long K = args.integer("--points", 10);
  const bool linear = args.flag("--linear");
  const bool no_png = args.flag("--no-png");
  InterpolationOptions io;
  io.lambda = args.number("--lambda", io.lambda);
  io.sigma = args.number("--sigma", io.sigma);
  io.iterations = static_cast<int>(args.integer("--iterations", io.iterations));
  RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 3) throw UsageError("expected MODEL A B (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (K < 2 || K > 1000) throw UsageError("--points must be in 2..1000");
  if (!(io.lambda > 0) || !(io.sigma > 0) || io.iterations < 0)
    throw UsageError("--lambda and --sigma must be > 0, --iterations >= 0");
  io.points = static_cast<int>(K);
  io.linear = linear;
  io.progress = !common.quiet;
  io.varifold_compute.device = common.device;
  io.h2_compute.device = common.device;
  io.truncate = ro.truncate;

  for (int i = 1; i <= 2; ++i)
    if (!fs::exists(files[i])) throw InputError(files[i] + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);
  // Read every input before any work.
  // A mesh in the model's template connectivity is encoded exactly by least squares (a fixed
  // end, as `extrapolate` does); any other mesh is a scan whose code is retrieved.
  InterpolationEnd ends[2];
  std::optional<Mesh> scans[2];
  std::string kinds[2];
  for (int i = 0; i < 2; ++i) {
    const std::string& p = files[i + 1];
    if (is_code_path(p)) {
      ends[i].code = code_from_path(p, model);
      kinds[i] = "code (fixed)";
    } else {
      Mesh m = read_mesh(p);
      validate(m, p);
      if (m.F.rows() == 0) throw InputError(p + ": no faces");
      if (m.V.rows() == model.num_vertices() && m.F.rows() == model.faces().rows() && m.F == model.faces()) {
        ends[i].code = model.encode(m.V);
        kinds[i] = "registered mesh (encoded, fixed)";
      } else {
        scans[i] = std::move(m);
        kinds[i] = "scan (registered)";
      }
    }
  }
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  json ends_json = json::array();
  for (int i = 0; i < 2; ++i) {
    json e = {{"input", files[i + 1]}};
    if (scans[i]) {
      ro.label = i == 0 ? "register A" : "register B";
      const RegistrationResult r = register_scan(model, *scans[i], ro, &context);
      ends[i].code = r.code;
      if (!linear) ends[i].scan = r.scan;
      e["retrieval_seconds"] = r.seconds;
      e["retrieved_code"] = std::vector<double>(r.code.data(), r.code.data() + r.code.size());
    }
    e["kind"] = kinds[i];
    ends_json.push_back(e);
  }
  const InterpolationResult res = interpolate(model, ends[0], ends[1], io, &context);

  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec || !fs::is_directory(*out_dir)) throw InputError(*out_dir + ": cannot create output directory");
  const fs::path d(*out_dir);
  json written = json::array();
  std::vector<Mesh> frames;
  for (int k = 0; k < io.points; ++k) {
    frames.push_back(Mesh{res.frames[k], model.faces()});
    const std::string name = strip_name(k, "frame", "obj");
    write_mesh((d / name).string(), frames.back());
    written.push_back(name);
  }
  write_codes((d / "codes.npy").string(), res.codes);
  written.push_back("codes.npy");
  if (!no_png) {
    RenderOptions rend;
    rend.height = 400;
    rend.width = 200 * io.points;
    rend.view = "front";
    write_png((d / "strip.png").string(), render(frames, rend));
    written.push_back("strip.png");
  }
  written.push_back("result.json");
  json doc = {{"model", files[0]},
              {"ends", ends_json},
              {"points", io.points},
              {"linear", linear},
              {"sigma", io.sigma},
              {"lambda", io.lambda},
              {"energy", res.energy},
              {"straight_energy", res.straight_energy},
              {"data_start", res.start_data},
              {"data_end", res.end_data},
              {"iterations", res.iterations},
              {"stop", res.stop_reason},
              {"interpolation_seconds", res.seconds},
              {"device", context.device},
              {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
              {"files", written}};
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("interpolated %s [%s] -> %s [%s]: K = %d%s, E = %.6g (straight line in codes: %.6g), %.1f s; wrote %zu files to %s\n",
                files[1].c_str(), kinds[0].c_str(), files[2].c_str(), kinds[1].c_str(), io.points,
                linear ? " (linear model)" : "", res.energy,
                res.straight_energy, doc["seconds"].get<double>(), written.size(), out_dir->c_str());
  return 0;
}

const CommandRegistration reg(
    {"interpolate", "latent interpolation (boundary value problem) between two scans or codes",
     "usage: baresa interpolate MODEL A B --out DIR [--points K] [--linear] [--lambda L] [--sigma S]\n"
     "                          [--iterations I] [retrieval options of `register`] [--no-png] [--json]\n\n"
     "A and B are meshes in the model's template connectivity (encoded exactly by least squares:\n"
     "fixed codes, as `extrapolate` does), scans of any other connectivity (their codes are retrieved\n"
     "as `register` does; free ends with a data term), code .npy files or `register` output folders\n"
     "(fixed codes). result.json's ends[].kind and the summary line say which. Minimises\n"
     "E + lambda D_sigma(F(alpha_0), A)/<A,A> + lambda D_sigma(F(alpha_{K-1}), B)/<B,B> over the codes\n"
     "(data terms only at scan ends), from the straight line between the codes.\n\n"
     "  --points K     path points (default 10)\n"
     "  --linear       the linear model: the straight line between the codes (no optimisation)\n"
     "  --lambda L     weight of each normalised data term (default 1e3); --sigma S (default 0.025 m)\n"
     "  --iterations I L-BFGS iterations (default 100)\n"
     "Writes DIR/frame_000.obj .. frame_{K-1}.obj (model frame), codes.npy (K, n + m), strip.png and\n"
     "result.json (last: energy, straight_energy, data terms, seconds).\n",
     run_interpolate});

}  // namespace
}  // namespace baresa::cli
