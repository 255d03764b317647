#pragma once
// The unknowns of a path point. A Parametrization maps a code x (a plain vector) to vertex
// positions q = decode(x), and pulls a vertex gradient g = dF/dq back to dF/dx. The path
// solver only ever sees codes, so one solver serves vertex-space matching (x = q, flattened
// row-major) and the latent space of docs/theory.md §5.1 (q = q̄ + B α, dF/dα = Bᵀ g) alike.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <memory>

namespace baresa {

class Parametrization {
 public:
  virtual ~Parametrization() = default;
  // Length of a code x.
  virtual Eigen::Index code_size() const = 0;
  // Vertices of the decoded mesh (its connectivity is the caller's).
  virtual Eigen::Index num_vertices() const = 0;
  // q = decode(x), nV x 3.
  virtual Vertices decode(const Eigen::VectorXd& x) const = 0;
  // dF/dx from dF/dq (the transpose of decode's Jacobian applied to g).
  virtual Eigen::VectorXd pullback(const Vertices& vertex_gradient) const = 0;
  // A code whose decoding is closest to q in the Euclidean sense (exact for vertices; least
  // squares for an affine map). Used to start paths from meshes.
  virtual Eigen::VectorXd encode(const Vertices& q) const = 0;
};

// x = q flattened row-major (x[3i+c] = q(i,c)); decode, pullback and encode are reshapes.
class VertexParametrization final : public Parametrization {
 public:
  explicit VertexParametrization(Eigen::Index num_vertices);
  Eigen::Index code_size() const override { return 3 * nV_; }
  Eigen::Index num_vertices() const override { return nV_; }
  Vertices decode(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd pullback(const Vertices& vertex_gradient) const override;
  Eigen::VectorXd encode(const Vertices& q) const override;

 private:
  Eigen::Index nV_;
};

// q = q̄ + B α with B a (3 nV) x k matrix whose column j is a deformation flattened row-major
// (B(3i+c, j) = component c of vertex i of basis vector j). pullback(g) = Bᵀ vec(g);
// encode(q) solves the normal equations (BᵀB) α = Bᵀ vec(q - q̄).
class AffineParametrization final : public Parametrization {
 public:
  // Throws InputError if B.rows() != 3 * mean.rows() or B has no columns.
  AffineParametrization(Vertices mean, Eigen::MatrixXd basis);
  Eigen::Index code_size() const override { return basis_.cols(); }
  Eigen::Index num_vertices() const override { return mean_.rows(); }
  Vertices decode(const Eigen::VectorXd& alpha) const override;
  Eigen::VectorXd pullback(const Vertices& vertex_gradient) const override;
  Eigen::VectorXd encode(const Vertices& q) const override;

  const Vertices& mean() const { return mean_; }
  const Eigen::MatrixXd& basis() const { return basis_; }

 private:
  Vertices mean_;
  Eigen::MatrixXd basis_;
  Eigen::MatrixXd gram_inverse_;  // (BᵀB)⁻¹, k x k, for encode
};

// Flattening helpers shared by the parametrizations and the solver.
Eigen::VectorXd flatten(const Vertices& q);
Vertices unflatten(const Eigen::VectorXd& x);

}  // namespace baresa
