#include <baresa/core/error.hpp>
#include <baresa/match/parametrization.hpp>
#include <Eigen/Dense>
#include <string>

namespace baresa {

Eigen::VectorXd flatten(const Vertices& q) {
  return Eigen::Map<const Eigen::VectorXd>(q.data(), q.size());
}

Vertices unflatten(const Eigen::VectorXd& x) {
  if (x.size() % 3 != 0)
    throw InputError("code of length " + std::to_string(x.size()) + " is not a multiple of 3");
  return Eigen::Map<const Vertices>(x.data(), x.size() / 3, 3);
}

VertexParametrization::VertexParametrization(Eigen::Index num_vertices) : nV_(num_vertices) {
  if (num_vertices <= 0) throw InputError("vertex parametrization needs at least one vertex");
}

Vertices VertexParametrization::decode(const Eigen::VectorXd& x) const {
  if (x.size() != 3 * nV_)
    throw InputError("vertex code of length " + std::to_string(x.size()) + ", expected " +
                     std::to_string(3 * nV_));
  return unflatten(x);
}

Eigen::VectorXd VertexParametrization::pullback(const Vertices& g) const { return flatten(g); }

Eigen::VectorXd VertexParametrization::encode(const Vertices& q) const {
  if (q.rows() != nV_)
    throw InputError("mesh with " + std::to_string(q.rows()) + " vertices, expected " +
                     std::to_string(nV_));
  return flatten(q);
}

AffineParametrization::AffineParametrization(Vertices mean, Eigen::MatrixXd basis)
    : mean_(std::move(mean)), basis_(std::move(basis)) {
  if (basis_.cols() == 0) throw InputError("affine parametrization with an empty basis");
  if (basis_.rows() != 3 * mean_.rows())
    throw InputError("affine basis has " + std::to_string(basis_.rows()) + " rows, expected 3 x " +
                     std::to_string(mean_.rows()) + " vertices");
  const Eigen::MatrixXd gram = basis_.transpose() * basis_;
  // Pseudo-inverse through the symmetric eigendecomposition: a rank-deficient basis still
  // encodes (minimum-norm least squares).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const Eigen::VectorXd ev = eig.eigenvalues();
  const double cutoff = 1e-12 * std::max(ev.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(ev.size());
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev[i] > cutoff) inv[i] = 1.0 / ev[i];
  gram_inverse_ = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

Vertices AffineParametrization::decode(const Eigen::VectorXd& alpha) const {
  if (alpha.size() != basis_.cols())
    throw InputError("latent code of length " + std::to_string(alpha.size()) + ", expected " +
                     std::to_string(basis_.cols()));
  const Eigen::VectorXd q = flatten(mean_) + basis_ * alpha;
  return unflatten(q);
}

Eigen::VectorXd AffineParametrization::pullback(const Vertices& g) const {
  return basis_.transpose() * flatten(g);
}

Eigen::VectorXd AffineParametrization::encode(const Vertices& q) const {
  if (q.rows() != mean_.rows())
    throw InputError("mesh with " + std::to_string(q.rows()) + " vertices, expected " +
                     std::to_string(mean_.rows()));
  return gram_inverse_ * (basis_.transpose() * (flatten(q) - flatten(mean_)));
}

}  // namespace baresa
