#include <doctest/doctest.h>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/scan/scan_view.hpp>
#include <cmath>
#include "test_shapes.hpp"

using namespace baresa;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A smooth, body-sized closed surface: an ellipsoid 0.4 × 1.6 × 0.24 m, re-meshed at 1 cm.
Mesh ellipsoid() {
  Mesh m = test::icosphere(4, 1.0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) = m.V.row(i).cwiseProduct(Eigen::RowVector3d(0.2, 0.8, 0.12));
  return remesh_isosurface(m, 0.01);
}

Mesh kept(const Mesh& m, const std::vector<bool>& keep) {
  Faces F(std::count(keep.begin(), keep.end(), true), 3);
  Eigen::Index k = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    if (keep[static_cast<std::size_t>(f)]) F.row(k++) = m.F.row(f);
  return Mesh{m.V, F};
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

}  // namespace

TEST_CASE("scan_view: a closed surface has no openness; one camera's view of it reads the camera's direction") {
  const Mesh body = ellipsoid();
  CHECK(scan_view(body).openness < 1e-6);
  // Holes barely open a surface: three patches of 5 cm.
  std::vector<bool> holes = hole_faces(body, 3, 0.05, 7);
  for (auto&& h : holes) h = !h;
  CHECK(scan_view(kept(body, holes)).openness < 0.05);
  // One camera looking down by 20° from the front turned 30° about the vertical.
  const double el = 20 * kPi / 180, az = 30 * kPi / 180;
  const Eigen::Vector3d truth(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const Mesh seen = kept(body, faces_seen_from(body, truth, 80.0, 0.0025));
  const ScanView v = scan_view(seen);
  // Half the surface as a height field: |Σ a n| = projected area, against the area seen.
  CHECK(v.openness > 0.5);
  CHECK(v.openness < 0.95);
  // The area vector alone leans (by the rim's depth), independent of the estimate:
  Eigen::Vector3d area_vector = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < seen.F.rows(); ++f)
    area_vector += (seen.V.row(seen.F(f, 1)) - seen.V.row(seen.F(f, 0)))
                       .cross(seen.V.row(seen.F(f, 2)) - seen.V.row(seen.F(f, 0)))
                       .transpose();
  MESSAGE("camera direction read " << angle_deg(v.toward, truth) << " deg off; the area vector "
                                   << angle_deg(area_vector, truth) << " deg");
  CHECK(angle_deg(v.toward, truth) < 5.0);  // measured 3.5°
  CHECK(angle_deg(v.toward, truth) < angle_deg(area_vector, truth));
}

TEST_CASE("faces_seen_from: facing the camera and in front of everything else; visible_faces is it per camera") {
  // A big sphere in front of a small one along a slanted direction: the small one is hidden.
  const Eigen::Vector3d t = Eigen::Vector3d(1, 0.5, 2).normalized();
  const Mesh big = test::icosphere(4, 0.1), small = test::icosphere(3, 0.03, -0.2 * t);
  const Mesh scene = test::concatenate({big, small});
  const std::vector<bool> seen = faces_seen_from(scene, t, 80.0, 0.002);
  const double cos80 = std::cos(80 * kPi / 180);
  Eigen::Index wrong = 0, front = 0;
  for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
    const Eigen::Vector3d a = scene.V.row(scene.F(f, 0)), b = scene.V.row(scene.F(f, 1)), c = scene.V.row(scene.F(f, 2));
    const double facing = (b - a).cross(c - a).normalized().dot(t);
    const bool on_big = f < big.F.rows();
    // On the convex big sphere a face is seen exactly when it faces the camera (within 80°,
    // away from the grazing band where the depth test's tolerance decides).
    if (on_big && std::abs(facing - cos80) > 0.05) {
      wrong += seen[static_cast<std::size_t>(f)] != (facing > cos80);
      front += facing > cos80;
    }
    if (!on_big) wrong += seen[static_cast<std::size_t>(f)];  // behind the big one
  }
  CHECK(front > 1000);
  CHECK(wrong == 0);
  // visible_faces with one camera at azimuth 0 and elevation e is faces_seen_from its direction.
  const double el = 20 * kPi / 180;
  CHECK(visible_faces(scene, 1, 20.0, 80.0, 0.002) == faces_seen_from(scene, {0, std::sin(el), std::cos(el)}, 80.0, 0.002));
  // faces_seen_by_view keeps the seen faces (and every face when none is seen).
  const Faces f = faces_seen_by_view(big, t);
  CHECK(f.rows() > 0);
  CHECK(f.rows() < big.F.rows());
  CHECK(faces_seen_by_view(big, Eigen::Vector3d::Zero()).rows() == big.F.rows());
}
