#pragma once
// Per-face samples of a mesh for kernel sums (docs/theory.md §1, §4): centroid c = (q0+q1+q2)/3,
// unit normal n = (e1 x e2)/|e1 x e2| and area a = |e1 x e2|/2, with e1 = q1-q0, e2 = q2-q0.
// A zero-area face gets n = 0 and a = 0: it contributes nothing to any kernel sum.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>

namespace baresa {

using FacePoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct FaceSamples {
  FacePoints centers;  // nF x 3
  FacePoints normals;  // nF x 3, unit (or 0 on zero-area faces)
  Eigen::VectorXd areas;

  Eigen::Index size() const { return areas.size(); }
};

FaceSamples face_samples(const Mesh& mesh);

// Chain rule back to the vertices: given dE/dc, dE/dn and dE/da per face (nF x 3, nF x 3,
// nF), returns dE/dV (nV x 3). With N = e1 x e2 (|N| = 2a, n = N/|N|):
//   dE/dN = (I - n nᵀ) dE/dn / |N| + dE/da · n / 2,
//   dE/dq1 = e2 x dE/dN, dE/dq2 = dE/dN x e1, dE/dq0 = -(dE/dq1 + dE/dq2), and every vertex
//   of the face gets dE/dc / 3 from the centroid. Zero-area faces pass only dE/dc on.
Vertices face_samples_pullback(const Mesh& mesh, const FacePoints& d_centers,
                               const FacePoints& d_normals, const Eigen::VectorXd& d_areas);

}  // namespace baresa
