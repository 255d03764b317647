#pragma once
// Gaussian mixtures for random generation (docs/theory.md §5.7, paper §4.7: 10 components for the pose
// velocities, 6 for the shape velocities):
//
//   p(x) = Σ_c w_c N(x; μ_c, Σ_c),   Σ_c full, Σ_c ⪰ floor · I
//
// fitted by expectation–maximisation from a k-means++ start (first centre uniform, each next
// one drawn with probability ∝ squared distance to the nearest chosen centre, then hard
// assignment to the nearest centre). Every M-step adds the floor to the covariance diagonal,
// floor = covariance_floor × (mean per-coordinate variance of the data) (+1e-300), so a
// component on few or collinear samples stays positive definite. Responsibilities by
// log-sum-exp.
//
// Few fits: a component whose weight n_c (its expected count of fits) is below d + 1 has a
// sample covariance of rank < d, and its draws would be copies of its fits. Its covariance is
// widened as the posterior mean under an inverse-Wishart prior centred on the data's
// per-coordinate variance D = diag(Var x_j) with ν = d + 1 − n_c pseudo-fits:
//   Σ_c = (n_c S_c + ν D) / (n_c + ν)
// (S_c its weighted sample covariance; n_c >= d + 1 is left alone), and the fit says so in
// `warnings`. With one fit per component Σ_c ≈ D: draws spread like the data around each fit.
// Deterministic for a seed (DeterministicRandom; all loops in a fixed order), so a
// fit and the samples drawn from it are bit-for-bit reproducible.
#include <Eigen/Core>
#include <baresa/core/deterministic_random.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace baresa {

struct GaussianMixture {
  Eigen::VectorXd weights;                 // C, sum 1
  std::vector<Eigen::VectorXd> means;      // C of d
  std::vector<Eigen::MatrixXd> covariances;  // C of d x d, symmetric positive definite

  int components() const { return static_cast<int>(weights.size()); }
  int dims() const { return means.empty() ? 0 : static_cast<int>(means[0].size()); }
  // log p(x) of each row of X (n x d).
  Eigen::VectorXd log_density(const Eigen::MatrixXd& X) const;
  // One draw: component c with probability w_c (one uniform), then μ_c + L_c z with L_c the
  // Cholesky factor of Σ_c and z ~ N(0, I) (d normals).
  Eigen::VectorXd sample(DeterministicRandom& rng) const;
  // count draws as rows.
  Eigen::MatrixXd sample(DeterministicRandom& rng, int count) const;
};

struct GaussianMixtureOptions {
  int components = 1;
  int max_iterations = 500;
  double tolerance = 1e-10;  // stop when the mean log-likelihood changes by less (relative, + absolute 1e-12)
  double covariance_floor = 1e-6;  // relative to the mean per-coordinate variance
  bool widen_small_components = true;  // components with fewer than d + 1 fits (see above)
  std::uint64_t seed = 1;
};

struct GaussianMixtureFit {
  GaussianMixture mixture;
  int iterations = 0;
  bool converged = false;
  double log_likelihood = 0.0;  // mean over the samples
  double floor = 0.0;           // the absolute floor added to every covariance diagonal
  std::vector<std::string> notes;  // e.g. "3 components asked, 2 samples: using 2"
  std::vector<std::string> warnings;  // components widened for too few fits (see above)
};

// Fits a mixture to the rows of X (n x d, n >= 1). More components than samples are reduced
// to n (noted). Throws InputError for empty or non-finite data or components < 1.
GaussianMixtureFit fit_gaussian_mixture(const Eigen::MatrixXd& X, const GaussianMixtureOptions& options);

}  // namespace baresa
