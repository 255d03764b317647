#pragma once
// Helpers shared by the synth tests: the cached test mannequin and geometric checks.
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/synth/mannequin.hpp>
#include <cmath>

namespace baresa::test {

// The mannequin at the tests' resolution (built once per process).
inline const synth::BodyModel& test_mannequin() {
  static const synth::BodyModel m = synth::make_mannequin({2500});
  return m;
}

// Generalised winding number of a closed mesh around p (1 inside, 0 outside), the sum of the
// faces' signed solid angles (Van Oosterom and Strackee) over 4 pi.
inline double winding_number(const Mesh& m, const Eigen::Vector3d& p) {
  double sum = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)).transpose() - p, b = m.V.row(m.F(f, 1)).transpose() - p,
                          c = m.V.row(m.F(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * M_PI);
}

// Closed, edge-manifold, one component, genus 0, outward (positive volume).
inline bool closed_manifold_outward(const Mesh& m) {
  const MeshReport r = report(m);
  return r.boundary_edges == 0 && r.non_manifold_edges == 0 && r.components == 1 && r.euler_characteristic == 2 &&
         r.signed_volume > 0 && r.zero_area_faces == 0 && m.V.allFinite();
}

}  // namespace baresa::test
