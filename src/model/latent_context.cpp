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

const std::vector<std::string>& latent_schedule_names() {
  return builtin_schedule_names(ScheduleFamily::Latent);
}

Schedule load_latent_schedule(const std::string& name_or_path) {
  const auto& latent = latent_schedule_names();
  if (std::find(latent.begin(), latent.end(), name_or_path) != latent.end())
    return builtin_schedule(name_or_path, ScheduleFamily::Latent);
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
