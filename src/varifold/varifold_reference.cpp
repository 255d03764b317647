#include <cmath>
#include <vector>

#include "varifold/varifold_detail.hpp"

namespace baresa::varifold_detail {
namespace {

// k(t) and k'(t) of the orientation kernel, t = n·n'.
inline double orient(OrientationKernel k, double t) { return k == OrientationKernel::Varifold ? t * t : t; }
inline double orient_derivative(OrientationKernel k, double t) {
  return k == OrientationKernel::Varifold ? 2.0 * t : 1.0;
}

}  // namespace

double reference_inner(const FaceSamples& X, const FaceSamples& Y, double sigma,
                       OrientationKernel kernel, double cutoff) {
  const Eigen::Index n = X.size(), m = Y.size();
  const double inv_s2 = 1.0 / (sigma * sigma);
  const double cut2 = cutoff * cutoff;
  std::vector<double> rows(static_cast<size_t>(n), 0.0);
#pragma omp parallel for schedule(dynamic, 16)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d c = X.centers.row(i), nn = X.normals.row(i);
    double r = 0.0;
    for (Eigen::Index j = 0; j < m; ++j) {
      const double d2 = (c - Eigen::Vector3d(Y.centers.row(j))).squaredNorm();
      if (d2 > cut2) continue;
      const double t = nn.dot(Eigen::Vector3d(Y.normals.row(j)));
      r += Y.areas[j] * std::exp(-d2 * inv_s2) * orient(kernel, t);
    }
    rows[static_cast<size_t>(i)] = X.areas[i] * r;
  }
  double sum = 0.0;
  for (double r : rows) sum += r;
  return sum;
}

void reference_distance(const FaceSamples& S, const FaceSamples& T, double sigma,
                        OrientationKernel kernel, double cutoff, double& ss, double& st,
                        FaceGradient* grad) {
  const Eigen::Index n = S.size();
  const double inv_s2 = 1.0 / (sigma * sigma);
  const double cut2 = cutoff * cutoff;
  std::vector<double> row_ss(static_cast<size_t>(n)), row_st(static_cast<size_t>(n));
  if (grad) {
    grad->dc.resize(n, 3);
    grad->dn.resize(n, 3);
    grad->da.resize(n);
  }
#pragma omp parallel for schedule(dynamic, 16)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d c = S.centers.row(i), nn = S.normals.row(i);
    double e[2] = {0.0, 0.0};
    Eigen::Vector3d gc = Eigen::Vector3d::Zero(), gn = Eigen::Vector3d::Zero();
    for (int set = 0; set < 2; ++set) {
      const FaceSamples& Y = set == 0 ? S : T;
      const double sign = set == 0 ? 1.0 : -1.0;
      for (Eigen::Index j = 0; j < Y.size(); ++j) {
        const Eigen::Vector3d delta = c - Eigen::Vector3d(Y.centers.row(j));
        const double d2 = delta.squaredNorm();
        if (d2 > cut2) continue;
        const Eigen::Vector3d m = Y.normals.row(j);
        const double t = nn.dot(m);
        const double wK = Y.areas[j] * std::exp(-d2 * inv_s2);
        e[set] += wK * orient(kernel, t);
        if (grad) {
          gc += sign * wK * orient(kernel, t) * delta;
          gn += sign * wK * orient_derivative(kernel, t) * m;
        }
      }
    }
    row_ss[static_cast<size_t>(i)] = S.areas[i] * e[0];
    row_st[static_cast<size_t>(i)] = S.areas[i] * e[1];
    if (grad) {
      grad->da[i] = 2.0 * (e[0] - e[1]);
      grad->dc.row(i) = (-4.0 * S.areas[i] * inv_s2) * gc.transpose();
      grad->dn.row(i) = (2.0 * S.areas[i]) * gn.transpose();
    }
  }
  ss = 0.0;
  st = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    ss += row_ss[static_cast<size_t>(i)];
    st += row_st[static_cast<size_t>(i)];
  }
}

}  // namespace baresa::varifold_detail
