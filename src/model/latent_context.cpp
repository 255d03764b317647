#include <baresa/cl/compute_choice.hpp>
#include <algorithm>
#include <fstream>
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/stage.hpp>
#include <Eigen/Cholesky>
#include <baresa/model/latent_context.hpp>
#include <baresa/varifold/varifold.hpp>

namespace baresa {

LatentContext make_latent_context(const LatentModel& model, ComputeOptions h2_compute, bool precondition) {
  const ComputeChoice choice = choose_compute(h2_compute, Fp64Fallback::Float32);
  if (choice.fell_back) progress("latent: device has no fp64, path energy in fp32");
  h2_compute = choice.compute;
  LatentContext c;
  auto metric = std::make_shared<H2Metric>(model.faces(), model.num_vertices(), model.metric(), h2_compute);
  c.device = metric->device_description();
  c.compute = h2_compute;
  c.metric = metric;
  if (precondition) {
    const auto& param = *model.parametrization();
    c.metric_gram = latent_gram(param, h2_preconditioner_matrix(model.template_mesh(), model.metric()));
    const Eigen::SparseMatrix<double> mass = lumped_mass_matrix(model.template_mesh());
    c.mass_gram = latent_gram(param, mass);
    c.template_area = mass.sum();
    Eigen::MatrixXd g = c.metric_gram;
    // A tiny ridge keeps a rank-deficient basis usable.
    g.diagonal().array() += 1e-12 * g.diagonal().cwiseAbs().maxCoeff();
    auto llt = std::make_shared<Eigen::LLT<Eigen::MatrixXd>>(g);
    if (llt->info() != Eigen::Success)
      throw InputError("model: the basis is rank-deficient (its metric Gram matrix is not positive definite)");
    c.preconditioner = [llt](const Eigen::VectorXd& x) { return Eigen::VectorXd(llt->solve(x)); };
  }
  return c;
}

namespace {

struct LatentSchedule {
  const char* name;
  const char* json;
};

// Chosen on data (README "Registration, interpolation, transfer", bench/register_bench.cpp):
// on a held-out mannequin scan (shake_arms, 36k faces, 2 mm noise, 3 holes) with the demo's
// trained model, λ = 1e3 / 1e4 / 1e5 in the two varifold stages gave mean vertex errors to
// the ground truth of 20.0 / 32.6 / 30.4 mm at nearly the same Chamfer (16.1 / 16.6 / 16.9 mm):
// a larger λ fits the noise with the few latent directions and bends the rest of the body.
const std::vector<LatentSchedule>& latent_schedules() {
  static const std::vector<LatentSchedule> all = {
      {"latent", R"({
  "name": "latent",
  "description": "latent code retrieval of human bodies in metres: current 0.4 -> 0.2 -> 0.1 m, varifold 0.05 -> 0.025 m, lambda 1e3 on D/<T,T>, N = 5",
  "sigma_unit": "metres",
  "stages": [
    {"sigma": 0.4,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.2,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.1,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.05,  "lambda": 1e3, "kernel": "varifold", "iterations": 60, "points": 5},
    {"sigma": 0.025, "lambda": 1e3, "kernel": "varifold", "iterations": 60, "points": 5}
  ]
})"},
      {"latent-tight", R"({
  "name": "latent-tight",
  "description": "latent code retrieval when the model spans the scans well (e.g. bodies decoded from the model): as latent, lambda 1e4 in the varifold stages",
  "sigma_unit": "metres",
  "stages": [
    {"sigma": 0.4,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.2,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.1,   "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.05,  "lambda": 1e4, "kernel": "varifold", "iterations": 60, "points": 5},
    {"sigma": 0.025, "lambda": 1e4, "kernel": "varifold", "iterations": 60, "points": 5}
  ]
})"},
      {"latent-coarse", R"({
  "name": "latent-coarse",
  "description": "latent code retrieval, coarse templates (~3 cm edges): current 0.4 -> 0.2 -> 0.1 m, varifold 0.05 m, lambda 1e3 on D/<T,T>, N = 5",
  "sigma_unit": "metres",
  "stages": [
    {"sigma": 0.4,  "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.2,  "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.1,  "lambda": 1e3, "kernel": "current",  "iterations": 40, "points": 5},
    {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 80, "points": 5}
  ]
})"},
  };
  return all;
}

}  // namespace

const std::vector<std::string>& latent_schedule_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : latent_schedules()) n.push_back(s.name);
    return n;
  }();
  return names;
}

Schedule load_latent_schedule(const std::string& name_or_path) {
  for (const auto& s : latent_schedules())
    if (name_or_path == s.name) return parse_schedule(s.json, std::string("built-in schedule ") + s.name);
  const auto& generic = builtin_schedule_names();
  const bool looks_like_file = name_or_path.find('/') != std::string::npos ||
                               name_or_path.find(".json") != std::string::npos;
  if (!looks_like_file && std::find(generic.begin(), generic.end(), name_or_path) == generic.end() &&
      !std::ifstream(name_or_path)) {
    // An unknown name: say every name a latent command takes, latent ones first.
    std::string known;
    for (const auto& n : latent_schedule_names()) known += (known.empty() ? "" : ", ") + n;
    for (const auto& n : generic) known += ", " + n;
    throw InputError("unknown schedule \"" + name_or_path + "\" (built-in: " + known + "; or give a JSON file)");
  }
  return load_schedule(name_or_path);
}

}  // namespace baresa
