// The model's floor (model_floor.hpp).
#include <baresa/core/error.hpp>
#include <baresa/eval/model_floor.hpp>
#include <Eigen/SVD>
#include <limits>

namespace baresa::eval {

void kabsch(const Vertices& A, const Vertices& B, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  const Eigen::RowVector3d ca = A.colwise().mean(), cb = B.colwise().mean();
  const Eigen::Matrix3d H = (A.rowwise() - ca).transpose() * (B.rowwise() - cb);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  *R = svd.matrixV() * D * svd.matrixU().transpose();
  *t = cb.transpose() - *R * ca.transpose();
}

ModelFloor model_floor(const LatentModel& model, const Vertices& X) {
  if (X.rows() != model.num_vertices())
    throw InputError("model floor: the truth has " + std::to_string(X.rows()) +
                     " vertices, the model " + std::to_string(model.num_vertices()));
  ModelFloor f;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  kabsch(X, model.template_mesh().V, &R, &t);
  double last = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 30; ++round) {
    const Vertices Y = (X * R.transpose()).rowwise() + t.transpose();
    f.code = model.encode(Y);
    const Vertices P = model.decode(f.code);
    f.rotation = R;
    f.translation = t;
    f.mean_error = (P - Y).rowwise().norm().mean();
    f.in_truth_frame = (P.rowwise() - t.transpose()) * R;  // Rᵀ (p − t), rows
    f.rounds = round + 1;
    if (last - f.mean_error < 1e-6) break;
    last = f.mean_error;
    kabsch(X, P, &R, &t);
  }
  return f;
}

}  // namespace baresa::eval
