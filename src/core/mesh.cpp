#include <baresa/core/error.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_checks.hpp>
#include <cmath>
#include <cstdio>

namespace baresa {

void validate_vertices(const Vertices& V, const std::string& name) {
  if (V.rows() == 0) throw InputError(name + ": no vertices");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k)))
        throw InputError(name + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
}

void validate(const Mesh& mesh, const std::string& name) {
  validate_vertices(mesh.V, name);
  if (mesh.F.rows() == 0) throw InputError(name + ": mesh has no faces");
  const Eigen::Index n = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k);
      if (i < 0 || i >= n)
        throw InputError(name + ": face " + std::to_string(f) + " references vertex " +
                         std::to_string(i) + " but there are only " + std::to_string(n) +
                         " vertices");
    }
}

double degenerate_area_ratio() { return 1e-12; }

void validate_nondegenerate(const Mesh& mesh, const std::string& name) {
  validate(mesh, name);
  const double diag2 =
      (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).squaredNorm();
  const double threshold = degenerate_area_ratio() * diag2;
  Eigen::Index first = -1, count = 0;
  std::string why;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    std::string reason;
    if (a == b || b == c || a == c) {
      reason = "repeats vertex " + std::to_string(a == b || a == c ? a : b);
    } else {
      const Eigen::Vector3d p0 = mesh.V.row(a);
      const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.V.row(b)) - p0;
      const Eigen::Vector3d e2 = Eigen::Vector3d(mesh.V.row(c)) - p0;
      const double area = 0.5 * e1.cross(e2).norm();
      if (!(area > threshold)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", area);
        reason = std::string("has zero area (") + buf + " m²)";
      }
    }
    if (reason.empty()) continue;
    if (count++ == 0) {
      first = f;
      why = reason;
    }
  }
  if (count > 0)
    throw InputError(name + ": face " + std::to_string(first) + " " + why +
                     ": the H2 metric is undefined on it (" + std::to_string(count) +
                     " degenerate face" + (count > 1 ? "s" : "") +
                     "; remove or collapse them before matching)");
}

void validate_precision(const Vertices& V, Precision precision, const std::string& name,
                        const std::string& precision_option) {
  if (precision != Precision::Float32 || V.rows() == 0) return;
  const std::string hint = precision_option.empty() ? std::string() : "; use " + precision_option + " fp64";
  Eigen::Index worst = -1;
  double largest = 0.0;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(V(i, k)) <= largest)) {
        largest = std::fabs(V(i, k));
        worst = i;
      }
  char buf[160];
  if (!(largest <= kFloat32MaxCoordinate)) {
    std::snprintf(buf, sizeof buf,
                  ": vertex %lld has a coordinate of magnitude %.3g m, beyond the %.0e m that an "
                  "fp32 computation represents (products of areas overflow)",
                  static_cast<long long>(worst), largest, kFloat32MaxCoordinate);
    throw InputError(name + buf + hint);
  }
  const double diag = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  if (diag > 0.0 && diag < kFloat32MinDiagonal) {
    std::snprintf(buf, sizeof buf,
                  ": bounding-box diagonal %.3g m is below the %.0e m that an fp32 computation "
                  "represents (products of areas underflow)",
                  diag, kFloat32MinDiagonal);
    throw InputError(name + buf + hint);
  }
}

}  // namespace baresa

namespace baresa {

double mean_edge_length(const Mesh& mesh) {
  double sum = 0.0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (mesh.V.row(mesh.F(f, (k + 1) % 3)) - mesh.V.row(mesh.F(f, k))).norm();
  return mesh.F.rows() > 0 ? sum / (3.0 * static_cast<double>(mesh.F.rows())) : 0.0;
}

}  // namespace baresa
