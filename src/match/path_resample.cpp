#include <baresa/core/error.hpp>
#include <baresa/match/path_resample.hpp>
#include <cmath>
#include <string>

namespace baresa {
namespace {

template <class T>
std::vector<T> resample(const std::vector<T>& path, int M) {
  const int N = static_cast<int>(path.size());
  if (N < 2) throw InputError("resampling a path needs at least 2 points, got " + std::to_string(N));
  if (M < 2) throw InputError("a path needs at least 2 points, asked for " + std::to_string(M));
  std::vector<T> out;
  out.reserve(M);
  for (int j = 0; j < M; ++j) {
    // Position in the old index space; exact integers at both ends.
    const double s = (j == M - 1) ? N - 1 : static_cast<double>(j) * (N - 1) / (M - 1);
    int i = static_cast<int>(std::floor(s));
    if (i >= N - 1) i = N - 2;
    const double w = s - i;
    if (w == 0.0)
      out.push_back(path[i]);
    else if (w == 1.0)
      out.push_back(path[i + 1]);
    else
      out.push_back(((1.0 - w) * path[i] + w * path[i + 1]).eval());
  }
  return out;
}

}  // namespace

PathCodes resample_path(const PathCodes& path, int points) { return resample(path, points); }

std::vector<Vertices> resample_path(const std::vector<Vertices>& path, int points) {
  return resample(path, points);
}

std::vector<Vertices> straight_path(const Vertices& a, const Vertices& b, int points) {
  if (a.rows() != b.rows())
    throw InputError("straight path between meshes of " + std::to_string(a.rows()) + " and " +
                     std::to_string(b.rows()) + " vertices");
  return resample(std::vector<Vertices>{a, b}, points);
}

}  // namespace baresa
