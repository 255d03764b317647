#include <baresa/core/error.hpp>
#include <baresa/match/path_problem.hpp>
#include <string>

namespace baresa {

std::vector<Vertices> decode_path(const Parametrization& p, const PathCodes& path) {
  std::vector<Vertices> q;
  q.reserve(path.size());
  for (const auto& x : path) q.push_back(p.decode(x));
  return q;
}

PathCodes encode_path(const Parametrization& p, const std::vector<Vertices>& path) {
  PathCodes x;
  x.reserve(path.size());
  for (const auto& q : path) x.push_back(p.encode(q));
  return x;
}

std::vector<int> free_points(const PathProblem& problem, int points) {
  std::vector<int> idx;
  for (int i = 0; i < points; ++i) {
    if (i == 0 && problem.start_fixed) continue;
    if (i == points - 1 && problem.end_fixed) continue;
    idx.push_back(i);
  }
  return idx;
}

void check_problem(const PathProblem& problem, const PathCodes& path) {
  if (!problem.parametrization) throw InputError("path problem without a parametrization");
  if (!problem.energy) throw InputError("path problem without a path energy");
  if (path.size() < 2)
    throw InputError("a path needs at least 2 points, got " + std::to_string(path.size()));
  const Eigen::Index n = problem.parametrization->code_size();
  for (std::size_t i = 0; i < path.size(); ++i)
    if (path[i].size() != n)
      throw InputError("path point " + std::to_string(i) + " has a code of length " +
                       std::to_string(path[i].size()) + ", expected " + std::to_string(n));
}

PathObjectiveValue evaluate(const PathProblem& problem, const PathCodes& path,
                            PathCodes* gradient) {
  check_problem(problem, path);
  const Parametrization& param = *problem.parametrization;
  const std::vector<Vertices> q = decode_path(param, path);
  const std::size_t N = q.size();

  PathObjectiveValue value;
  std::vector<Vertices> gq;
  value.energy = problem.energy(q, gradient ? &gq : nullptr);
  if (gradient && gq.size() != N)
    throw Error("path energy returned " + std::to_string(gq.size()) + " gradients for " +
                std::to_string(N) + " points");

  Vertices gd;
  if (problem.start_term) {
    value.start_data = problem.start_term(q.front(), gradient ? &gd : nullptr);
    if (gradient) gq.front() += problem.start_weight * gd;
  }
  if (problem.end_term) {
    value.end_data = problem.end_term(q.back(), gradient ? &gd : nullptr);
    if (gradient) gq.back() += problem.end_weight * gd;
  }
  Eigen::VectorXd gc;
  if (problem.end_code_term) value.end_code = problem.end_code_term(path.back(), gradient ? &gc : nullptr);
  value.total = value.energy + problem.start_weight * value.start_data +
                problem.end_weight * value.end_data + problem.end_code_weight * value.end_code;

  if (gradient) {
    gradient->resize(N);
    for (std::size_t i = 0; i < N; ++i) (*gradient)[i] = param.pullback(gq[i]);
    if (problem.end_code_term) gradient->back() += problem.end_code_weight * gc;
  }
  return value;
}

}  // namespace baresa
