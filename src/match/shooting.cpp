// Discrete geodesic shooting (see shooting.hpp for the equations and the two Jacobian modes).
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/path_resample.hpp>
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
    return c_ + 2.0 * param_.pullback(vertex_gradient(param_.decode(y)));
  }
  // D₁L(q_k, q_y), the vertex gradient Φ pulls back.
  Vertices vertex_gradient(const Vertices& q_y) {
    std::vector<Vertices> g;
    metric_.path_energy({q_k_, q_y}, &g);  // g[0] = D₁L(q_k, q(y))
    ++evaluations;
    return std::move(g[0]);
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

const char* to_string(ShootingError::Kind kind) {
  switch (kind) {
    case ShootingError::Kind::TooFarApart: return "too far apart";
    case ShootingError::Kind::Degenerate: return "degenerate mesh";
    case ShootingError::Kind::Numerical: break;
  }
  return "numerical failure";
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

void check_shooting_options(const ShootingOptions& options, int K) {
  check_integer_range("shoot", "K", K, 1, 10000);
  check_positive("shoot", "tolerance", options.tolerance);
  check_integer_range("shoot", "max_iterations", options.max_iterations, 1, 100000);
  check_integer_range("shoot", "substeps", options.substeps, 0, 4096);
  check_integer_at_least("shoot", "max_substeps", options.max_substeps, 1);
}

namespace {

// A fine step that failed; the driver refines or reports it.
struct StepFailure {
  std::string why;
  double residual = 0.0;
  double relative = 0.0;  // residual / momentum
  bool finite = true;     // false: the residual (the metric at a decoded mesh) was not finite
};

class Shooter {
 public:
  Shooter(std::shared_ptr<const H2Metric> metric, std::shared_ptr<const Parametrization> param,
          const ShootingOptions& options, int K)
      : metric_(std::move(metric)), param_(std::move(param)), P_(*param_), o_(options), K_(K) {
    n_ = P_.code_size();
    dense_ = o_.jacobian == ShootingJacobian::Dense ||
             (o_.jacobian == ShootingJacobian::Automatic && n_ <= o_.dense_limit);
    is_vertex_ = dynamic_cast<const VertexParametrization*>(&P_) != nullptr;
    affine_ = dynamic_cast<const AffineParametrization*>(&P_);
    metric_inverse_ = o_.metric_inverse;
  }
  bool dense() const { return dense_; }

  // Solves Φ(y) = 0 from the predictor y (one fine step with its fixed parts in phi); q_cur is
  // the foot point x_k. Throws StepFailure.
  Eigen::VectorXd solve(StepResidual& phi, const Vertices& q_cur, Eigen::VectorXd y,
                        ShootingStep& st, int fine_index) {
    NewtonState s;
    s.scale = phi.momentum().norm();
    const Eigen::RowVector3d lo = q_cur.colwise().minCoeff(), hi = q_cur.colwise().maxCoeff();
    s.target_move = o_.fd_step * std::max((hi - lo).norm(), 1e-12);
    const double goal = o_.tolerance * s.scale;
    s.y = std::move(y);
    s.r = phi(s.y);
    st.initial_residual = s.r.norm();
    st.scale = s.scale;
    s.best = s.r.norm();
    if (!dense_ && !o_.metric_inverse && is_vertex_ && fine_index % std::max(1, o_.preconditioner_every) == 0)
      metric_inverse_ = h2_vertex_preconditioner(Mesh{q_cur, metric_->faces()}, metric_->parameters());

    while (!(s.r.norm() <= goal)) {
      if (!std::isfinite(s.r.norm())) fail(s, st, "non-finite residual", false);
      if (at_round_off(s)) {
        ++st.round_off;
        break;
      }
      if (s.iterations >= o_.max_iterations) {
        // Within 100x of the goal Newton has reached the round-off of the gradients (seen at
        // ~2e-9 of the momentum on 13380-vertex meshes): accept, the residual is reported.
        if (s.r.norm() <= 100.0 * goal) break;
        // Below round_off_tolerance the step is solved to the round-off floor whether Newton
        // stalled there or still contracts slowly: the floor grows with the sub-step count
        // (smaller Δ), and a 15 fps walk refined to 256 sub-steps stopped at the limit at
        // 5.3e-8 of the momentum, far from the ~1e-2 of a step without a root.
        if (s.r.norm() <= o_.round_off_tolerance * s.scale) {
          ++st.round_off;
          break;
        }
        fail(s, st, "iteration limit");
      }
      Eigen::VectorXd d = newton_direction(phi, s, st);
      if (!d.allFinite()) {
        if (dense_ && !s.fresh) {  // a stale or updated Jacobian: recompute before giving up
          have_J_ = false;
          continue;
        }
        fail(s, st, "singular Jacobian");
      }
      Eigen::VectorXd y_try = s.y + d;
      Eigen::VectorXd r_try = phi(y_try);
      ++s.iterations;
      backtrack(phi, s, d, y_try, r_try);
      take_step(s, st, d, y_try, r_try);
    }
    st.iterations += s.iterations;
    st.residual = s.r.norm();
    st.relative_residual = std::max(st.relative_residual, s.r.norm() / std::max(s.scale, 1e-300));
    return s.y;
  }

  // The S-segment discrete geodesic between the ends of `fine` (kept fixed), started from
  // `fine` resampled to S + 1 points.
  PathCodes refine(const PathCodes& fine, int S, ShootingStep& st) {
    PathCodes path = resample_path(fine, S + 1);
    if (S < 2) return path;
    PathProblem problem;
    problem.parametrization = param_;
    problem.energy = path_energy_function(metric_);
    problem.start_fixed = problem.end_fixed = true;
    PathSolverOptions so;
    so.progress = false;
    so.lbfgs.max_iterations = o_.refine_iterations;
    so.lbfgs.relative_gradient_tolerance = o_.refine_tolerance;
    so.lbfgs.function_tolerance = 0.0;
    so.label = o_.label + " refine";
    // Point preconditioner: G⁻¹ with G ≈ -(J + Jᵀ)/8 (dense) or the H2 preconditioner.
    Eigen::LDLT<Eigen::MatrixXd> gram;
    if (dense_ && !have_J_) {  // a Jacobian at the interval's end, for the preconditioner
      const Vertices qa = P_.decode(fine[fine.size() - 2]), qb = P_.decode(fine.back());
      StepResidual phi(*metric_, P_, qa, qb);
      const Eigen::VectorXd y = 2.0 * fine.back() - fine[fine.size() - 2];
      const Eigen::RowVector3d lo = qb.colwise().minCoeff(), hi = qb.colwise().maxCoeff();
      const Eigen::VectorXd r = phi(y);
      if (r.allFinite()) {
        compute_jacobian(phi, y, o_.fd_step * std::max((hi - lo).norm(), 1e-12));
        ++st.jacobians;
      }
      st.evaluations += phi.evaluations;
    }
    if (dense_ && have_J_) {
      gram.compute(-(J_ + J_.transpose()) / 8.0);
      if (gram.info() == Eigen::Success && (gram.vectorD().array() > 0).all())
        so.point_preconditioner = [&gram](const Eigen::VectorXd& g) -> Eigen::VectorXd { return gram.solve(g); };
    } else if (!dense_) {
      if (o_.metric_inverse) so.point_preconditioner = o_.metric_inverse;
      else if (is_vertex_)
        so.point_preconditioner =
            h2_vertex_preconditioner(Mesh{P_.decode(fine.back()), metric_->faces()}, metric_->parameters());
    }
    // Scale of the interior gradient: (N-1) |Pᵀ D₂L| of one fine segment, the size of the two
    // momenta that cancel at every interior point.
    double momentum = 0.0;
    {
      std::vector<Vertices> g;
      metric_->path_energy({P_.decode(path[S - 1]), P_.decode(path[S])}, &g);
      momentum = S * P_.pullback(g[1]).norm() * std::sqrt(double(S - 1));
      st.evaluations += 1;
    }
    so.lbfgs.gradient_tolerance = 1e-9 * momentum;
    PathSolveReport rep;
    try {
      rep = solve_path(problem, path, so);
    } catch (const InputError& e) {
      throw StepFailure{std::string("refinement: ") + e.what(), 0.0, 0.0, false};
    }
    st.refine_iterations += rep.lbfgs.iterations;
    st.evaluations += rep.lbfgs.evaluations;
    const double g = rep.lbfgs.gradient_norm;
    if (!std::isfinite(g)) throw StepFailure{"refinement: non-finite path energy", g, 0.0, false};
    // Good enough for a start when the interior residual is below 1e-6 of the momenta that
    // cancel there (it sets the starting momentum of what follows; the fine steps themselves
    // are solved to the full tolerance).
    if (momentum > 0 && !(g <= 1e-6 * momentum)) {
      StepFailure f;
      f.why = "refinement to " + std::to_string(S) + " sub-steps stopped (" + rep.lbfgs.stop_reason +
              ") at " + sci(g / momentum) + " of the momentum";
      f.residual = g;
      f.relative = g / momentum;
      throw f;
    }
    return path;
  }

 private:
  // The state of one step's Newton iteration.
  struct NewtonState {
    Eigen::VectorXd y, r;      // the iterate and Φ(y)
    double scale = 0.0;        // |momentum|: the size the residual is measured against
    double target_move = 0.0;  // the finite differences' largest vertex move
    double mu = 0.0;           // damping (0: a Newton step)
    bool fresh = false;        // J was computed at the current y
    int iterations = 0;
    // Round-off floor: Φ is the difference of two momenta of size s computed from vertex
    // positions (|q| ~ 1 m) whose differences Δ are small (a 60 fps frame over 64 sub-steps:
    // ~1e-4 m), so its rounding error relative to s grows like ε |q| / |Δ| times the metric's
    // conditioning. Once Newton no longer contracts (`stalls` steps from a fresh Jacobian
    // without halving the best |Φ|), the residual is that floor: accepted when it is below
    // round_off_tolerance · s. (Refining the step would not help: smaller Δ, higher floor.)
    double best = 0.0;
    int stalls = 0;
  };

  bool at_round_off(const NewtonState& s) const {
    return s.stalls >= 3 && s.r.norm() <= o_.round_off_tolerance * s.scale;
  }

  [[noreturn]] static void fail(const NewtonState& s, ShootingStep& st, const std::string& why, bool finite = true) {
    StepFailure f;
    f.why = why;
    f.residual = s.r.norm();
    f.relative = s.r.norm() / std::max(s.scale, 1e-300);
    f.finite = finite && std::isfinite(s.r.norm());
    st.iterations += s.iterations;
    throw f;
  }

  // The Newton (or damped) direction at s.y: from the dense Jacobian (LU, or Levenberg-Marquardt
  // when damped) or by GMRES on matrix-free central differences of Φ (damping there scales the
  // step instead).
  Eigen::VectorXd newton_direction(StepResidual& phi, NewtonState& s, ShootingStep& st) {
    Eigen::VectorXd d;
    if (dense_) {
      if (!have_J_) {
        compute_jacobian(phi, s.y, s.target_move);
        s.fresh = true;
        ++st.jacobians;
      }
      if (s.mu == 0.0) {
        d = -lu_.solve(s.r);
      } else {
        Eigen::MatrixXd A = J_.transpose() * J_;
        A.diagonal() += s.mu * A.diagonal().cwiseMax(1e-300);
        d = -A.ldlt().solve(J_.transpose() * s.r);
      }
      return d;
    }
    const Vertices qy = P_.decode(s.y);
    // Central difference of Φ along v at y (matrix-free products).
    auto A = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      const double size = vertex_size(P_, qy, s.y, v);
      if (!(size > 0)) return Eigen::VectorXd::Zero(n_);
      const double eps = s.target_move / size;
      return (phi(s.y + eps * v) - phi(s.y - eps * v)) / (2.0 * eps);
    };
    LinearOperator M;
    if (metric_inverse_) M = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
        return -0.25 * metric_inverse_(v);
      };
    double rel = 0;
    const Eigen::VectorXd b = -s.r;
    st.linear_iterations += gmres(A, M, b, d, o_.gmres_tolerance, o_.gmres_restart,
                                  o_.gmres_max_iterations, &rel);
    if (!(rel < 0.5)) fail(s, st, "GMRES reached only " + sci(rel) + " of the right-hand side");
    if (s.mu > 0) d *= 1.0 / (1.0 + s.mu);  // backtracking in place of damping
    return d;
  }

  // Backtracking along a Newton direction from a Jacobian at y: where Φ bends within the
  // step (a metric that changes fast over one fine step) the full step overshoots while a
  // fraction of it still lowers |Φ|. Each trial costs one residual, against 2 code_size
  // for the Jacobian that damping would recompute (measured on a stiff 15 fps walk: the
  // damped iteration alternated between an overshooting and a short step, one Jacobian
  // per iteration, and stopped at the iteration limit at 3e-2 of the momentum).
  void backtrack(StepResidual& phi, const NewtonState& s, Eigen::VectorXd& d, Eigen::VectorXd& y_try,
                 Eigen::VectorXd& r_try) const {
    if (!(o_.line_search && dense_ && s.fresh && s.mu == 0.0 && !(r_try.norm() < s.r.norm()))) return;
    for (double alpha = 0.5; alpha >= 1.0 / 64.0; alpha *= 0.5) {
      const Eigen::VectorXd y_a = s.y + alpha * d;
      const Eigen::VectorXd r_a = phi(y_a);
      if (r_a.norm() < s.r.norm()) {
        d *= alpha;
        y_try = y_a;
        r_try = r_a;
        break;
      }
    }
  }

  // The trial point y_try = y + d with its residual r_try: counted as a stall or not, then
  // accepted when it lowers |Φ| (a Broyden update of the dense Jacobian, less damping), else
  // the Jacobian refreshed or the damping raised.
  void take_step(NewtonState& s, ShootingStep& st, const Eigen::VectorXd& d, const Eigen::VectorXd& y_try,
                 const Eigen::VectorXd& r_try) {
    // A stall counts only for a step from a Jacobian at y (a chord step from an older one
    // may contract slowly for other reasons; it is refreshed instead).
    if (r_try.norm() < 0.5 * s.best) {
      s.best = r_try.norm();
      s.stalls = 0;
    } else if (!dense_ || s.fresh) {
      ++s.stalls;
    }
    if (r_try.norm() < s.r.norm()) {
      const double contraction = r_try.norm() / s.r.norm();
      if (dense_) {
        // Good Broyden: J += (Δr - J d) dᵀ / dᵀd, so J maps the step just taken exactly.
        const double dd = d.squaredNorm();
        if (dd > 0) {
          J_ += ((r_try - s.r) - J_ * d) * (d.transpose() / dd);
          lu_.compute(J_);
        }
        if (contraction > o_.refresh_ratio) have_J_ = false;
      }
      s.y = y_try;
      s.r = r_try;
      s.mu = s.mu > 1e-8 ? s.mu / 10.0 : 0.0;
      s.fresh = false;
    } else if (dense_ && !s.fresh) {
      have_J_ = false;  // a stale Jacobian: recompute at y before damping
    } else {
      s.mu = s.mu > 0 ? 10.0 * s.mu : (dense_ ? 1e-6 : 1.0);
      if (s.mu > 1e12 && !at_round_off(s)) fail(s, st, "no descent direction (damping exhausted)");
    }
  }

  // Central differences J_j = (Φ(y + ε_j e_j) - Φ(y - ε_j e_j)) / 2ε_j with ε_j moving the
  // decoded mesh by target_move at most (forward differences leave an O(ε) error that the
  // small eigenvalues of vertex-space Jacobians, condition ~1e8, do not tolerate). Affine codes: the perturbed mesh is q(y) + ε_j b_j and the gradient
  // differences are pulled back with one product Bᵀ [Δg_1 .. Δg_n].
  void compute_jacobian(StepResidual& phi, const Eigen::VectorXd& y, double target_move) {
    J_.resize(n_, n_);
    const Vertices qy = P_.decode(y);
    if (affine_) {
      const Eigen::MatrixXd& B = affine_->basis();
      const Eigen::Index rows = B.rows();
      Eigen::MatrixXd dG(rows, n_);
      for (Eigen::Index j = 0; j < n_; ++j) {
        const double size = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>(
                                B.col(j).data(), 3, P_.num_vertices()).colwise().norm().maxCoeff();
        if (!(size > 0)) {
          dG.col(j).setZero();
          continue;
        }
        const double eps = target_move / size;
        Vertices qp = qy, qm = qy;
        Eigen::Map<Eigen::VectorXd>(qp.data(), rows) += eps * B.col(j);
        Eigen::Map<Eigen::VectorXd>(qm.data(), rows) -= eps * B.col(j);
        dG.col(j) = (flatten(phi.vertex_gradient(qp)) - flatten(phi.vertex_gradient(qm))) / (2.0 * eps);
      }
      J_.noalias() = 2.0 * B.transpose() * dG;
    } else {
      for (Eigen::Index j = 0; j < n_; ++j) {
        const double size = is_vertex_ ? 1.0 : vertex_size(P_, qy, y, Eigen::VectorXd::Unit(n_, j));
        if (!(size > 0)) {
          J_.col(j).setZero();
          continue;
        }
        const double eps = target_move / size;
        Eigen::VectorXd e = Eigen::VectorXd::Zero(n_);
        e[j] = eps;
        J_.col(j) = (phi(y + e) - phi(y - e)) / (2.0 * eps);
      }
    }
    lu_.compute(J_);
    have_J_ = true;
  }

  std::shared_ptr<const H2Metric> metric_;
  std::shared_ptr<const Parametrization> param_;
  const Parametrization& P_;
  const ShootingOptions& o_;
  int K_;
  Eigen::Index n_ = 0;
  bool dense_ = true, is_vertex_ = false;
  const AffineParametrization* affine_ = nullptr;
  Eigen::MatrixXd J_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  bool have_J_ = false;
  LinearOperator metric_inverse_;
};

std::string step_error_message(const ShootingOptions& o, int step, int K, int S, bool forced,
                               const StepFailure& f, ShootingError::Kind kind) {
  std::ostringstream s;
  s << o.label << ": step " << step << " of " << K;
  const std::string more = o.substeps_option.empty()
                               ? std::string()
                               : o.substeps_option + " " + std::to_string(2 * S);
  if (kind == ShootingError::Kind::Degenerate) {
    s << " reaches a mesh where the metric is not finite (a collapsed face) with " << S
      << " sub-steps (" << f.why << "): the motion leaves what the model represents; ask for fewer steps";
  } else if (kind == ShootingError::Kind::TooFarApart) {
    s << " did not converge with " << S << " sub-steps"
      << (forced ? " (" + (o.substeps_option.empty() ? std::string("forced") : o.substeps_option) + ")"
                 : std::string(" (the automatic limit)"))
      << " (" << f.why << ", |Phi| " << sci(f.relative) << " of the momentum): ";
    if (!o.too_far_hint.empty()) {
      s << o.too_far_hint;
    } else {
      s << "the two frames are too far apart for the model; give closer frames (a higher frame rate)";
      if (!more.empty()) s << " or more sub-steps (" << more << (forced ? ", or leave it out)" : ")");
    }
  } else {
    s << ": numerical failure with " << S << " sub-steps (" << f.why << ", |Phi| " << sci(f.relative)
      << " of the momentum)";
    if (!o.tolerance_option.empty())
      s << "; try a looser " << o.tolerance_option << " (now " << sci(o.tolerance) << ")"
        << (more.empty() ? "" : " or " + more);
    else if (!more.empty())
      s << "; try " << more;
  }
  return s.str();
}

// The inputs shoot_into checks before any work.
void check_shooting_inputs(const std::shared_ptr<const H2Metric>& metric,
                           const std::shared_ptr<const Parametrization>& parametrization,
                           const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                           const ShootingOptions& options) {
  if (!metric) throw InputError("shoot: no H2 metric");
  if (!parametrization) throw InputError("shoot: no parametrization");
  check_shooting_options(options, K);
  if (parametrization->num_vertices() != metric->num_vertices())
    throw InputError("shoot: the parametrization decodes " +
                     std::to_string(parametrization->num_vertices()) +
                     " vertices, the metric's mesh has " + std::to_string(metric->num_vertices()));
  const Eigen::Index n = parametrization->code_size();
  if (x0.size() != n || x1.size() != n)
    throw InputError("shoot: codes of lengths " + std::to_string(x0.size()) + " and " +
                     std::to_string(x1.size()) + ", the parametrization takes " +
                     std::to_string(n));
  if (!x0.allFinite() || !x1.allFinite()) throw InputError("shoot: a start code is not finite");
  if (metric->compute().backend == Backend::OpenCL &&
      metric->compute().precision != Precision::Float64)
    throw InputError("shoot: needs a Float64 H2 metric (the finite-difference Jacobian and the "
                     "residual tolerance need double-precision gradients)");
}

// One shooting run: K frame steps, each of S fine steps (S doubled where a step fails, up to
// S_max), into result.
class ShootingRun {
 public:
  ShootingRun(ShootingResult& result, std::shared_ptr<const H2Metric> metric,
              std::shared_ptr<const Parametrization> parametrization, int K, const ShootingOptions& options)
      : result_(result), metric_(metric), P_(*parametrization), shooter_(metric, parametrization, options, K),
        o_(options), K_(K), forced_(options.substeps > 0), S_(forced_ ? options.substeps : 1),
        S_max_(forced_ ? options.substeps : std::max(1, options.max_substeps)) {}

  void run(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, const Eigen::VectorXd* velocity) {
    result_ = ShootingResult{};
    result_.jacobian = shooter_.dense() ? "dense finite differences" : "matrix-free Newton-Krylov (GMRES)";
    result_.codes = {x0};
    if (velocity) {
      velocity_start(x0, *velocity);
    } else {
      result_.codes.push_back(x1);
      interval_ = {x0, x1};
      if (S_ > 1) {
        ShootingStep scratch;
        try {
          interval_ = shooter_.refine(interval_, S_, scratch);
        } catch (const StepFailure& f) {
          raise(2, f, S_);
        }
      }
      fine_length_ = length_of(interval_[S_ - 1], interval_[S_]);
    }
    result_.start_substeps = S_;
    for (int k = 1; k < K_; ++k) frame_step(k);
  }

 private:
  void report(const ShootingStep& st) const {
    if (!o_.progress) return;
    progress(o_.label + " step " + std::to_string(st.index) + "/" + std::to_string(K_) + ": " +
             std::to_string(st.substeps) + " sub-step" + (st.substeps > 1 ? "s" : "") +
             (st.refinements ? " (refined " + std::to_string(st.refinements) + "x)" : "") + ", |Phi| " +
             sci(st.relative_residual) + " of the momentum, " + std::to_string(st.iterations) + " it, " +
             std::to_string(st.evaluations) + " gradients" +
             (shooter_.dense() ? ", " + std::to_string(st.jacobians) + " Jacobians"
                               : ", " + std::to_string(st.linear_iterations) + " GMRES it") +
             ", " + sci(st.seconds) + " s");
  }

  [[noreturn]] void raise(int step, const StepFailure& f, int S_now) const {
    const ShootingError::Kind kind = !f.finite ? ShootingError::Kind::Degenerate
                                     : (f.why.rfind("iteration limit", 0) == 0 || f.why.rfind("far root", 0) == 0 ||
                                        f.why.rfind("no descent", 0) == 0)
                                         ? ShootingError::Kind::TooFarApart
                                         : ShootingError::Kind::Numerical;
    throw ShootingError(step_error_message(o_, step, K_, S_now, forced_, f, kind), step, f.residual, kind);
  }

  double length_of(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    return std::sqrt(std::max(metric_->path_energy({P_.decode(a), P_.decode(b)}), 0.0));
  }

  // S fine steps from (prev, cur) with prevprev for the predictor (may be empty); returns the
  // fine points after cur (S of them). The first fine step's momentum is c0 when given.
  PathCodes fine_steps(const Eigen::VectorXd* prevprev, Eigen::VectorXd prev, Eigen::VectorXd cur, int count,
                       const Eigen::VectorXd* c0, const Eigen::VectorXd* guess0, double* previous_length,
                       ShootingStep& st) {
    PathCodes out;
    Eigen::VectorXd pp = prevprev ? *prevprev : Eigen::VectorXd();
    bool have_pp = prevprev != nullptr;
    Vertices q_prev = c0 ? Vertices() : P_.decode(prev), q_cur = P_.decode(cur);
    for (int j = 0; j < count; ++j) {
      StepResidual phi = (j == 0 && c0) ? StepResidual(*metric_, P_, q_cur, *c0)
                                        : StepResidual(*metric_, P_, q_prev, static_cast<const Vertices&>(q_cur));
      Eigen::VectorXd y = (j == 0 && guess0) ? *guess0
                          : have_pp ? Eigen::VectorXd(3.0 * cur - 3.0 * prev + pp)
                                    : Eigen::VectorXd(2.0 * cur - prev);
      try {
        y = shooter_.solve(phi, q_cur, y, st, fine_index_);
      } catch (StepFailure&) {
        st.evaluations += phi.evaluations;
        throw;
      }
      st.evaluations += phi.evaluations;
      ++fine_index_;
      Vertices q_next = P_.decode(y);
      const double length = std::sqrt(std::max(metric_->path_energy({q_cur, q_next}), 0.0));
      if (!forced_ && previous_length && *previous_length > 0 &&
          std::abs(length - *previous_length) > o_.speed_change * *previous_length) {
        StepFailure f;
        f.why = "far root: fine step length " + sci(length) + " after " + sci(*previous_length);
        f.residual = st.residual;
        f.relative = st.relative_residual;
        throw f;
      }
      if (previous_length) *previous_length = length;
      pp = prev;
      have_pp = !(j == 0 && c0);  // after a velocity start prev == cur == x_0: no third point yet
      prev = cur;
      cur = y;
      q_prev = std::move(q_cur);
      q_cur = std::move(q_next);
      out.push_back(y);
    }
    return out;
  }

  // Step 1: x_1 from x_0 and the velocity. c₀ = 4 Pᵀ G_{q_0}(h, ·), h = decode(x_0 + v/(K S))
  // - q_0, the discrete momentum 2 G h of the continuous one.
  void velocity_start(const Eigen::VectorXd& x0, const Eigen::VectorXd& velocity) {
    for (;;) {
      const auto t_step = Clock::now();
      ShootingStep st;
      st.index = 1;
      st.substeps = S_;
      try {
        const Vertices q0 = P_.decode(x0);
        const Eigen::VectorXd c0 =
            4.0 * P_.pullback(metric_->flat(q0, P_.decode(x0 + velocity / (K_ * S_)) - q0));
        const Eigen::VectorXd guess = x0 + velocity / (K_ * S_);
        double len = 0.0;
        PathCodes f = fine_steps(nullptr, x0, x0, S_, &c0, &guess, S_ > 1 ? &len : nullptr, st);
        interval_ = {x0};
        interval_.insert(interval_.end(), f.begin(), f.end());
        fine_length_ = length_of(interval_[S_ - 1], interval_[S_]);
      } catch (const StepFailure& f) {
        if (forced_ || 2 * S_ > S_max_) raise(1, f, S_);
        S_ *= 2;
        continue;
      }
      st.step_length = length_of(x0, interval_.back());
      st.seconds = since(t_step);
      report(st);
      result_.steps.push_back(st);
      result_.codes.push_back(interval_.back());
      break;
    }
  }

  // Frame step k + 1: x_{k+1} from the fine path of the last interval, the fine step halved
  // (S doubled) until it converges or S_max is passed.
  void frame_step(int k) {
    const auto t_step = Clock::now();
    ShootingStep st;
    st.index = k + 1;
    for (;;) {
      st.substeps = S_;
      double len = fine_length_;
      try {
        // Third point for the quadratic predictor: the fine point before x_{k-1}'s successor.
        const Eigen::VectorXd* pp = S_ >= 2 ? &interval_[S_ - 2] : (k >= 2 ? &result_.codes[k - 2] : nullptr);
        PathCodes f = fine_steps(pp, interval_[S_ - 1], interval_[S_], S_, nullptr, nullptr, &len, st);
        PathCodes next = {interval_[S_]};
        next.insert(next.end(), f.begin(), f.end());
        interval_ = std::move(next);
        fine_length_ = len;
        break;
      } catch (const StepFailure& f) {
        if (forced_ || 2 * S_ > S_max_) {
          st.seconds = since(t_step);
          raise(k + 1, f, S_);
        }
        halve_last_fine_step(k, st);
      }
    }
    st.step_length = length_of(result_.codes.back(), interval_.back());
    result_.codes.push_back(interval_.back());
    st.seconds = since(t_step);
    report(st);
    result_.steps.push_back(st);
  }

  // Halve the fine step at x_k and try again: the new fine predecessor w of x_k carries
  // half the momentum of the last fine segment (z, x_k), 2 Pᵀ D₂L(w, x_k) = Pᵀ D₂L(z, x_k),
  // i.e. by L(a, b) = L(b, a) the step equation c' + 2 Pᵀ D₁L(x_k, w) = 0 with
  // c' = -Pᵀ D₂L(z, x_k): one Newton solve of a half step, where a boundary value problem
  // over the interval would be far dearer.
  void halve_last_fine_step(int k, ShootingStep& st) {
    const int S = S_;
    try {
      const Vertices qz = P_.decode(interval_[S - 1]), qk = P_.decode(interval_[S]);
      std::vector<Vertices> g;
      metric_->path_energy({qz, qk}, &g);
      ++st.evaluations;
      StepResidual back(*metric_, P_, qk, Eigen::VectorXd(-P_.pullback(g[1])));
      ShootingStep scratch;
      Eigen::VectorXd w = 0.5 * (interval_[S - 1] + interval_[S]);
      try {
        w = shooter_.solve(back, qk, w, scratch, fine_index_);
      } catch (const StepFailure& h) {
        // The half step's own Newton solve failed: keep the midpoint of the segment (a
        // first-order start for the finer path) rather than give up.
        if (!h.finite) throw;
      }
      st.iterations += scratch.iterations;
      st.jacobians += scratch.jacobians;
      st.evaluations += back.evaluations;
      PathCodes finer = resample_path(interval_, 2 * S + 1);
      finer[2 * S - 1] = w;
      interval_ = std::move(finer);
    } catch (const StepFailure& g) {
      raise(k + 1, g, 2 * S);
    }
    S_ *= 2;
    ++st.refinements;
    fine_length_ = length_of(interval_[S_ - 1], interval_[S_]);
  }

  ShootingResult& result_;
  std::shared_ptr<const H2Metric> metric_;
  const Parametrization& P_;
  Shooter shooter_;
  const ShootingOptions& o_;
  int K_;
  bool forced_;
  int S_, S_max_;
  int fine_index_ = 0;
  PathCodes interval_;        // the fine path of the last frame interval: [0] = x_{k-1}, [S] = x_k
  double fine_length_ = 0.0;  // √G of the last fine step
};

// With velocity set, the first fine point is the discrete Legendre transform of the velocity
// (see shoot_velocity) and the path starts from x_0 alone.
void shoot_into(ShootingResult& result, std::shared_ptr<const H2Metric> metric,
                std::shared_ptr<const Parametrization> parametrization,
                const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                const ShootingOptions& options, const Eigen::VectorXd* velocity) {
  const auto t_all = Clock::now();
  check_shooting_inputs(metric, parametrization, x0, x1, K, options);
  ShootingRun(result, metric, parametrization, K, options).run(x0, x1, velocity);
  result.seconds = since(t_all);
}

// The path, or with keep_partial the path up to the step that failed (ShootingFailure).
ShootingResult shoot_impl(std::shared_ptr<const H2Metric> metric,
                          std::shared_ptr<const Parametrization> parametrization,
                          const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                          const ShootingOptions& options, const Eigen::VectorXd* velocity) {
  const auto t_all = Clock::now();
  ShootingResult result;
  try {
    shoot_into(result, std::move(metric), std::move(parametrization), x0, x1, K, options, velocity);
  } catch (const ShootingError& e) {
    if (!options.keep_partial || result.codes.empty()) throw;
    ShootingFailure f;
    f.step = e.step();
    f.kind = to_string(e.kind());
    f.input_fault = e.input_fault();
    f.message = e.what();
    f.residual = e.residual();
    result.failure = f;
    // x_1 is given, not computed: a path that fails at its first step still holds x_0, x_1.
    result.seconds = since(t_all);
  }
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
  check_shooting_options(options, K);
  if (velocity.size() != x0.size())
    throw InputError("shoot: velocity of length " + std::to_string(velocity.size()) +
                     ", code of length " + std::to_string(x0.size()));
  return shoot_impl(std::move(metric), std::move(parametrization), x0, x0 + velocity / K, K,
                    options, &velocity);
}

}  // namespace baresa
