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
// Sub-steps. Each requested step (frame k to k+1) is split into S sub-steps: the discrete
// geodesic is taken with time step 1/S of a frame, so x_{k+1} is the point S fine steps after
// x_k. The fine path of the first frame interval (x_0 .. x_1) is the S-segment discrete
// geodesic between x_0 and x_1 (the boundary value problem of docs/theory.md §3, solved by
// preconditioned L-BFGS); from there every fine step solves the equation above with fine
// neighbours. As S grows the requested points converge at second order to the continuous
// geodesic through x_0 (time 0) and x_1 (time 1) at times 2 .. K: S and 2S differ by about
// four times less than S/2 and S. With S = 1 (what a step takes when it can) this is the
// plain discrete geodesic equation above, and a shot path is a critical point of the BVP.
//
// Why sub-steps: the equation Φ(y) = 0 has a solution only if the step is short against the
// change of the metric. With the midpoint rule D₁L(a, b) = -2 G_m Δ + ½ ∂_m G_m(Δ, Δ): the
// second (foot-point) term grows like |Δ|² and, once it rivals the first, c + 2 Pᵀ D₁L no
// longer reaches zero (measured: a 15 fps step of a body model stalls at |Φ| ~ 0.1 of the
// momentum). Halving the step halves the first term and quarters the second.
//
// Automatic sub-steps (substeps = 0): a step starts with the sub-step count of the previous
// one (1 for the first); when a fine step fails (Newton does not converge, the residual is not
// finite, or the fine step's length √G differs from the previous fine step's by more than
// `speed_change`: a far root, not the continuation of the path), the count is doubled and the
// step is tried again, up to `max_substeps`. Doubling halves the last fine step at x_k: its
// new predecessor w carries half the momentum of the last fine segment (z, x_k),
// 2 Pᵀ D₂L(w, x_k) = Pᵀ D₂L(z, x_k), one Newton solve (the discrete Legendre transform; a
// second-order approximation of the finer discrete geodesic, cheaper and more robust than a
// boundary value problem over the interval). The count never decreases along a path.
//
// Each fine step is a Newton iteration from a quadratic predictor y = 3 x_k - 3 x_{k-1} +
// x_{k-2} (linear 2 x_k - x_{k-1} for the very first fine step), damped Levenberg–Marquardt
// style when a full step does not reduce |Φ|. The Jacobian J = ∂Φ/∂y (2 Pᵀ times the mixed
// second derivative of L, about -4 Pᵀ G P) is never formed analytically:
//   * Dense: J by central finite differences of Φ along every code direction (2 code_size
//     segment gradients; affine codes perturb the decoded mesh by a basis column and pull the
//     differences back with one matrix product), LU-solved. For latent codes (tens to ~170
//     unknowns). J is kept from step to step (a chord Newton method), improved by a Broyden
//     update after every iteration and recomputed only when an iteration contracts |Φ| by
//     less than `refresh_ratio`.
//   * MatrixFree: Newton–Krylov, J·v by central differences of Φ (two evaluations per
//     product) inside restarted GMRES (J is not symmetric: the midpoint makes the mixed
//     derivative's m–Δ block antisymmetric), right-preconditioned by -¼ P⁻¹ with P the H2
//     preconditioner matrix at x_k (path_preconditioner.hpp; vertex codes only).
// A fine step converges when |Φ| <= tolerance * s, s = |2 Pᵀ D₂L(q_{k-1}, q_k)| the incoming
// discrete momentum (the scale of the two terms that cancel). A step that does not converge
// throws ShootingError naming the step, its kind (the input's fault or a numerical failure)
// and a hint. Use a Float64 metric: the finite differences and the tolerance need
// double-precision gradients.
#include <Eigen/Core>
#include <baresa/core/error.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_solver.hpp>
#include <memory>
#include <optional>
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
  // Where Newton stagnates (three iterations in a row without halving |Φ|) the residual is the
  // round-off of the gradients, not a missing root: accepted when |Φ| <= round_off_tolerance
  // s_k (counted in ShootingStep::round_off), and so is a step at the iteration limit below it.
  // Fine steps of a slow motion (small Δ against |q| ~ 1 m) reach 1e-8 .. 1e-7 of s there; a
  // step too long to solve stalls near 1e-2.
  double round_off_tolerance = 1e-6;
  int max_iterations = 25;    // Newton iterations per fine step
  // Dense: when a full Newton step from a fresh Jacobian does not lower |Φ|, try 1/2, 1/4 ..
  // 1/64 of it (one residual each) before Levenberg–Marquardt damping (which recomputes the
  // Jacobian, 2 code_size residuals, at every rejected step).
  bool line_search = true;
  // Sub-steps per requested step: 0 chooses them automatically (1, doubled as needed, at most
  // max_substeps); N >= 1 uses exactly N for every step (a step that fails is an error).
  int substeps = 0;
  int max_substeps = 256;
  // Automatic mode: a fine step whose length √G_m(Δ, Δ) differs from the previous fine step's
  // by more than this fraction is taken as a far root and refined (a geodesic keeps its speed
  // to the discretisation error).
  double speed_change = 0.25;
  // Boundary value problems that refine a frame interval into sub-steps: L-BFGS iterations and
  // the relative gradient the interior points are solved to.
  int refine_iterations = 400;
  double refine_tolerance = 1e-9;
  ShootingJacobian jacobian = ShootingJacobian::Automatic;
  int dense_limit = 400;
  // Finite-difference step: the largest vertex displacement of the perturbation is
  // fd_step times the bounding-box diagonal of q_k.
  double fd_step = 1e-5;
  // Dense: recompute J when |Φ_new| > refresh_ratio |Φ_old| (a Jacobian costs 2 code_size
  // gradients, a chord iteration one: slow contraction is cheaper than a new J).
  double refresh_ratio = 0.8;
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
  // The caller's names for `substeps` and `tolerance`, named in the hints of ShootingError
  // (these fields' names by default; the CLI's --substeps, --tolerance); empty where the caller
  // offers no such setting, so a hint never names an option the caller does not have.
  std::string substeps_option = "substeps";
  std::string tolerance_option = "tolerance";
  // What a TooFarApart error tells the caller to change; empty: closer frames (a higher
  // frame rate) or more sub-steps, the advice for two given frames.
  std::string too_far_hint;
  // A step that does not converge: false throws ShootingError; true ends the path there and
  // returns the frames computed so far with ShootingResult::failure set (what the error would
  // have said), so a caller can keep what was solved.
  bool keep_partial = false;
};

// One solved step: x_{k+1} from x_{k-1}, x_k (S fine steps). Counts cover every fine step
// and every refinement of this step, including tries that were refined away.
struct ShootingStep {
  int index = 0;              // k + 1, the point computed (2 .. K; 1 for the velocity start)
  int substeps = 1;           // S, fine steps that made this step
  int refinements = 0;        // times the sub-step count was doubled in this step
  int iterations = 0;         // Newton iterations
  int evaluations = 0;        // segment gradient evaluations (residuals and differences)
  int jacobians = 0;          // dense Jacobians computed in this step
  int linear_iterations = 0;  // GMRES iterations (MatrixFree)
  int refine_iterations = 0;  // L-BFGS iterations of the refining boundary value problems
  int round_off = 0;          // fine steps accepted at the round-off floor (round_off_tolerance)
  double initial_residual = 0.0;  // |Φ| at the predictor of the last fine step, relative to s
  double residual = 0.0;          // |Φ| at the last fine step's solution
  double scale = 0.0;             // s of the last fine step
  double relative_residual = 0.0; // largest |Φ| / s over the fine steps of this step
  double step_length = 0.0;       // √G_{m_k}(Δ_k, Δ_k) of the whole segment (x_k, x_{k+1})
  double seconds = 0.0;
};

// Why a path stopped early (ShootingOptions::keep_partial).
struct ShootingFailure {
  int step = 0;          // the point that could not be computed (codes hold x_0 .. x_{step-1})
  std::string kind;      // to_string(ShootingError::Kind): "too far apart", "degenerate mesh", "numerical failure"
  bool input_fault = false;
  std::string message;   // ShootingError::what()
  double residual = 0.0;
};

struct ShootingResult {
  PathCodes codes;  // x_0 .. x_K (K + 1 codes; fewer when failure is set)
  std::vector<ShootingStep> steps;  // one per computed point x_2 .. x_K (x_1 .. x_K from a velocity)
  std::string jacobian;             // "dense finite differences" or "matrix-free Newton-Krylov (GMRES)"
  int start_substeps = 1;           // sub-steps of the first frame interval x_0 .. x_1
  double seconds = 0.0;
  std::optional<ShootingFailure> failure;  // set only with keep_partial, when a step failed
  bool converged() const { return !failure; }
};

// A step that did not converge. kind() says whose fault it is:
//   TooFarApart: no sub-step count up to the limit (or the forced one) converges: the frames are
//                too far apart for the model (the metric changes too much within one step).
//   Degenerate:  the path reaches a mesh where the metric is not finite (a collapsed face):
//                the motion leaves what the model can represent this far.
//   Numerical:   the linear algebra failed (singular Jacobian, GMRES, a refinement that did
//                not converge) on finite values.
// The first two are the input's (input_fault()); what() is one line ending in a hint.
class ShootingError : public Error {
 public:
  enum class Kind { TooFarApart, Degenerate, Numerical };
  ShootingError(const std::string& message, int step, double residual, Kind kind = Kind::Numerical)
      : Error(message), step_(step), residual_(residual), kind_(kind) {}
  int step() const { return step_; }
  double residual() const { return residual_; }
  Kind kind() const { return kind_; }
  bool input_fault() const { return kind_ != Kind::Numerical; }

 private:
  int step_;
  double residual_;
  Kind kind_;
};

// "too far apart", "degenerate mesh" or "numerical failure".
const char* to_string(ShootingError::Kind kind);

// The option ranges shoot and shoot_velocity refuse before any work, as an InputError "shoot:
// NAME must be ..., got V" (core/option_range.hpp): K 1..10000, tolerance > 0, max_iterations
// 1..100000, substeps 0..4096 (0: automatic), max_substeps >= 1.
void check_shooting_options(const ShootingOptions& options, int K);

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
// from x_0 + v/K); the path is then second-order accurate. With S sub-steps the first fine
// point is the transform for the step 1/(K S) and x_1 is S fine steps on.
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
