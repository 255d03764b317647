// Multiscale kernel sums: faces aggregated per grid cell (varifold_detail.hpp, "Clusters").
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "varifold/varifold_detail.hpp"

namespace baresa::varifold_detail {

namespace {

// Pseudo-face weights are floored at this fraction of the cluster's area: a cluster whose
// orientation moment is rank-deficient (a single face, a flat patch) then still carries a
// direction, which the chain rule needs to recover the full gradient with respect to the
// moment. The floor changes a kernel sum by at most 3e-9 of <S,S>, below the fp32 noise of
// the OpenCL sums (a few 1e-9 <S,S>).
constexpr double kWeightFloor = 1e-9;

}  // namespace

FaceClustering cluster_faces(const FaceSamples& s, double cell) {

  FaceClustering c;
  c.cell = cell;
  const Eigen::Index n = s.size();
  c.cluster.assign(static_cast<std::size_t>(n), -1);
  if (n == 0) return c;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < n; ++i)
    if (s.areas[i] > 0) lo = lo.cwiseMin(Eigen::Vector3d(s.centers.row(i)));
  std::unordered_map<std::int64_t, int> ids;
  ids.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(s.areas[i] > 0)) continue;  // contributes nothing, at any position
    std::int64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      // 21 bits per axis: 2·10⁶ cells, e.g. 2 km at 1 mm cells.
      const auto q = static_cast<std::int64_t>(std::floor((s.centers(i, k) - lo[k]) / cell));
      key = (key << 21) | (std::clamp<std::int64_t>(q, 0, (1 << 21) - 1));
    }
    auto [it, inserted] = ids.emplace(key, c.count);
    if (inserted) ++c.count;
    c.cluster[static_cast<std::size_t>(i)] = it->second;
  }
  return c;
}

ClusterSamples aggregate_clusters(const FaceSamples& s, const FaceClustering& c,
                                  OrientationKernel kernel) {
  ClusterSamples out;
  out.kernel = kernel;
  const int K = c.count;
  out.centroid = FacePoints::Zero(K, 3);
  out.area = Eigen::VectorXd::Zero(K);
  std::vector<Eigen::Matrix3d> moment(static_cast<std::size_t>(K), Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> vector_moment(static_cast<std::size_t>(K), Eigen::Vector3d::Zero());
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const int I = c.cluster[static_cast<std::size_t>(i)];
    if (I < 0) continue;
    const double a = s.areas[i];
    const Eigen::Vector3d n = s.normals.row(i);
    out.area[I] += a;
    out.centroid.row(I) += a * s.centers.row(i);
    if (kernel == OrientationKernel::Current)
      vector_moment[static_cast<std::size_t>(I)] += a * n;
    else
      moment[static_cast<std::size_t>(I)] += a * n * n.transpose();
  }
  const int per = kernel == OrientationKernel::Current ? 1 : 3;
  out.samples.centers.resize(per * K, 3);
  out.samples.normals.resize(per * K, 3);
  out.samples.areas.resize(per * K);
  out.frames.resize(static_cast<std::size_t>(K));
  for (int I = 0; I < K; ++I) {
    out.centroid.row(I) /= out.area[I];
    const double floor = kWeightFloor * out.area[I];
    if (kernel == OrientationKernel::Current) {
      // a n = Σ a_i n_i exactly (one pseudo-face); n arbitrary when the moment cancels.
      const Eigen::Vector3d N = vector_moment[static_cast<std::size_t>(I)];
      const double len = N.norm();
      const Eigen::Vector3d n = len > 0 ? Eigen::Vector3d(N / len) : Eigen::Vector3d::UnitZ();
      out.samples.centers.row(I) = out.centroid.row(I);
      out.samples.normals.row(I) = n.transpose();
      out.samples.areas[I] = std::max(len, floor);
    } else {
      // Σ a_i n_i n_iᵀ = Σ_p λ_p e_p e_pᵀ: three pseudo-faces (λ_p, e_p) at the centroid give
      // Σ_{pq} λ_p μ_q (e_p·f_q)² = <T, T'>_F exactly.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(moment[static_cast<std::size_t>(I)]);
      out.frames[static_cast<std::size_t>(I)] = eig.eigenvectors();
      for (int p = 0; p < 3; ++p) {
        const int r = 3 * I + p;
        out.samples.centers.row(r) = out.centroid.row(I);
        out.samples.normals.row(r) = eig.eigenvectors().col(p).transpose();
        out.samples.areas[r] = std::max(eig.eigenvalues()[p], floor);
      }
    }
  }
  return out;
}

FaceGradient cluster_pullback(const FaceSamples& s, const FaceClustering& c,
                              const ClusterSamples& cs, const FaceGradient& pseudo) {
  const int K = c.count;
  const bool current = cs.kernel == OrientationKernel::Current;
  const int per = current ? 1 : 3;
  // Per cluster: g_C = dD/dC (summed over its pseudo-faces) and the gradient with respect to
  // its orientation moment: g_N = dD/dN (current) or the symmetric G = dD/dT (varifold).
  // The pseudo-faces' dD/dn are the raw derivatives 2 a_p Σ_J w_J K k'(n_p·m_J) m_J, so
  // current: dD/dn = a g_N;  varifold: dD/dn_p = 2 λ_p G e_p, G = Σ_p (G e_p) e_pᵀ.
  FacePoints gC = FacePoints::Zero(K, 3);
  std::vector<Eigen::Vector3d> gN(current ? static_cast<std::size_t>(K) : 0);
  std::vector<Eigen::Matrix3d> G(current ? 0 : static_cast<std::size_t>(K));
  for (int I = 0; I < K; ++I) {
    for (int p = 0; p < per; ++p) gC.row(I) += pseudo.dc.row(per * I + p);
    if (current) {
      gN[static_cast<std::size_t>(I)] = pseudo.dn.row(I).transpose() / cs.samples.areas[I];
    } else {
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      for (int p = 0; p < 3; ++p) {
        const int r = 3 * I + p;
        const Eigen::Vector3d Ge = pseudo.dn.row(r).transpose() / (2.0 * cs.samples.areas[r]);
        M += Ge * cs.frames[static_cast<std::size_t>(I)].col(p).transpose();
      }
      G[static_cast<std::size_t>(I)] = 0.5 * (M + M.transpose());
    }
  }
  // Faces: C = Σ a_i c_i / A gives dc_i = a_i g_C / A and da_i = g_C·(c_i - C) / A; the moment
  // Σ a_i n_i gives da_i = n_i·g_N, dn_i = a_i g_N; Σ a_i n_i n_iᵀ gives da_i = n_iᵀ G n_i,
  // dn_i = 2 a_i G n_i.
  FaceGradient g;
  g.dc = FacePoints::Zero(s.size(), 3);
  g.dn = FacePoints::Zero(s.size(), 3);
  g.da = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const int I = c.cluster[static_cast<std::size_t>(i)];
    if (I < 0) continue;
    const double a = s.areas[i], A = cs.area[I];
    const Eigen::Vector3d n = s.normals.row(i), gc = gC.row(I).transpose();
    g.dc.row(i) = (a / A) * gc.transpose();
    g.da[i] = gc.dot(Eigen::Vector3d(s.centers.row(i) - cs.centroid.row(I))) / A;
    if (current) {
      const Eigen::Vector3d& v = gN[static_cast<std::size_t>(I)];
      g.da[i] += n.dot(v);
      g.dn.row(i) = a * v.transpose();
    } else {
      const Eigen::Matrix3d& M = G[static_cast<std::size_t>(I)];
      const Eigen::Vector3d Mn = M * n;
      g.da[i] += n.dot(Mn);
      g.dn.row(i) = (2.0 * a) * Mn.transpose();
    }
  }
  return g;
}

}  // namespace baresa::varifold_detail
