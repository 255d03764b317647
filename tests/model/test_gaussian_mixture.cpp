// Gaussian mixtures (model/gaussian_mixture.hpp): EM recovers the parameters of a sampled
// mixture, the covariance floor keeps degenerate data definite, fits and samples are
// bit-for-bit reproducible for a seed, the density integrates to one.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <baresa/core/error.hpp>
#include <baresa/model/gaussian_mixture.hpp>
#include <cmath>

using namespace baresa;

namespace {

GaussianMixture truth() {
  GaussianMixture g;
  g.weights = Eigen::Vector3d(0.5, 0.3, 0.2);
  g.means = {Eigen::Vector2d(0, 0), Eigen::Vector2d(6, 1), Eigen::Vector2d(-2, 7)};
  Eigen::Matrix2d a, b, c;
  a << 1.0, 0.6, 0.6, 0.8;
  b << 0.3, -0.1, -0.1, 0.5;
  c << 2.0, 0.0, 0.0, 0.2;
  g.covariances = {a, b, c};
  return g;
}

}  // namespace

TEST_CASE("EM recovers the weights, means and covariances of a sampled mixture") {
  const GaussianMixture g = truth();
  DeterministicRandom rng(11);
  const Eigen::MatrixXd X = g.sample(rng, 6000);
  GaussianMixtureOptions o;
  o.components = 3;
  o.seed = 4;
  const GaussianMixtureFit fit = fit_gaussian_mixture(X, o);
  CHECK(fit.converged);
  REQUIRE(fit.mixture.components() == 3);
  for (int t = 0; t < 3; ++t) {
    int best = 0;  // the fitted component nearest to true component t
    for (int c = 1; c < 3; ++c)
      if ((fit.mixture.means[c] - g.means[t]).norm() < (fit.mixture.means[best] - g.means[t]).norm()) best = c;
    MESSAGE("component " << t << ": weight " << fit.mixture.weights[best] << " (true " << g.weights[t]
                         << "), mean " << fit.mixture.means[best].transpose());
    CHECK(std::abs(fit.mixture.weights[best] - g.weights[t]) < 0.02);
    CHECK((fit.mixture.means[best] - g.means[t]).norm() < 0.06);
    CHECK((fit.mixture.covariances[best] - g.covariances[t]).norm() < 0.1 * g.covariances[t].norm());
  }
  // The fit explains the data better than the truth only by sampling noise.
  const double ll_true = g.log_density(X).mean();
  CHECK(fit.log_likelihood >= ll_true - 1e-9);
  CHECK(fit.log_likelihood - ll_true < 0.01);
  CHECK(fit.mixture.log_density(X).mean() == doctest::Approx(fit.log_likelihood).epsilon(1e-6));
}

TEST_CASE("Gaussian mixture: density integrates to one (2-D grid)") {
  const GaussianMixture g = truth();
  const double h = 0.05;
  const int nx = 360, ny = 320;  // x in [-8, 10), y in [-6, 10)
  Eigen::MatrixXd grid(nx * ny, 2);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) grid.row(i * ny + j) << -8 + (i + 0.5) * h, -6 + (j + 0.5) * h;
  const double total = g.log_density(grid).array().exp().sum() * h * h;
  CHECK(total == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE("Gaussian mixture: floor on collinear data, fewer samples than components, reproducibility") {
  // Samples on a line in 3-D: the covariance is singular without the floor.
  Eigen::MatrixXd X(50, 3);
  for (int i = 0; i < 50; ++i) X.row(i) << i * 0.1, 2 * i * 0.1, -i * 0.1;
  GaussianMixtureOptions o;
  o.components = 2;
  const GaussianMixtureFit fit = fit_gaussian_mixture(X, o);
  for (const auto& S : fit.mixture.covariances) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
    CHECK(es.eigenvalues().minCoeff() >= 0.999 * fit.floor);
  }
  CHECK(fit.floor > 0);
  // Three samples, five components: reduced (and said so).
  GaussianMixtureOptions five;
  five.components = 5;
  const GaussianMixtureFit small = fit_gaussian_mixture(X.topRows(3), five);
  CHECK(small.mixture.components() == 3);
  CHECK(small.notes.size() == 1);
  // Same seed, same bits; another seed may start elsewhere.
  const GaussianMixture g = truth();
  DeterministicRandom r1(3), r2(3);
  const Eigen::MatrixXd A = g.sample(r1, 500), B = g.sample(r2, 500);
  CHECK((A - B).cwiseAbs().maxCoeff() == 0.0);
  GaussianMixtureOptions o3;
  o3.components = 3;
  const GaussianMixtureFit f1 = fit_gaussian_mixture(A, o3), f2 = fit_gaussian_mixture(A, o3);
  for (int c = 0; c < 3; ++c) {
    CHECK((f1.mixture.means[c] - f2.mixture.means[c]).cwiseAbs().maxCoeff() == 0.0);
    CHECK((f1.mixture.covariances[c] - f2.mixture.covariances[c]).cwiseAbs().maxCoeff() == 0.0);
  }
  DeterministicRandom s1(9), s2(9);
  CHECK((f1.mixture.sample(s1, 20) - f2.mixture.sample(s2, 20)).cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_AS(fit_gaussian_mixture(Eigen::MatrixXd(0, 2), o), InputError);
}

TEST_CASE("Gaussian mixture: components with fewer fits than dimensions are widened to the data's spread") {
  // Three fits in 10 dimensions, ten components asked: one fit per component.
  Eigen::MatrixXd X(3, 10);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 10; ++j) X(i, j) = std::sin(1.0 + 3.1 * i + 0.7 * j) * (1.0 + 0.2 * j);
  const Eigen::RowVectorXd mean = X.colwise().mean();
  const Eigen::VectorXd D = ((X.rowwise() - mean).colwise().squaredNorm() / 3.0).transpose();
  GaussianMixtureOptions o;
  o.components = 10;
  const GaussianMixtureFit fit = fit_gaussian_mixture(X, o);
  REQUIRE(fit.mixture.components() == 3);
  REQUIRE(fit.warnings.size() == 1);
  MESSAGE(fit.warnings[0]);
  // About one fit per component: Σ_c ≈ (n_c S_c + (11 − n_c) D) / 11, at least ~ (10/11) D on
  // the diagonal (the prior with ν = d + 1 − n_c pseudo-fits).
  for (const auto& S : fit.mixture.covariances)
    for (int j = 0; j < 10; ++j) CHECK(S(j, j) >= 0.5 * D[j]);
  // Draws spread like the data about the fits, not copies of them.
  auto nearest_fit = [&](const GaussianMixture& g) {
    DeterministicRandom rng(4);
    const Eigen::MatrixXd Y = g.sample(rng, 200);
    double mean_distance = 0;
    for (int i = 0; i < Y.rows(); ++i) mean_distance += (X.rowwise() - Y.row(i)).rowwise().norm().minCoeff();
    return mean_distance / Y.rows();
  };
  const double spread = std::sqrt(D.sum());
  const double widened = nearest_fit(fit.mixture);
  GaussianMixtureOptions narrow = o;
  narrow.widen_small_components = false;
  const GaussianMixtureFit copies = fit_gaussian_mixture(X, narrow);
  CHECK(copies.warnings.empty());
  const double unwidened = nearest_fit(copies.mixture);
  MESSAGE("draws from the nearest fit: " << widened << " widened, " << unwidened << " without; data spread " << spread);
  CHECK(widened > 0.5 * spread);
  CHECK(unwidened < 0.01 * spread);
  // Enough fits per component (n_c >= d + 1): left alone, no warning.
  Eigen::MatrixXd many(200, 2);
  for (int i = 0; i < 200; ++i) many.row(i) << std::sin(0.37 * i), std::cos(1.3 * i) + 0.1 * std::sin(0.11 * i);
  GaussianMixtureOptions two;
  two.components = 2;
  CHECK(fit_gaussian_mixture(many, two).warnings.empty());
}
