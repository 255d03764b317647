#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/Dense>
#include <string>
#include <algorithm>
#include <baresa/core/error.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <cmath>
#include <vector>

namespace baresa {

Eigen::SparseMatrix<double> h2_preconditioner_matrix(const Mesh& at, const H2Parameters& p) {
  const Eigen::Index nV = at.V.rows();
  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> lt;
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(nV);
  for (Eigen::Index f = 0; f < at.F.rows(); ++f) {
    const int idx[3] = {at.F(f, 0), at.F(f, 1), at.F(f, 2)};
    const Eigen::Vector3d x[3] = {at.V.row(idx[0]).transpose(), at.V.row(idx[1]).transpose(),
                                  at.V.row(idx[2]).transpose()};
    const double area = 0.5 * (x[1] - x[0]).cross(x[2] - x[0]).norm();
    for (int k = 0; k < 3; ++k) mass[idx[k]] += area / 3.0;
    if (!(area > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      // cot of the angle at vertex k, weight ½ cot on the opposite edge (i, j).
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const Eigen::Vector3d u = x[i] - x[k], v = x[j] - x[k];
      const double cot = u.dot(v) / u.cross(v).norm();
      const double w = 0.5 * cot;
      lt.emplace_back(idx[i], idx[j], -w);
      lt.emplace_back(idx[j], idx[i], -w);
      lt.emplace_back(idx[i], idx[i], w);
      lt.emplace_back(idx[j], idx[j], w);
    }
  }
  const double total_mass = mass.sum();
  if (!(total_mass > 0)) throw InputError("preconditioner: the mesh has no area");
  Eigen::SparseMatrix<double> L(nV, nV);
  L.setFromTriplets(lt.begin(), lt.end());
  // Isolated vertices get a small mass so P stays definite.
  const double floor_mass = 1e-6 * total_mass / static_cast<double>(nV);
  Eigen::VectorXd inv_mass(nV);
  for (Eigen::Index i = 0; i < nV; ++i) inv_mass[i] = 1.0 / std::max(mass[i], floor_mass);

  const double first[4] = {p.a1, p.b1, p.c1, p.d1};
  double hi = 0, lo = 1e300;
  for (double c : first) {
    hi = std::max(hi, c);
    if (c > 0) lo = std::min(lo, c);
  }
  const double c = hi > 0 ? std::sqrt(hi * lo) : 0.0;

  Eigen::SparseMatrix<double> Mm(nV, nV);
  {
    std::vector<Triplet> mt;
    for (Eigen::Index i = 0; i < nV; ++i) mt.emplace_back(i, i, std::max(mass[i], floor_mass));
    Mm.setFromTriplets(mt.begin(), mt.end());
  }
  Eigen::SparseMatrix<double> P = c * L;
  if (p.a2 > 0) {
    const Eigen::SparseMatrix<double> LML = L * inv_mass.asDiagonal() * L;
    P += p.a2 * LML;
  }
  // a0 M, or a small multiple of M when a0 = 0 so that P is invertible.
  const double a0 = p.a0 > 0 ? p.a0 : 1e-6 * (c + p.a2 + 1e-300);
  P += a0 * Mm;
  P.makeCompressed();
  return P;
}

LinearOperator h2_vertex_preconditioner(const Mesh& at, const H2Parameters& p) {
  const Eigen::Index nV = at.V.rows();
  const Eigen::SparseMatrix<double> P = h2_preconditioner_matrix(at, p);
  auto solver = std::make_shared<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>(P);
  if (solver->info() != Eigen::Success) throw Error("preconditioner: factorisation failed");
  return [solver, nV](const Eigen::VectorXd& g) {
    // Codes are row-major (x, y, z per vertex): solve for the three coordinate columns.
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> G(g.data(), nV, 3);
    const Eigen::MatrixXd X = solver->solve(Eigen::MatrixXd(G));
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> Xr = X;
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(Xr.data(), 3 * nV));
  };
}

Eigen::MatrixXd latent_gram(const AffineParametrization& param, const Eigen::SparseMatrix<double>& A) {
  const Eigen::MatrixXd& B = param.basis();
  const Eigen::Index nV = param.num_vertices(), k = B.cols();
  if (A.rows() != nV || A.cols() != nV) throw InputError("latent Gram: matrix size differs from the vertex count");
  // (A ⊗ I₃) B column by column: reshape each column to nV x 3, multiply, flatten.
  Eigen::MatrixXd AB(3 * nV, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> c(B.col(j).data(), nV, 3);
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> ac = A * c;
    AB.col(j) = Eigen::Map<const Eigen::VectorXd>(ac.data(), 3 * nV);
  }
  Eigen::MatrixXd gram = B.transpose() * AB;
  return 0.5 * (gram + gram.transpose());
}

Eigen::SparseMatrix<double> lumped_mass_matrix(const Mesh& at) {
  const Eigen::Index nV = at.V.rows();
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(nV);
  for (Eigen::Index f = 0; f < at.F.rows(); ++f) {
    const Eigen::Vector3d a = at.V.row(at.F(f, 0)).transpose(), b = at.V.row(at.F(f, 1)).transpose(),
                          c = at.V.row(at.F(f, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) mass[at.F(f, k)] += area / 3.0;
  }
  Eigen::SparseMatrix<double> M(nV, nV);
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index i = 0; i < nV; ++i) t.emplace_back(i, i, mass[i]);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

LinearOperator h2_latent_preconditioner(const AffineParametrization& param, const Mesh& at,
                                        const H2Parameters& p) {
  if (at.V.rows() != param.num_vertices())
    throw InputError("latent preconditioner: mesh has " + std::to_string(at.V.rows()) +
                     " vertices, the parametrization decodes " +
                     std::to_string(param.num_vertices()));
  Eigen::MatrixXd gram = latent_gram(param, h2_preconditioner_matrix(at, p));
  // A tiny ridge keeps a rank-deficient basis usable.
  gram.diagonal().array() += 1e-12 * gram.diagonal().cwiseAbs().maxCoeff();
  auto llt = std::make_shared<Eigen::LLT<Eigen::MatrixXd>>(gram);
  if (llt->info() != Eigen::Success) throw Error("latent preconditioner: Cholesky failed");
  return [llt](const Eigen::VectorXd& g) { return Eigen::VectorXd(llt->solve(g)); };
}

}  // namespace baresa
