#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace baresa {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Eigen::Map<const Vertices> as_vertices(const double* data, Eigen::Index nV) {
  return Eigen::Map<const Vertices>(data, nV, 3);
}

// Columns per block of the Gram matrix (one block of flats is held at a time).
constexpr Eigen::Index kBlock = 128;

// The largest-magnitude coordinate of every column made positive.
void fix_signs(Eigen::MatrixXd& B) {
  for (Eigen::Index k = 0; k < B.cols(); ++k) {
    Eigen::Index i = 0;
    B.col(k).cwiseAbs().maxCoeff(&i);
    if (B(i, k) < 0) B.col(k) = -B.col(k);
  }
}

}  // namespace

Eigen::MatrixXd flats(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd& vectors) {
  const Eigen::Index nV = metric.num_vertices();
  if (vectors.rows() != 3 * nV)
    throw InputError("tangent vectors of " + std::to_string(vectors.rows()) + " rows, expected 3 x " +
                     std::to_string(nV) + " vertices");
  Eigen::MatrixXd out(vectors.rows(), vectors.cols());
  const long k = static_cast<long>(vectors.cols());
  // The reference backend keeps no state between calls (plain functions of its inputs), so
  // its flats can run on several threads; the OpenCL backend holds device buffers.
  const bool threads = metric.compute().backend == Backend::Reference;
#pragma omp parallel for schedule(dynamic, 4) if (threads)
  for (long j = 0; j < k; ++j) {
    const Vertices h = as_vertices(vectors.col(j).data(), nV);
    const Vertices g = metric.flat(foot, h);
    out.col(j) = Eigen::Map<const Eigen::VectorXd>(g.data(), 3 * nV);
  }
  return out;
}

Eigen::MatrixXd metric_gram(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd& a,
                            const Eigen::MatrixXd& b, const std::string& progress_label) {
  Eigen::MatrixXd G(a.cols(), b.cols());
  const auto t0 = Clock::now();
  auto last = t0;
  for (Eigen::Index j0 = 0; j0 < b.cols(); j0 += kBlock) {
    const Eigen::Index nb = std::min(kBlock, b.cols() - j0);
    const Eigen::MatrixXd f = flats(metric, foot, b.middleCols(j0, nb));
    G.middleCols(j0, nb).noalias() = a.transpose() * f;  // G(b_j, a_i) = G(a_i, b_j)
    if (!progress_label.empty() && seconds_since(last) > 30) {
      last = Clock::now();
      char buf[160];
      std::snprintf(buf, sizeof buf, "Gram matrix: %lld/%lld columns, %.0f s", static_cast<long long>(j0 + nb),
                    static_cast<long long>(b.cols()), seconds_since(t0));
      progress(progress_label + ": " + buf);
    }
  }
  if (&a == &b) G = (0.5 * (G + G.transpose())).eval();
  return G;
}

namespace {

// samples <- samples - P Pᵀ flat(samples), block by block; returns the samples' trace
// Σ_j G(v_j, v_j) before the projection.
double project_out(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd& P,
                   Eigen::MatrixXd& samples) {
  const Eigen::Index K = samples.cols();
  double trace_before = 0;
  for (Eigen::Index j0 = 0; j0 < K; j0 += kBlock) {
    const Eigen::Index nb = std::min(kBlock, K - j0);
    const Eigen::MatrixXd f = flats(metric, foot, samples.middleCols(j0, nb));
    trace_before += (f.array() * samples.middleCols(j0, nb).array()).sum();
    const Eigen::MatrixXd c = P.transpose() * f;  // c_kj = G(p_k, v_j)
    samples.middleCols(j0, nb).noalias() -= P * c;
  }
  return trace_before;
}

// B <- (B - P Pᵀ G B) L⁻ᵀ with L Lᵀ the Gram of the projected B (P null or empty: no
// projection), signs fixed.
void reorthonormalise(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd* P,
                      const std::string& label, Eigen::MatrixXd& B) {
  if (P && P->cols() > 0) {
    const Eigen::MatrixXd f = flats(metric, foot, B);
    B.noalias() -= *P * (P->transpose() * f);
  }
  const Eigen::MatrixXd g = metric_gram(metric, foot, B, B);
  Eigen::LLT<Eigen::MatrixXd> llt(g);
  if (llt.info() != Eigen::Success) throw Error(label + ": basis Gram matrix is not positive definite");
  B = llt.matrixU().solve<Eigen::OnTheRight>(B);  // B U⁻¹ with g = Uᵀ U
  fix_signs(B);
}

}  // namespace

TangentPcaResult tangent_pca(const H2Metric& metric, const Vertices& foot, Eigen::MatrixXd samples,
                             const TangentPcaOptions& options) {
  const auto t0 = Clock::now();
  const Eigen::Index nV = metric.num_vertices();
  const Eigen::Index K = samples.cols();
  if (K == 0) throw InputError(options.label + ": no samples");
  if (options.max_dims < 1) throw InputError(options.label + ": asked for fewer than one basis vector");
  if (samples.rows() != 3 * nV || foot.rows() != nV)
    throw InputError(options.label + ": samples or foot point do not match the metric's " +
                     std::to_string(nV) + " vertices");
  auto say = [&](const std::string& s) {
    if (options.progress) progress(options.label + ": " + s);
  };
  const Eigen::MatrixXd* P = options.orthogonal_to;
  TangentPcaResult r;
  r.samples = static_cast<int>(K);

  // Optional projection onto the G-orthogonal complement of span P: v <- v - P Pᵀ flat(v).
  double trace_before = 0;
  if (P && P->cols() > 0) {
    if (P->rows() != samples.rows()) throw InputError(options.label + ": basis to project out has the wrong size");
    trace_before = project_out(metric, foot, *P, samples);
  }

  // Gram matrix K_ij = G(v_i, v_j), block by block of flats.
  say(std::to_string(K) + " samples of " + std::to_string(nV) + " vertices: Gram matrix");
  Eigen::MatrixXd gram = metric_gram(metric, foot, samples, samples, options.progress ? options.label : "");
  r.total_variance = gram.trace();
  if (P && P->cols() > 0) r.projected_out = trace_before - r.total_variance;
  if (!(r.total_variance > 0) || !std::isfinite(r.total_variance))
    throw InputError(options.label + ": the samples carry no variance (all zero under the metric)");
  {
    char buf[160];
    std::snprintf(buf, sizeof buf, "Gram matrix %lldx%lld in %.1f s; eigen-decomposition",
                  static_cast<long long>(K), static_cast<long long>(K), seconds_since(t0));
    say(buf);
  }

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  if (eig.info() != Eigen::Success) throw Error(options.label + ": eigen-decomposition failed");
  const Eigen::VectorXd& lam = eig.eigenvalues();  // ascending
  const double lam_max = lam(K - 1);
  int rank = 0;
  for (Eigen::Index i = K - 1; i >= 0 && lam(i) > options.rank_tolerance * lam_max; --i) ++rank;
  r.rank = rank;
  const int k = std::min(options.max_dims, rank);
  Eigen::MatrixXd coeffs(K, k);
  for (int c = 0; c < k; ++c) {
    const double l = lam(K - 1 - c);
    coeffs.col(c) = eig.eigenvectors().col(K - 1 - c) / std::sqrt(l);
    r.eigenvalues.push_back(l);
    r.explained_variance.push_back(l / r.total_variance);
  }
  gram.resize(0, 0);
  Eigen::MatrixXd B = samples * coeffs;
  samples.resize(0, 0);

  // Re-orthonormalise against the metric itself (and to P): B <- (B - P Pᵀ G B) L⁻ᵀ with
  // L Lᵀ the Gram of the projected B. Close to the identity already, so the order is kept.
  reorthonormalise(metric, foot, P, options.label, B);
  r.basis = std::move(B);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%d directions kept (rank %d, asked %d), explained %.6f, %.1f s", k, rank,
                options.max_dims,
                [&] {
                  double s = 0;
                  for (double v : r.explained_variance) s += v;
                  return s;
                }(),
                seconds_since(t0));
  say(buf);
  return r;
}

}  // namespace baresa
