#include <baresa/core/error.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/path_resample.hpp>
#include <chrono>

namespace baresa {

PathEnergyFunction path_energy_function(std::shared_ptr<const H2Metric> metric) {
  if (!metric) throw InputError("path energy without an H2 metric");
  return [metric](const std::vector<Vertices>& path, std::vector<Vertices>* gradient) {
    return metric->path_energy(path, gradient);
  };
}

GeodesicResult geodesic(std::shared_ptr<const H2Metric> metric,
                        std::shared_ptr<const Parametrization> parametrization,
                        const Eigen::VectorXd& x0, const Eigen::VectorXd& x1,
                        const GeodesicOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!metric) throw InputError("geodesic without an H2 metric");
  if (!parametrization) throw InputError("geodesic without a parametrization");
  if (parametrization->num_vertices() != metric->num_vertices())
    throw InputError("geodesic: the parametrization decodes " +
                     std::to_string(parametrization->num_vertices()) +
                     " vertices, the metric's mesh has " + std::to_string(metric->num_vertices()));
  if (options.points.empty()) throw InputError("geodesic: no time steps given");
  for (int n : options.points)
    if (n < 2) throw InputError("geodesic: a path needs at least 2 points, got " + std::to_string(n));

  PathProblem problem;
  problem.parametrization = parametrization;
  problem.energy = path_energy_function(metric);
  problem.start_fixed = problem.end_fixed = true;

  GeodesicResult result;
  PathCodes path = resample_path(PathCodes{x0, x1}, options.points.front());
  for (std::size_t level = 0; level < options.points.size(); ++level) {
    if (level > 0) path = resample_path(path, options.points[level]);
    PathSolverOptions so;
    so.lbfgs = options.lbfgs;
    so.progress = options.progress;
    so.label = options.label + " N=" + std::to_string(path.size());
    so.point_preconditioner = options.point_preconditioner;
    GeodesicLevel lv;
    lv.points = static_cast<int>(path.size());
    lv.solve = solve_path(problem, path, so);
    result.levels.push_back(lv);
  }
  result.codes = path;
  result.path = decode_path(*parametrization, path);
  result.energy = metric->path_energy(result.path, nullptr, &result.terms);
  const PathCodes straight = resample_path(PathCodes{x0, x1}, static_cast<int>(path.size()));
  result.straight_energy = metric->path_energy(decode_path(*parametrization, straight));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

GeodesicResult geodesic(std::shared_ptr<const H2Metric> metric, const Vertices& q0,
                        const Vertices& q1, const GeodesicOptions& options) {
  if (!metric) throw InputError("geodesic without an H2 metric");
  auto param = std::make_shared<VertexParametrization>(metric->num_vertices());
  GeodesicOptions o = options;
  if (o.precondition && !o.point_preconditioner)
    o.point_preconditioner =
        h2_vertex_preconditioner(Mesh{q0, metric->faces()}, metric->parameters());
  return geodesic(metric, param, param->encode(q0), param->encode(q1), o);
}

}  // namespace baresa
