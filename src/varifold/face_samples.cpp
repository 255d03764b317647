#include <baresa/varifold/face_samples.hpp>

namespace baresa {

FaceSamples face_samples(const Mesh& mesh) {
  const Eigen::Index m = mesh.num_faces();
  FaceSamples s;
  s.centers.resize(m, 3);
  s.normals.resize(m, 3);
  s.areas.resize(m);
  for (Eigen::Index f = 0; f < m; ++f) {
    const Eigen::Vector3d q0 = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d q1 = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d q2 = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d N = (q1 - q0).cross(q2 - q0);
    const double len = N.norm();
    s.centers.row(f) = (q0 + q1 + q2) / 3.0;
    s.areas[f] = 0.5 * len;
    if (len > 0.0)
      s.normals.row(f) = N / len;
    else
      s.normals.row(f).setZero();
  }
  return s;
}

Vertices face_samples_pullback(const Mesh& mesh, const FacePoints& d_centers,
                               const FacePoints& d_normals, const Eigen::VectorXd& d_areas) {
  Vertices g = Vertices::Zero(mesh.num_vertices(), 3);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const int i0 = mesh.F(f, 0), i1 = mesh.F(f, 1), i2 = mesh.F(f, 2);
    const Eigen::Vector3d q0 = mesh.V.row(i0);
    const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.V.row(i1)) - q0;
    const Eigen::Vector3d e2 = Eigen::Vector3d(mesh.V.row(i2)) - q0;
    const Eigen::Vector3d gc = d_centers.row(f).transpose() / 3.0;
    g.row(i0) += gc.transpose();
    g.row(i1) += gc.transpose();
    g.row(i2) += gc.transpose();
    const Eigen::Vector3d N = e1.cross(e2);
    const double len = N.norm();
    if (!(len > 0.0)) continue;  // n is undefined on a degenerate face; a = 0 is a minimum
    const Eigen::Vector3d n = N / len;
    const Eigen::Vector3d gn = d_normals.row(f).transpose();
    // dE/dN through n = N/|N| (projection onto the tangent plane) and a = |N|/2.
    const Eigen::Vector3d gN = (gn - n.dot(gn) * n) / len + 0.5 * d_areas[f] * n;
    // d(e1 x e2)·gN = de1·(e2 x gN) + de2·(gN x e1).
    const Eigen::Vector3d g1 = e2.cross(gN);
    const Eigen::Vector3d g2 = gN.cross(e1);
    g.row(i1) += g1.transpose();
    g.row(i2) += g2.transpose();
    g.row(i0) -= (g1 + g2).transpose();
  }
  return g;
}

}  // namespace baresa
