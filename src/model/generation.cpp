#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/json_input.hpp"

namespace baresa {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One retrieval folder: the last row of result.json's "path_codes" (N x (n+m)), otherwise
// code.npy.
void add_folder(const fs::path& dir, const LatentModel& model, GenerationCodes& out) {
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
      for (std::size_t i = 0; i + 1 < pc.size(); ++i) row(i);  // every row is checked
      out.codes.push_back(row(pc.size() - 1));
      ++out.from_path_codes;
      return;
    }
  }
  if (!fs::exists(dir / "code.npy")) throw InputError(dir.string() + ": no code.npy");
  out.codes.push_back(read_code((dir / "code.npy").string(), model));
  ++out.from_codes;
}

json fit_json(const GaussianMixtureFit& f) {
  return {{"components", f.mixture.components()},
          {"iterations", f.iterations},
          {"converged", f.converged},
          {"mean_log_likelihood", f.log_likelihood},
          {"covariance_floor", f.floor},
          {"weights", std::vector<double>(f.mixture.weights.data(), f.mixture.weights.data() + f.mixture.weights.size())},
          {"notes", f.notes},
          {"warnings", f.warnings}};
}

}  // namespace

GenerationCodes read_generation_codes(const std::string& path, const LatentModel& model) {
  GenerationCodes out;
  if (!fs::exists(path)) throw InputError(path + ": no such file or folder");
  if (!fs::is_directory(path)) {  // a (k, n+m) .npy of codes
    out.codes = read_codes(path, model);
    out.from_codes = static_cast<int>(out.codes.size());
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
  if (out.codes.empty()) throw InputError(path + ": no retrieval results (sub-folders with code.npy)");
  return out;
}

GeodesicVelocity geodesic_velocity(const LatentModel& model, const Eigen::VectorXd& code, int K,
                                   const ComputeOptions& compute, int iterations, const LatentContext* context) {
  if (K < 1) throw InputError("geodesic velocity: K must be >= 1");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.code_size());
  GeodesicVelocity out;
  if (K == 1) {  // one segment: the straight line is the discrete geodesic
    out.velocity = code;
    return out;
  }
  InterpolationOptions io;
  io.points = K + 1;
  io.iterations = iterations;
  io.h2_compute = compute;
  io.progress = false;
  const InterpolationResult r = interpolate(model, {zero, std::nullopt, {}}, {code, std::nullopt, {}}, io, context);
  out.velocity = static_cast<double>(K) * (r.codes[1] - r.codes[0]);
  out.iterations = r.iterations;
  out.energy = r.energy;
  out.straight_energy = r.straight_energy;
  return out;
}

void check_generation_options(const GenerationOptions& options) {
  check_integer_range("generate", "count", options.count, 1, 100000);
  // The velocity's boundary value problem is an interpolation of steps + 1 points (at most 1000).
  check_integer_range("generate", "steps", options.steps, 1, 999);
  check_integer_at_least("generate", "pose_components", options.pose_components, 1);
  check_integer_at_least("generate", "shape_components", options.shape_components, 1);
  check_integer_range("generate", "geodesic_iterations", options.geodesic_iterations, 1, 100000);
}

namespace {

// Options in range and every code of the model's size and finite, before any work.
void check_generation_input(const LatentModel& model, const std::vector<Eigen::VectorXd>& codes,
                            const GenerationOptions& options) {
  check_generation_options(options);
  if (codes.empty()) throw InputError("generate: no codes to fit");
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (codes[i].size() != model.code_size())
      throw InputError("generate: code " + std::to_string(i) + " has " + std::to_string(codes[i].size()) +
                       " entries, the model's codes " + std::to_string(model.code_size()));
    if (!codes[i].allFinite()) throw InputError("generate: code " + std::to_string(i) + " is not finite");
  }
}

}  // namespace

GenerationResult generate_bodies(const LatentModel& model, const std::vector<Eigen::VectorXd>& codes,
                                 const GenerationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_generation_input(model, codes, options);
  const int n = model.pose_dims(), m = model.shape_dims(), K = options.steps;
  GenerationResult result;
  result.samples = static_cast<int>(codes.size());
  Eigen::MatrixXd V(static_cast<Eigen::Index>(codes.size()), model.code_size());
  // One path-energy context for every velocity: its metric's device set-up and the latent Gram
  // matrices of the preconditioner cost more than a short boundary value problem.
  const LatentContext context = K > 1 ? make_latent_context(model, options.compute) : LatentContext{};
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (options.progress)
      progress("generate: geodesic velocity " + std::to_string(i + 1) + "/" + std::to_string(codes.size()));
    result.data.push_back(
        geodesic_velocity(model, codes[i], K, options.compute, options.geodesic_iterations, &context));
    V.row(static_cast<Eigen::Index>(i)) = result.data.back().velocity.transpose();
  }
  result.geodesic_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options.progress)
    progress("generate: fitting mixtures to " + std::to_string(V.rows()) + " initial velocities");
  GaussianMixtureOptions go;
  go.seed = options.seed;
  if (n > 0) {
    go.components = options.pose_components;
    result.pose_fit = fit_gaussian_mixture(V.leftCols(n), go);
  }
  if (m > 0) {
    go.components = options.shape_components;
    go.seed = options.seed + 1;
    result.shape_fit = fit_gaussian_mixture(V.rightCols(m), go);
  }

  // Samples: per body one pose draw then one shape draw from one stream.
  DeterministicRandom rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  result.bodies.resize(static_cast<std::size_t>(options.count));
  for (auto& b : result.bodies) {
    b.velocity = Eigen::VectorXd::Zero(model.code_size());
    if (n > 0) b.velocity.head(n) = result.pose_fit->mixture.sample(rng);
    if (m > 0) b.velocity.tail(m) = result.shape_fit->mixture.sample(rng);
  }
  const auto metric = latent_metric(model, options.compute);  // Float64 (latent_metric)
  result.device = metric->device_description();
  result.compute = metric->compute();
  ShootingOptions so = options.shooting;
  so.progress = false;
  // Hints name what generate offers: more steps (shorter ones), another seed.
  so.substeps_option = so.tolerance_option = "";
  so.too_far_hint = "the sampled velocity is too long for the model to shoot in " + std::to_string(K) +
                    " steps; ask for more " + options.steps_option + " (now " + std::to_string(K) + ") or another " +
                    options.seed_option;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.code_size());
  for (std::size_t i = 0; i < result.bodies.size(); ++i) {
    GeneratedBody& b = result.bodies[i];
    so.label = "generate body " + std::to_string(i);  // i: the index of body_00i.obj and samples[i]
    const auto tb = std::chrono::steady_clock::now();
    // The discretisation the velocity came from: α_1 = α_0 + v / K (see the header).
    try {
      b.shot = shoot(model, zero, b.velocity / K, K, so, metric);
    } catch (const ShootingError& e) {
      if (e.input_fault()) throw InputError(e.what());  // the draw's fault, not the computation's
      throw;
    }
    b.code = b.shot.codes.back();
    for (const auto& s : b.shot.steps)
      b.max_relative_residual = std::max(b.max_relative_residual, s.residual / std::max(s.scale, 1e-300));
    b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    if (options.progress)
      progress("generate: body " + std::to_string(i) + " done (" + std::to_string(i + 1) + " of " +
               std::to_string(result.bodies.size()) + ", " + std::to_string(b.seconds) + " s)");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

json generation_report_json(const LatentModel& model, const GenerationResult& result,
                            const GenerationCodes& input, const GenerationOptions& options) {
  json doc;
  json its = json::array();
  for (const auto& d : result.data) its.push_back(d.iterations);
  doc["fit"] = {{"samples", result.samples},
                {"codes_from_path_codes", input.from_path_codes},
                {"codes_from_codes", input.from_codes},
                {"velocity_definition",
                 "K (alpha_1 - alpha_0) of the K-segment discrete geodesic from the template (alpha_0 = 0) to "
                 "each code (boundary value problem, ends fixed); bodies are shot from alpha_0 = 0, "
                 "alpha_1 = v / K"},
                {"geodesic_iterations", its},
                {"geodesic_seconds", result.geodesic_seconds}};
  if (result.pose_fit) doc["fit"]["pose"] = fit_json(*result.pose_fit);
  if (result.shape_fit) doc["fit"]["shape"] = fit_json(*result.shape_fit);
  json samples = json::array();
  for (std::size_t i = 0; i < result.bodies.size(); ++i) {
    const GeneratedBody& b = result.bodies[i];
    int substeps = 1;
    for (const auto& s : b.shot.steps) substeps = std::max(substeps, s.substeps);
    samples.push_back({{"index", i},
                       {"max_relative_residual", b.max_relative_residual},
                       {"seconds", b.seconds},
                       {"substeps", substeps},
                       {"velocity_norm", b.velocity.norm()}});
  }
  doc["seed"] = options.seed;
  doc["count"] = options.count;
  doc["steps"] = options.steps;
  doc["model_fingerprint"] = model.fingerprint();
  doc["device"] = result.device;
  doc["backend"] = backend_key(result.compute);
  doc["precision"] = precision_key(result.compute);
  doc["samples"] = samples;
  doc["generation_seconds"] = result.seconds;
  return doc;
}

}  // namespace baresa
