#pragma once
// Parametrised geodesics (boundary value problem of docs/theory.md §3): q_0 and q_{N-1} of one
// connectivity are fixed, the interior minimises the H2 path energy. Time refinement: the
// path starts straight with points[0] points, is optimised, resampled linearly to points[1]
// points, optimised again, and so on (default 3 -> 5; a level with N = 2 has nothing free).
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_solver.hpp>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

// The H2 path energy of `metric` as a PathEnergyFunction (keeps the metric alive).
PathEnergyFunction path_energy_function(std::shared_ptr<const H2Metric> metric);

struct GeodesicOptions {
  std::vector<int> points = {3, 5};  // numbers of path points, one optimisation per entry
  LbfgsOptions lbfgs = [] {
    LbfgsOptions o;
    o.max_iterations = 200;
    o.relative_gradient_tolerance = 1e-5;
    return o;
  }();
  bool progress = true;
  std::string label = "geodesic";
  // Precondition with h2_vertex_preconditioner at q_0 (vertex codes only; a latent caller
  // passes its own through point_preconditioner).
  bool precondition = true;
  LinearOperator point_preconditioner;  // used when set (any parametrization)
};

struct GeodesicLevel {
  int points = 0;
  PathSolveReport solve;
};

struct GeodesicResult {
  PathCodes codes;             // the optimised path as codes
  std::vector<Vertices> path;  // decoded
  double energy = 0.0;         // E of the returned path
  H2Terms terms;               // its six terms
  double straight_energy = 0.0;  // E of the straight path (in codes) with the final N
  std::vector<GeodesicLevel> levels;
  double seconds = 0.0;
};

// Vertex space: q0 and q1 are vertex arrays of the metric's connectivity.
GeodesicResult geodesic(std::shared_ptr<const H2Metric> metric, const Vertices& q0,
                        const Vertices& q1, const GeodesicOptions& options = {});

// Any parametrization (e.g. latent codes): x0 and x1 are codes of the fixed ends.
GeodesicResult geodesic(std::shared_ptr<const H2Metric> metric,
                        std::shared_ptr<const Parametrization> parametrization,
                        const Eigen::VectorXd& x0, const Eigen::VectorXd& x1,
                        const GeodesicOptions& options = {});

}  // namespace baresa
