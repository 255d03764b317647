// baresa generate: random bodies from Gaussian mixtures of initial latent velocities of
// retrieval results, shot from the template (docs/theory.md §5.7).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/gaussian_mixture.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/latent_shooting.hpp>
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

struct Velocities {
  std::vector<Eigen::VectorXd> v;
  int from_paths = 0;  // (N-1)(α_1 - α_0) from a "path_codes" entry
  int from_codes = 0;  // α_{N-1} - α_0 with α_0 = 0 (straight-line velocity of the code)
};

// One retrieval folder: result.json with "path_codes" (N x (n+m)) gives (N-1)(α_1 - α_0);
// otherwise code.npy (α_{N-1}, retrieval from α_0 = 0) gives the straight-line velocity α_{N-1}.
void add_folder(const fs::path& dir, const LatentModel& model, Velocities& out) {
  const fs::path rj = dir / "result.json";
  if (fs::exists(rj)) {
    std::ifstream in(rj);
    const json j = json_input::parse(in, rj.string());
    if (j.contains("path_codes") && j["path_codes"].is_array() && j["path_codes"].size() >= 2) {
      const auto& pc = j["path_codes"];
      auto row = [&](std::size_t i) {
        if (!pc[i].is_array() || pc[i].size() != static_cast<std::size_t>(model.code_size()))
          throw InputError(rj.string() + ": path_codes[" + std::to_string(i) + "] is not a code of " +
                           std::to_string(model.code_size()) + " numbers");
        Eigen::VectorXd c(model.code_size());
        for (int k = 0; k < model.code_size(); ++k) {
          if (!pc[i][k].is_number())
            throw InputError(rj.string() + ": path_codes[" + std::to_string(i) + "] holds a non-number");
          c[k] = pc[i][k].get<double>();
        }
        return c;
      };
      out.v.push_back(static_cast<double>(pc.size() - 1) * (row(1) - row(0)));
      ++out.from_paths;
      return;
    }
  }
  if (!fs::exists(dir / "code.npy")) throw InputError(dir.string() + ": no code.npy");
  out.v.push_back(read_code((dir / "code.npy").string(), model));
  ++out.from_codes;
}

Velocities read_velocities(const std::string& path, const LatentModel& model) {
  Velocities out;
  if (!fs::exists(path)) throw InputError(path + ": no such file or folder");
  if (!fs::is_directory(path)) {  // a (k, n+m) .npy of codes
    for (const auto& c : read_codes(path, model)) out.v.push_back(c);
    out.from_codes = static_cast<int>(out.v.size());
    return out;
  }
  if (fs::exists(fs::path(path) / "code.npy")) {
    add_folder(path, model, out);
    return out;
  }
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_directory() && fs::exists(e.path() / "code.npy")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) add_folder(d, model, out);
  if (out.v.empty()) throw InputError(path + ": no retrieval results (sub-folders with code.npy)");
  return out;
}

json fit_json(const GaussianMixtureFit& f) {
  return {{"components", f.mixture.components()}, {"iterations", f.iterations},
          {"converged", f.converged}, {"mean_log_likelihood", f.log_likelihood},
          {"covariance_floor", f.floor}, {"weights", std::vector<double>(f.mixture.weights.data(),
                                                                         f.mixture.weights.data() + f.mixture.weights.size())},
          {"notes", f.notes}};
}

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
  const Velocities vel = read_velocities(*fit_path, model);
  OutputFolder folder(*out_dir, overwrite);
  const int n = model.pose_dims(), m = model.shape_dims();
  Eigen::MatrixXd V(static_cast<Eigen::Index>(vel.v.size()), model.code_size());
  for (std::size_t i = 0; i < vel.v.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = vel.v[i].transpose();
  progress("generate: fitting mixtures to " + std::to_string(V.rows()) + " initial velocities");

  json doc;
  doc["model"] = files[0];
  doc["fit"] = {{"input", *fit_path},
                {"samples", V.rows()},
                {"velocities_from_path_codes", vel.from_paths},
                {"velocities_from_codes", vel.from_codes},
                {"velocity_definition",
                 "(N-1)(alpha_1 - alpha_0) from result.json path_codes; otherwise alpha_{N-1} - alpha_0 "
                 "with alpha_0 = 0 from code.npy (the straight-line velocity of the retrieval path)"}};
  GaussianMixtureOptions go;
  go.seed = static_cast<std::uint64_t>(seed);
  std::optional<GaussianMixtureFit> pose_fit, shape_fit;
  if (n > 0) {
    go.components = static_cast<int>(P);
    pose_fit = fit_gaussian_mixture(V.leftCols(n), go);
    doc["fit"]["pose"] = fit_json(*pose_fit);
  }
  if (m > 0) {
    go.components = static_cast<int>(S);
    go.seed = static_cast<std::uint64_t>(seed) + 1;
    shape_fit = fit_gaussian_mixture(V.rightCols(m), go);
    doc["fit"]["shape"] = fit_json(*shape_fit);
  }

  // Samples: per body one pose draw then one shape draw from one stream.
  DeterministicRandom rng(static_cast<std::uint64_t>(seed) ^ 0x9e3779b97f4a7c15ULL);
  std::vector<Eigen::VectorXd> velocities, codes;
  for (long long i = 0; i < count; ++i) {
    Eigen::VectorXd v(model.code_size());
    if (n > 0) v.head(n) = pose_fit->mixture.sample(rng);
    if (m > 0) v.tail(m) = shape_fit->mixture.sample(rng);
    velocities.push_back(v);
  }
  const ComputeOptions compute = shooting_compute(common.device);
  const auto metric = latent_metric(model, compute);
  ShootingOptions so;
  so.progress = false;
  so.label = "generate";
  json samples = json::array();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.code_size());
  for (long long i = 0; i < count; ++i) {
    so.label = "generate body " + std::to_string(i);
    const ShootingResult r = shoot_velocity(model, zero, velocities[i], static_cast<int>(K), so, metric);
    codes.push_back(r.codes.back());
    double worst = 0, secs = 0;
    for (const auto& s : r.steps) {
      worst = std::max(worst, s.residual / std::max(s.scale, 1e-300));
      secs += s.seconds;
    }
    samples.push_back({{"index", i}, {"max_relative_residual", worst}, {"seconds", secs}});
    progress("generate: body " + std::to_string(i + 1) + "/" + std::to_string(count) + " (" +
             std::to_string(secs) + " s)");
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
    rend.height = std::min(320 * rows, 6000);
    write_png((d / "contact_sheet.png").string(), render(bodies, rend));
    written.push_back("contact_sheet.png");
  }
  written.push_back("result.json");
  doc["seed"] = seed;
  doc["count"] = count;
  doc["steps"] = K;
  doc["model_fingerprint"] = model.fingerprint();
  doc["device"] = metric->device_description();
  doc["backend"] = backend_key(compute);
  doc["precision"] = precision_key(compute);
  doc["samples"] = samples;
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
    "result.json), one such folder, or a (k, n+m) .npy of codes. The initial latent velocity of\n"
    "each is (N-1)(alpha_1 - alpha_0) when its result.json holds \"path_codes\", otherwise the code\n"
    "alpha_{N-1} itself (alpha_0 = 0: the straight-line velocity). Mixtures (EM, k-means++ start,\n"
    "full covariances with a floor) are fitted to the pose part and the shape part separately;\n"
    "each body draws a pose and a shape velocity v and is shot from the template alpha_0 = 0 with\n"
    "K steps (alpha_1 from v by the discrete Legendre transform); the body is alpha_K.\n"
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
