#include <cstdio>
#include <baresa/core/error.hpp>
#include <baresa/model/gaussian_mixture.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace baresa {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

// log N(x; μ, Σ) for each row of X, from the Cholesky factor of Σ.
Eigen::VectorXd log_gaussian(const Eigen::MatrixXd& X, const Eigen::VectorXd& mu,
                             const Eigen::LLT<Eigen::MatrixXd>& llt) {
  const Eigen::Index d = mu.size();
  const Eigen::MatrixXd L = llt.matrixL();
  const double log_det = 2.0 * L.diagonal().array().log().sum();
  Eigen::MatrixXd centred = (X.rowwise() - mu.transpose()).transpose();  // d x n
  L.triangularView<Eigen::Lower>().solveInPlace(centred);
  const Eigen::VectorXd maha = centred.colwise().squaredNorm().transpose();
  return (-0.5 * (maha.array() + log_det + d * kLog2Pi)).matrix();
}

Eigen::LLT<Eigen::MatrixXd> factor(const Eigen::MatrixXd& S, const std::string& what) {
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) throw Error("Gaussian mixture: " + what + " is not positive definite");
  return llt;
}

}  // namespace

Eigen::VectorXd GaussianMixture::log_density(const Eigen::MatrixXd& X) const {
  const int C = components();
  Eigen::MatrixXd lp(X.rows(), C);
  for (int c = 0; c < C; ++c)
    lp.col(c) = log_gaussian(X, means[c], factor(covariances[c], "a covariance")).array() +
                std::log(weights[c]);
  Eigen::VectorXd out(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const double m = lp.row(i).maxCoeff();
    out[i] = m + std::log((lp.row(i).array() - m).exp().sum());
  }
  return out;
}

Eigen::VectorXd GaussianMixture::sample(DeterministicRandom& rng) const {
  const double u = rng.uniform();
  int c = 0;
  double acc = weights[0];
  while (c + 1 < components() && u >= acc) acc += weights[++c];
  Eigen::VectorXd z(dims());
  for (int j = 0; j < dims(); ++j) z[j] = rng.normal();
  const Eigen::MatrixXd L = factor(covariances[c], "a covariance").matrixL();
  return means[c] + L * z;
}

Eigen::MatrixXd GaussianMixture::sample(DeterministicRandom& rng, int count) const {
  Eigen::MatrixXd out(count, dims());
  for (int i = 0; i < count; ++i) out.row(i) = sample(rng).transpose();
  return out;
}

namespace {

// The data's spread the fit falls back on: its mean, mean variance per coordinate and
// per-coordinate variance.
struct DataSpread {
  Eigen::RowVectorXd mean_all;
  double var = 0.0;
  Eigen::VectorXd coordinate_variance;
  double prior_mean_variance = 0.0;
};

// The initial responsibilities: k-means++ centres (drawn from rng), then hard assignment.
Eigen::MatrixXd kmeans_plus_plus_responsibilities(const Eigen::MatrixXd& X, int C, DeterministicRandom& rng) {
  const Eigen::Index n = X.rows();
  std::vector<Eigen::Index> centres = {static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)))};
  Eigen::VectorXd d2 = (X.rowwise() - X.row(centres[0])).rowwise().squaredNorm();
  while (static_cast<int>(centres.size()) < C) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      const double u = rng.uniform() * total;
      double acc = 0;
      for (pick = 0; pick < n - 1; ++pick) {
        acc += d2[pick];
        if (u < acc) break;
      }
    } else {
      pick = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
    }
    centres.push_back(pick);
    d2 = d2.cwiseMin((X.rowwise() - X.row(pick)).rowwise().squaredNorm());
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, C);  // responsibilities
  for (Eigen::Index i = 0; i < n; ++i) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int c = 0; c < C; ++c) {
      const double dist = (X.row(i) - X.row(centres[c])).squaredNorm();
      if (dist < bd) {
        bd = dist;
        best = c;
      }
    }
    R(i, best) = 1.0;
  }
  return R;
}

// M-step: weights, means and covariances from the responsibilities R (a component with fewer
// fits than dimensions widened towards the data's diagonal covariance, marked in `widened`),
// each covariance floored.
void m_step(const Eigen::MatrixXd& X, const Eigen::MatrixXd& R, const DataSpread& spread,
            const GaussianMixtureOptions& o, double floor, GaussianMixture& g, std::vector<char>& widened) {
  const Eigen::Index n = X.rows(), d = X.cols();
  const int C = static_cast<int>(R.cols());
  widened.assign(static_cast<std::size_t>(C), 0);
  for (int c = 0; c < C; ++c) {
    const double nc = R.col(c).sum();
    g.weights[c] = nc / static_cast<double>(n);
    if (nc > 0) {
      g.means[c] = (X.transpose() * R.col(c)) / nc;
      const Eigen::MatrixXd centred = X.rowwise() - g.means[c].transpose();
      g.covariances[c] = (centred.transpose() * R.col(c).asDiagonal() * centred) / nc;
    } else {  // an empty component restarts on the data's spread
      g.means[c] = spread.mean_all.transpose();
      g.covariances[c] = Eigen::MatrixXd::Identity(d, d) * spread.var;
    }
    g.covariances[c] = 0.5 * (g.covariances[c] + g.covariances[c].transpose()).eval();
    const double nu = o.widen_small_components ? static_cast<double>(d + 1) - nc : 0.0;
    if (nu > 0 && nc > 0 && spread.prior_mean_variance > 0) {
      g.covariances[c] =
          (nc * g.covariances[c] + nu * Eigen::MatrixXd(spread.coordinate_variance.asDiagonal())) / (nc + nu);
      widened[static_cast<std::size_t>(c)] = 1;
    }
    g.covariances[c].diagonal().array() += floor;
  }
  g.weights = g.weights.cwiseMax(1e-300);
  g.weights /= g.weights.sum();
}

// E-step: the responsibilities R of the mixture g; returns the mean log-likelihood.
double e_step(const Eigen::MatrixXd& X, const GaussianMixture& g, Eigen::MatrixXd& R) {
  const Eigen::Index n = X.rows();
  const int C = g.components();
  Eigen::MatrixXd lp(n, C);
  for (int c = 0; c < C; ++c)
    lp.col(c) = log_gaussian(X, g.means[c], factor(g.covariances[c], "a covariance")).array() +
                std::log(g.weights[c]);
  double ll = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double m = lp.row(i).maxCoeff();
    const Eigen::ArrayXd e = (lp.row(i).array() - m).exp();
    const double s = e.sum();
    R.row(i) = (e / s).matrix().transpose();
    ll += m + std::log(s);
  }
  return ll / static_cast<double>(n);
}

// The warning for the components widened in the last M-step (none: empty).
std::string widening_warning(const std::vector<char>& widened, const GaussianMixture& g, Eigen::Index n,
                             Eigen::Index d) {
  const int C = g.components();
  int count = 0;
  for (char w : widened) count += w;
  if (count == 0) return {};
  double fewest = static_cast<double>(n);
  for (int c = 0; c < C; ++c)
    if (widened[static_cast<std::size_t>(c)])
      fewest = std::min(fewest, g.weights[c] * static_cast<double>(n));
  char line[256];
  std::snprintf(line, sizeof line,
                "%d of %d components have fewer fits than the %lld dimensions (fewest %.3g of %lld fits): their "
                "covariances were widened towards the data's per-coordinate variance (%d pseudo-fits), so "
                "draws are spread like the data instead of copies of the fits",
                count, C, static_cast<long long>(d), fewest, static_cast<long long>(n), static_cast<int>(d + 1));
  return line;
}

}  // namespace

GaussianMixtureFit fit_gaussian_mixture(const Eigen::MatrixXd& X, const GaussianMixtureOptions& o) {
  const Eigen::Index n = X.rows(), d = X.cols();
  if (n < 1 || d < 1) throw InputError("Gaussian mixture: no samples");
  if (!X.allFinite()) throw InputError("Gaussian mixture: non-finite sample");
  if (o.components < 1) throw InputError("Gaussian mixture: needs at least one component");
  GaussianMixtureFit fit;
  int C = o.components;
  if (C > n) {
    fit.notes.push_back(std::to_string(C) + " components asked, " + std::to_string(n) +
                        " samples: using " + std::to_string(n));
    C = static_cast<int>(n);
  }
  DataSpread spread;
  spread.mean_all = X.colwise().mean();
  spread.var = (X.rowwise() - spread.mean_all).squaredNorm() / (static_cast<double>(n) * d);
  fit.floor = o.covariance_floor * spread.var + 1e-300;
  // The prior of a component with fewer fits than dimensions: the data's per-coordinate
  // variance (its diagonal covariance), with ν = d + 1 − n_c pseudo-samples (see the header).
  spread.coordinate_variance =
      ((X.rowwise() - spread.mean_all).colwise().squaredNorm() / static_cast<double>(n)).transpose();
  spread.prior_mean_variance = spread.coordinate_variance.mean();
  std::vector<char> widened;

  DeterministicRandom rng(o.seed);
  Eigen::MatrixXd R = kmeans_plus_plus_responsibilities(X, C, rng);

  GaussianMixture& g = fit.mixture;
  g.weights.resize(C);
  g.means.assign(C, Eigen::VectorXd::Zero(d));
  g.covariances.assign(C, Eigen::MatrixXd::Identity(d, d));
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= o.max_iterations; ++it) {
    m_step(X, R, spread, o, fit.floor, g, widened);
    const double ll = e_step(X, g, R);
    fit.iterations = it;
    fit.log_likelihood = ll;
    if (std::abs(ll - previous) <= o.tolerance * std::abs(ll) + 1e-12) {
      fit.converged = true;
      break;
    }
    previous = ll;
  }
  const std::string warning = widening_warning(widened, g, n, d);
  if (!warning.empty()) fit.warnings.push_back(warning);
  return fit;
}

}  // namespace baresa
