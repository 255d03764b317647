#pragma once
// Discrete geodesic shooting (initial value problem, docs/theory.md §5.5): given the
// codes x_0 and x_1 of a Parametrization (vertex positions or latent codes), compute
// x_2 .. x_K. With L(a, b) = G_{(a+b)/2}(b - a, b - a) the one-segment midpoint energy of
// docs/theory.md §3, the three-point energy is E(x_{k-1}, x_k, x_{k+1}) = 2 [L(q_{k-1}, q_k) +
// L(q_k, q_{k+1})] and step k solves the discrete geodesic equation
//
//   Φ_k(y) = ∂E/∂x_k = 2 Pᵀ [ D₂L(q_{k-1}, q_k) + D₁L(q_k, decode(y)) ] = 0     for y = x_{k+1}
//
// (Pᵀ the Parametrization's pullback; D₁, D₂ the gradients in the first and second argument,
// both from H2Metric::path_energy). Because the boundary value problem of docs/theory.md §3 uses the
// same rule, ∂E_N/∂x_k = (N-1)/2 Φ_k for the whole path: a shot path is a critical point of the
// BVP with both ends fixed.
//
// Each step is a Newton iteration from y = 2 x_k - x_{k-1}, damped Levenberg–Marquardt style
// when a full step does not reduce |Φ|. The Jacobian J = ∂Φ/∂y (2 Pᵀ times the mixed second
// derivative of L, about -4 Pᵀ G P) is never formed analytically:
//   * Dense: J by central finite differences of Φ along every code direction (2 code_size
//     evaluations of one segment gradient), LU-solved. For latent codes (tens to ~170
//     unknowns). A Jacobian is kept from step to step and refreshed only when an iteration
//     contracts |Φ| by less than `refresh_ratio` (a chord Newton method).
//   * MatrixFree: Newton–Krylov, J·v by central differences of Φ (two evaluations per
//     product) inside restarted GMRES (J is not symmetric: the midpoint makes the mixed
//     derivative's m–Δ block antisymmetric), right-preconditioned by -¼ P⁻¹ with P the H2
//     preconditioner matrix at x_k (path_preconditioner.hpp; vertex codes only).
// The step converges when |Φ| <= tolerance * s_k, s_k = |2 Pᵀ D₂L(q_{k-1}, q_k)| the incoming
// discrete momentum (the scale of the two terms that cancel). A step that does not converge
// throws ShootingError naming the step. Use a Float64 metric: the finite differences and the
// tolerance need double-precision gradients.
#include <Eigen/Core>
#include <baresa/core/error.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_solver.hpp>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

enum class ShootingJacobian {
  Automatic,   // Dense up to `dense_limit` unknowns, MatrixFree above
  Dense,       // finite-difference columns, LU
  MatrixFree,  // Newton–Krylov (GMRES on finite-difference products)
};

struct ShootingOptions {
  double tolerance = 1e-10;   // relative: |Φ| <= tolerance * s_k
  int max_iterations = 25;    // Newton iterations per step
  ShootingJacobian jacobian = ShootingJacobian::Automatic;
  int dense_limit = 400;
  // Finite-difference step: the largest vertex displacement of the perturbation is
  // fd_step times the bounding-box diagonal of q_k.
  double fd_step = 1e-5;
  double refresh_ratio = 0.05;  // dense: recompute J when |Φ_new| > refresh_ratio |Φ_old|
  // GMRES (MatrixFree): relative residual of the inner solve, restart length, total cap.
  double gmres_tolerance = 1e-4;
  int gmres_restart = 60;
  int gmres_max_iterations = 600;
  // MatrixFree preconditioner: approximate inverse of the metric's matrix G at a point (a
  // LinearOperator on codes). Empty with vertex codes: h2_vertex_preconditioner at q_k,
  // rebuilt every `preconditioner_every` steps. Empty with other codes: none.
  LinearOperator metric_inverse;
  int preconditioner_every = 1;
  bool progress = true;
  std::string label = "shoot";
};

// One solved step: x_{k+1} from x_{k-1}, x_k.
struct ShootingStep {
  int index = 0;              // k + 1, the point computed (2 .. K; 1 for the velocity start)
  int iterations = 0;         // Newton iterations
  int evaluations = 0;        // segment gradient evaluations (residuals and differences)
  int jacobians = 0;          // dense Jacobians computed in this step
  int linear_iterations = 0;  // GMRES iterations (MatrixFree)
  double initial_residual = 0.0;  // |Φ| at the initial guess 2 x_k - x_{k-1}
  double residual = 0.0;          // |Φ| at the returned x_{k+1}
  double scale = 0.0;             // s_k
  double step_length = 0.0;       // √G_{m_k}(Δ_k, Δ_k) of the segment (x_k, x_{k+1})
  double seconds = 0.0;
};

struct ShootingResult {
  PathCodes codes;  // x_0 .. x_K (K + 1 codes)
  std::vector<ShootingStep> steps;  // one per computed point x_2 .. x_K (x_1 .. x_K from a velocity)
  std::string jacobian;             // "dense finite differences" or "matrix-free Newton-Krylov (GMRES)"
  double seconds = 0.0;
};

// A step that did not converge.
class ShootingError : public Error {
 public:
  ShootingError(const std::string& message, int step, double residual)
      : Error(message), step_(step), residual_(residual) {}
  int step() const { return step_; }
  double residual() const { return residual_; }

 private:
  int step_;
  double residual_;
};

// x_0 .. x_K from x_0 and x_1 (K >= 1; K = 1 returns {x_0, x_1}).
ShootingResult shoot(std::shared_ptr<const H2Metric> metric,
                     std::shared_ptr<const Parametrization> parametrization,
                     const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K,
                     const ShootingOptions& options = {});

// From x_0 and an initial velocity v on the unit time interval (velocities as in docs/theory.md §5.5,
// (N-1)(α_1 - α_0)), so x_K is the time-1 point. x_1 is not the Euler step x_0 + v/K (that
// makes the whole path only first-order accurate in 1/K) but the discrete Legendre transform
// of the continuous momentum: it solves 2 Pᵀ [D₁L(q_0, decode(x_1)) + 2 G_{q_0}(h, ·)] = 0,
// h = decode(x_0 + v/K) - q_0, with the same Newton solver (reported as step 1, starting
// from x_0 + v/K); the path is then second-order accurate.
ShootingResult shoot_velocity(std::shared_ptr<const H2Metric> metric,
                              std::shared_ptr<const Parametrization> parametrization,
                              const Eigen::VectorXd& x0, const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options = {});

// The linear model x_k = x_0 + k (x_1 - x_0), k = 0 .. K.
PathCodes linear_extrapolation(const Eigen::VectorXd& x0, const Eigen::VectorXd& x1, int K);

// Φ(x_next) = ∂E/∂x of the three-point energy E(x_prev, x, x_next) (the discrete geodesic
// residual; zero on a shot path).
Eigen::VectorXd geodesic_residual(const H2Metric& metric, const Parametrization& parametrization,
                                  const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& x_next);

// √G_{m}(Δ, Δ) of the segment (x_a, x_b), m the midpoint, Δ = q_b - q_a.
double segment_length(const H2Metric& metric, const Parametrization& parametrization,
                      const Eigen::VectorXd& xa, const Eigen::VectorXd& xb);

}  // namespace baresa
