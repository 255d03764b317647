#pragma once
// The objective every path problem minimises (docs/theory.md §3–5):
//
//   F(x_0..x_{N-1}) = E(q_0..q_{N-1}) + λ_0 D_0(q_0) + λ_1 D_1(q_{N-1}) + μ C(x_{N-1}),
//   q_i = decode(x_i)
//
// E is a path energy over vertex positions (the H2 path energy, or any callable with the same
// contract), D_0 and D_1 optional data terms at the two ends (e.g. a normalised varifold
// distance to a target), C an optional term on the end point's code itself (e.g. a prior over
// a latent model's codes, model/code_prior.hpp), and each end either fixed or free. The unknowns are the codes of the
// free points; gradients are vertex gradients pulled back through the Parametrization.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/match/parametrization.hpp>
#include <functional>
#include <memory>
#include <vector>

namespace baresa {

// A discrete path as codes x_0..x_{N-1} (see Parametrization).
using PathCodes = std::vector<Eigen::VectorXd>;

// E(path) and, when gradient != nullptr, dE/dq_i for every point (resized by the callee).
using PathEnergyFunction =
    std::function<double(const std::vector<Vertices>& path, std::vector<Vertices>* gradient)>;
// D(q) and, when gradient != nullptr, dD/dq.
using PointTermFunction = std::function<double(const Vertices& q, Vertices* gradient)>;
// C(x) of a code and, when gradient != nullptr, dC/dx.
using CodeTermFunction = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* gradient)>;

struct PathProblem {
  std::shared_ptr<const Parametrization> parametrization;
  PathEnergyFunction energy;
  bool start_fixed = true;
  bool end_fixed = true;
  PointTermFunction start_term;  // empty: none
  double start_weight = 0.0;     // λ_0
  PointTermFunction end_term;    // empty: none
  double end_weight = 0.0;       // λ_1
  CodeTermFunction end_code_term;  // empty: none
  double end_code_weight = 0.0;    // μ
};

// The parts of F at one path (data terms unweighted; total includes the weights).
struct PathObjectiveValue {
  double total = 0.0;
  double energy = 0.0;
  double start_data = 0.0;  // D_0(q_0), 0 without a start term
  double end_data = 0.0;    // D_1(q_{N-1}), 0 without an end term
  double end_code = 0.0;    // C(x_{N-1}), 0 without a code term
};

// Decodes every point.
std::vector<Vertices> decode_path(const Parametrization& parametrization, const PathCodes& path);
// Encodes every mesh.
PathCodes encode_path(const Parametrization& parametrization, const std::vector<Vertices>& path);

// Indices of the points the solver moves (all but the fixed ends).
std::vector<int> free_points(const PathProblem& problem, int points);

// F at the path; with gradient != nullptr, dF/dx_i for every point (free or not).
PathObjectiveValue evaluate(const PathProblem& problem, const PathCodes& path,
                            PathCodes* gradient = nullptr);

// Throws InputError unless the problem is complete and the path fits it (N >= 2, code sizes).
void check_problem(const PathProblem& problem, const PathCodes& path);

}  // namespace baresa
