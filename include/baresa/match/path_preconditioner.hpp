#pragma once
// A preconditioner for path problems under the H2 metric. The path energy's Hessian with
// respect to the free points is about 2 (N-1) T ⊗ G, T the tridiagonal (2, -1) matrix of the
// free time points (1 on the diagonal at a free end) and G the metric's matrix. Its a2 term
// is a bi-Laplacian (stiffness ~ h⁻⁴), which leaves plain L-BFGS crawling; using
//   H0 = (2 (N-1) T ⊗ P)⁻¹,   P = a0 M + c L + a2 L M⁻¹ L   (per coordinate)
// as the initial inverse Hessian of L-BFGS removes that stiffness. M is the lumped mass and L
// the cotangent stiffness of docs/theory.md §1 at one mesh, c = sqrt(max · min) of (a1, b1, c1, d1)
// stands in for the anisotropic first-order terms. P is factorised once (sparse LDLᵀ).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <baresa/match/parametrization.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/match/path_solver.hpp>

namespace baresa {

// P⁻¹ for vertex codes (length 3 nV) at mesh `at`. Throws InputError for a mesh whose masses
// vanish everywhere.
LinearOperator h2_vertex_preconditioner(const Mesh& at, const H2Parameters& parameters);

// P itself (nV x nV, acting on each coordinate), symmetric positive definite.
Eigen::SparseMatrix<double> h2_preconditioner_matrix(const Mesh& at, const H2Parameters& parameters);

// Bᵀ (A ⊗ I₃) B for a per-coordinate vertex matrix A (nV x nV), k x k, symmetrised: the
// latent Gram of P (metric) or of the lumped mass matrix (Euclidean L2 of displacements).
Eigen::MatrixXd latent_gram(const AffineParametrization& parametrization, const Eigen::SparseMatrix<double>& A);

// The lumped (barycentric) mass matrix of a mesh: a third of every incident face's area.
Eigen::SparseMatrix<double> lumped_mass_matrix(const Mesh& at);

// For latent codes q = q̄ + B α: (Bᵀ (P ⊗ I₃) B)⁻¹ (k x k, dense Cholesky), P at `at`
// (usually the template q̄ with its faces).
LinearOperator h2_latent_preconditioner(const AffineParametrization& parametrization,
                                        const Mesh& at, const H2Parameters& parameters);

}  // namespace baresa
