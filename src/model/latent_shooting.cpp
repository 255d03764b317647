#include <baresa/model/latent_shooting.hpp>

namespace baresa {

std::shared_ptr<const H2Metric> latent_metric(const LatentModel& model, ComputeOptions compute) {
  compute.precision = Precision::Float64;
  return std::make_shared<H2Metric>(model.faces(), model.num_vertices(), model.metric(), compute);
}

ShootingResult shoot(const LatentModel& model, const Eigen::VectorXd& alpha0,
                     const Eigen::VectorXd& alpha1, int K, const ShootingOptions& options,
                     std::shared_ptr<const H2Metric> metric) {
  model.decode(alpha0);  // size checks with the model's message
  model.decode(alpha1);
  if (!metric) metric = latent_metric(model);
  return shoot(metric, model.parametrization(), alpha0, alpha1, K, options);
}

ShootingResult shoot_velocity(const LatentModel& model, const Eigen::VectorXd& alpha0,
                              const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options,
                              std::shared_ptr<const H2Metric> metric) {
  model.decode(alpha0);
  if (!metric) metric = latent_metric(model);
  return shoot_velocity(metric, model.parametrization(), alpha0, velocity, K, options);
}

}  // namespace baresa
