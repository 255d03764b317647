// Discrete geodesic shooting (see shooting.hpp for the equations and the two Jacobian modes).
#include <baresa/core/progress.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/shooting.hpp>
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace baresa {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}

// Largest vertex displacement of the code direction v at y: max_i |decode(y + v)_i - decode(y)_i|
// (exact for the affine and vertex parametrizations, whose decode is affine in the code).
double vertex_size(const Parametrization& param, const Vertices& qy, const Eigen::VectorXd& y,
                   const Eigen::VectorXd& v) {
  return (param.decode(y + v) - qy).rowwise().norm().maxCoeff();
}

// The residual Φ(y) of one step with its fixed parts: Φ(y) = c + 2 Pᵀ D₁L(q_k, decode(y)).
class StepResidual {
 public:
  StepResidual(const H2Metric& metric, const Parametrization& param, const Vertices& q_prev,
               const Vertices& q_k)
      : metric_(metric), param_(param), q_k_(q_k) {
    std::vector<Vertices> g;
    metric_.path_energy({q_prev, q_k}, &g);  // N = 2: factor 1, g[1] = D₂L(q_prev, q_k)
    c_ = 2.0 * param_.pullback(g[1]);
    ++evaluations;
  }
  // Φ(y) = c + 2 Pᵀ D₁L(q_k, decode(y)) with a given c (the velocity start).
  StepResidual(const H2Metric& metric, const Parametrization& param, const Vertices& q_k,
               Eigen::VectorXd c)
      : metric_(metric), param_(param), q_k_(q_k), c_(std::move(c)) {}
  const Eigen::VectorXd& momentum() const { return c_; }
  Eigen::VectorXd operator()(const Eigen::VectorXd& y) {
    std::vector<Vertices> g;
    metric_.path_energy({q_k_, param_.decode(y)}, &g);  // g[0] = D₁L(q_k, q(y))
    ++evaluations;
    return c_ + 2.0 * param_.pullback(g[0]);
  }
  int evaluations = 0;

 private:
  const H2Metric& metric_;
  const Parametrization& param_;
  const Vertices& q_k_;
  Eigen::VectorXd c_;
};

// Restarted GMRES with right preconditioning: solves A x = b to |b - A x| <= tol |b|.
// Returns the number of inner iterations (matrix products) used.
int gmres(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& A, const LinearOperator& M,
          const Eigen::VectorXd& b, Eigen::VectorXd& x, double tol, int restart, int max_iterations,
          double* relative_residual) {
  const Eigen::Index n = b.size();
  x = Eigen::VectorXd::Zero(n);
  const double bnorm = b.norm();
  if (bnorm == 0.0) {
    if (relative_residual) *relative_residual = 0.0;
    return 0;
  }
  Eigen::VectorXd r = b;
  double rnorm = bnorm;
  int total = 0;
  const int m = std::max(1, restart);
  while (total < max_iterations && rnorm > tol * bnorm) {
    Eigen::MatrixXd V(n, m + 1), Z(n, m);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
    Eigen::VectorXd cs = Eigen::VectorXd::Zero(m), sn = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(m + 1);
    V.col(0) = r / rnorm;
    g[0] = rnorm;
    int j = 0;
    for (; j < m && total < max_iterations; ++j) {
      Z.col(j) = M ? M(V.col(j)) : Eigen::VectorXd(V.col(j));
      Eigen::VectorXd w = A(Z.col(j));
      ++total;
      for (int i = 0; i <= j; ++i) {  // modified Gram–Schmidt
        H(i, j) = V.col(i).dot(w);
        w -= H(i, j) * V.col(i);
      }
      H(j + 1, j) = w.norm();
      if (H(j + 1, j) > 0) V.col(j + 1) = w / H(j + 1, j);
      for (int i = 0; i < j; ++i) {  // previous Givens rotations on column j
        const double t = cs[i] * H(i, j) + sn[i] * H(i + 1, j);
        H(i + 1, j) = -sn[i] * H(i, j) + cs[i] * H(i + 1, j);
        H(i, j) = t;
      }
      const double den = std::hypot(H(j, j), H(j + 1, j));
      cs[j] = den > 0 ? H(j, j) / den : 1.0;
      sn[j] = den > 0 ? H(j + 1, j) / den : 0.0;
      H(j, j) = den;
      H(j + 1, j) = 0.0;
      g[j + 1] = -sn[j] * g[j];
      g[j] = cs[j] * g[j];
      if (std::abs(g[j + 1]) <= tol * bnorm || den == 0.0) {
        ++j;
        break;
      }
    }
    // Least-squares coefficients from the triangular system, x += Z y.
    const Eigen::VectorXd yk =
        H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    x += Z.leftCols(j) * yk;
    r = b - A(x);
    ++total;
    rnorm = r.norm();
    if (!std::isfinite(rnorm)) break;
  }
  if (relative_residual) *relative_residual = rnorm / bnorm;
  return total;
}

}  // namespace

Eigen::VectorXd geodesic_residual(const H2Metric& metric, const Parametrization& parametrization,
                                  const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& x_next) {
  std::vector<Vertices> g;
  metric.path_energy({parametrization.decode(x_prev), parametrization.decode(x),
                      parametrization.decode(x_next)},
                     &g);
  return parametrization.pullback(g[1]);
}

double segment_length(const H2Metric& metric, const Parametrization& parametrization,
                      const Eigen::VectorXd& xa, const Eigen::VectorXd& xb) {
  const double e = metric.path_energy({parametrization.decode(xa), parametrization.decode(xb)});
  return std::sqrt(std::max(e, 0.0));
}

PathCodes linear_extrapolation(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K) {
  if (K < 1) throw InputError("extrapolation needs at least one step, got " + std::to_string(K));
  if (x0.size() != x1.size())
    throw InputError("extrapolation: codes of lengths " + std::to_string(x0.size()) + " and " +
                     std::to_string(x1.size()));
  PathCodes out;
  for (int k = 0; k <= K; ++k) out.push_back(x0 + k * (x1 - x0));
  return out;
}

namespace {

// With velocity_momentum set, x_1 is first solved from the discrete Legendre transform
// c₀ + 2 Pᵀ D₁L(q_0, decode(x_1)) = 0, starting from the given x1.
ShootingResult shoot_impl(std::shared_ptr<const H2Metric> metric,
                          std::shared_ptr<const Parametrization> parametrization,
                          const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                          const ShootingOptions& options, const Eigen::VectorXd* velocity) {
  const auto t_all = Clock::now();
  if (!metric) throw InputError("shoot: no H2 metric");
  if (!parametrization) throw InputError("shoot: no parametrization");
  if (K < 1) throw InputError("shoot: needs at least one step, got " + std::to_string(K));
  if (parametrization->num_vertices() != metric->num_vertices())
    throw InputError("shoot: the parametrization decodes " +
                     std::to_string(parametrization->num_vertices()) +
                     " vertices, the metric's mesh has " + std::to_string(metric->num_vertices()));
  const Eigen::Index n = parametrization->code_size();
  if (x0.size() != n || x1.size() != n)
    throw InputError("shoot: codes of lengths " + std::to_string(x0.size()) + " and " +
                     std::to_string(x1.size()) + ", the parametrization takes " +
                     std::to_string(n));
  if (metric->compute().backend == Backend::OpenCL &&
      metric->compute().precision != Precision::Float64)
    throw InputError("shoot: needs a Float64 H2 metric (the finite-difference Jacobian and the "
                     "residual tolerance need double-precision gradients)");
  const bool dense = options.jacobian == ShootingJacobian::Dense ||
                     (options.jacobian == ShootingJacobian::Automatic && n <= options.dense_limit);
  const bool is_vertex = dynamic_cast<const VertexParametrization*>(parametrization.get()) != nullptr;
  const auto* affine = dynamic_cast<const AffineParametrization*>(parametrization.get());

  ShootingResult result;
  result.jacobian = dense ? "dense finite differences" : "matrix-free Newton-Krylov (GMRES)";
  result.codes = {x0, x1};
  const Parametrization& P = *parametrization;

  Eigen::MatrixXd J;  // dense mode: kept between steps
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  bool have_J = false;
  LinearOperator metric_inverse = options.metric_inverse;

  std::vector<Vertices> q = {P.decode(x0), P.decode(x1)};
  for (int k = velocity ? 0 : 1; k < K; ++k) {
    const auto t_step = Clock::now();
    ShootingStep st;
    st.index = k + 1;
    const Eigen::VectorXd& xk = result.codes[k];
    // Velocity start: c₀ = 4 Pᵀ G_{q_0}(h, ·), h = decode(x_0 + v/K) - q_0, the discrete
    // momentum 2 G h of the continuous one (docs/theory.md §5.5: velocities live on [0, 1]).
    StepResidual phi =
        k == 0 ? StepResidual(*metric, P, q[0],
                              Eigen::VectorXd(4.0 * P.pullback(metric->flat(
                                                        q[0], P.decode(x0 + *velocity / K) - q[0]))))
               : StepResidual(*metric, P, q[k - 1], static_cast<const Vertices&>(q[k]));
    st.scale = phi.momentum().norm();
    const Eigen::RowVector3d lo = q[k].colwise().minCoeff(), hi = q[k].colwise().maxCoeff();
    const double diag = std::max((hi - lo).norm(), 1e-12);
    const double target_move = options.fd_step * diag;

    Eigen::VectorXd y = k == 0 ? Eigen::VectorXd(x1) : Eigen::VectorXd(2.0 * xk - result.codes[k - 1]);
    Eigen::VectorXd r = phi(y);
    st.initial_residual = r.norm();
    const double goal = options.tolerance * st.scale;
    double mu = 0.0;
    bool fresh = false;  // J was computed at the current y

    auto fail = [&](const std::string& why) {
      std::ostringstream s;
      s << options.label << ": step " << st.index << " of " << K << " did not converge (" << why
        << "): |Phi| " << sci(r.norm()) << " after " << st.iterations << " iterations, goal "
        << sci(goal) << " (" << sci(options.tolerance) << " of the momentum " << sci(st.scale)
        << ")";
      throw ShootingError(s.str(), st.index, r.norm());
    };

    if (!dense && !options.metric_inverse && is_vertex &&
        (k - 1) % std::max(1, options.preconditioner_every) == 0)
      metric_inverse = h2_vertex_preconditioner(Mesh{q[k], metric->faces()}, metric->parameters());

    // Central difference of Φ along v at y.
    auto jacobian_times = [&](const Eigen::VectorXd& at, const Vertices& q_at,
                              const Eigen::VectorXd& v) -> Eigen::VectorXd {
      const double size = vertex_size(P, q_at, at, v);
      if (!(size > 0)) return Eigen::VectorXd::Zero(n);
      const double eps = target_move / size;
      return (phi(at + eps * v) - phi(at - eps * v)) / (2.0 * eps);
    };

    while (!(r.norm() <= goal)) {
      if (!std::isfinite(r.norm())) fail("non-finite residual");
      if (st.iterations >= options.max_iterations) fail("iteration limit");
      Eigen::VectorXd d;
      if (dense) {
        if (!have_J) {
          J.resize(n, n);
          const Vertices qy = P.decode(y);
          for (Eigen::Index j = 0; j < n; ++j) {
            double size;
            if (affine)
              size = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(
                         affine->basis().col(j).data(), 3, P.num_vertices())
                         .colwise().norm().maxCoeff();
            else if (is_vertex) size = 1.0;
            else size = vertex_size(P, qy, y, Eigen::VectorXd::Unit(n, j));
            Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
            if (!(size > 0)) {
              J.col(j).setZero();
              continue;
            }
            const double eps = target_move / size;
            e[j] = eps;
            J.col(j) = (phi(y + e) - phi(y - e)) / (2.0 * eps);
          }
          lu.compute(J);
          have_J = true;
          fresh = true;
          ++st.jacobians;
        }
        if (mu == 0.0) {
          d = -lu.solve(r);
        } else {
          Eigen::MatrixXd A = J.transpose() * J;
          A.diagonal() += mu * A.diagonal().cwiseMax(1e-300);
          d = -A.ldlt().solve(J.transpose() * r);
        }
      } else {
        const Vertices qy = P.decode(y);
        auto A = [&](const Eigen::VectorXd& v) { return jacobian_times(y, qy, v); };
        LinearOperator M;
        if (metric_inverse) M = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
            return -0.25 * metric_inverse(v);
          };
        double rel = 0;
        const Eigen::VectorXd b = -r;
        st.linear_iterations += gmres(A, M, b, d, options.gmres_tolerance, options.gmres_restart,
                                      options.gmres_max_iterations, &rel);
        if (!(rel < 0.5)) fail("GMRES reached only " + sci(rel) + " of the right-hand side");
        if (mu > 0) d *= 1.0 / (1.0 + mu);  // backtracking in place of damping
      }
      if (!d.allFinite()) fail("singular Jacobian");
      const Eigen::VectorXd y_try = y + d;
      const Eigen::VectorXd r_try = phi(y_try);
      ++st.iterations;
      if (r_try.norm() < r.norm()) {
        const double contraction = r_try.norm() / r.norm();
        y = y_try;
        r = r_try;
        mu = mu > 1e-8 ? mu / 10.0 : 0.0;
        if (dense && contraction > options.refresh_ratio) have_J = false;
        fresh = false;
      } else if (dense && !fresh) {
        have_J = false;  // a stale Jacobian: recompute at y before damping
      } else {
        mu = mu > 0 ? 10.0 * mu : (dense ? 1e-6 : 1.0);
      }
    }
    st.residual = r.norm();
    if (k == 0) {
      result.codes[1] = y;
      q[1] = P.decode(y);
    } else {
      result.codes.push_back(y);
      q.push_back(P.decode(y));
    }
    st.step_length = std::sqrt(std::max(metric->path_energy({q[k], q[k + 1]}), 0.0));
    st.evaluations = phi.evaluations;
    st.seconds = since(t_step);
    if (options.progress)
      progress(options.label + " step " + std::to_string(st.index) + "/" + std::to_string(K) +
               ": |Phi| " + sci(st.residual) + " (" + sci(st.residual / std::max(st.scale, 1e-300)) +
               " of the momentum), " + std::to_string(st.iterations) + " it, " +
               std::to_string(st.evaluations) + " gradients" +
               (dense ? ", " + std::to_string(st.jacobians) + " Jacobians"
                      : ", " + std::to_string(st.linear_iterations) + " GMRES it") +
               ", " + sci(st.seconds) + " s");
    result.steps.push_back(st);
  }
  result.seconds = since(t_all);
  return result;
}

}  // namespace

ShootingResult shoot(std::shared_ptr<const H2Metric> metric,
                     std::shared_ptr<const Parametrization> parametrization,
                     const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                     const ShootingOptions& options) {
  return shoot_impl(std::move(metric), std::move(parametrization), x0, x1, K, options, nullptr);
}

ShootingResult shoot_velocity(std::shared_ptr<const H2Metric> metric,
                              std::shared_ptr<const Parametrization> parametrization,
                              const Eigen::VectorXd& x0, const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options) {
  if (K < 1) throw InputError("shoot: needs at least one step, got " + std::to_string(K));
  if (velocity.size() != x0.size())
    throw InputError("shoot: velocity of length " + std::to_string(velocity.size()) +
                     ", code of length " + std::to_string(x0.size()));
  return shoot_impl(std::move(metric), std::move(parametrization), x0, x0 + velocity / K, K,
                    options, &velocity);
}

}  // namespace baresa
