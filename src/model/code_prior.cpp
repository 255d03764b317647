#include <baresa/core/error.hpp>
#include <baresa/model/code_prior.hpp>
#include <string>

namespace baresa {

double CodePrior::value(const Eigen::VectorXd& code, Eigen::VectorXd* gradient) const {
  if (code.size() != mean.size())
    throw InputError("code prior: a code of " + std::to_string(code.size()) + " entries, expected " +
                     std::to_string(mean.size()));
  const Eigen::VectorXd d = code - mean;
  if (gradient) *gradient = d.cwiseProduct(inverse_variance);
  return 0.5 * d.cwiseAbs2().dot(inverse_variance);
}

std::optional<CodePrior> code_prior(const LatentModel& model) {
  const Eigen::MatrixXd& X = model.start_codes;
  if (X.rows() < 2 || X.cols() != model.code_size()) return std::nullopt;
  CodePrior p;
  p.samples = static_cast<int>(X.rows());
  p.mean = X.colwise().mean().transpose();
  const Eigen::VectorXd var =
      (X.rowwise() - p.mean.transpose()).cwiseAbs2().colwise().sum().transpose() / static_cast<double>(X.rows() - 1);
  const double floor = 1e-6 * var.maxCoeff();
  if (!(floor > 0)) return std::nullopt;  // every start code the same
  p.inverse_variance = var.cwiseMax(floor).cwiseInverse();
  return p;
}

}  // namespace baresa
