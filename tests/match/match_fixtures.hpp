#pragma once
// Test and benchmark meshes for the match component: an icosphere, and posed versions of the
// shared MakeHuman body in any of its topologies (template_low, alt/*), posed by the linear
// blend skinning recipe of the data's README and carried to the other topologies through
// their bindings. Header-only so bench/match_bench.cpp can use it too.
#include <Eigen/Dense>
#include <array>
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "../test_shapes.hpp"

namespace baresa::match_test {

// Subdivided icosahedron on a sphere, outward faces.
inline Mesh icosphere(int subdivisions, double radius = 1.0) {
  return baresa::test::icosphere(subdivisions, radius);
}

inline Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r) {
  const double th = r.norm();
  if (th < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(th, r / th).toRotationMatrix();
}

// The MakeHuman body of ../shared/data/makehuman posed by LBS (README "Posing").
class MakeHumanPoser {
 public:
  explicit MakeHumanPoser(const std::string& dir) : dir_(dir) {
    rest_ = read_mesh(dir + "/template.obj");
    weights_ = read_npy(dir + "/weights.npy").matrix();
    joints_ = read_npy(dir + "/joints_rest.npy").matrix();
  }
  static constexpr int kJoints = 31;
  static const std::array<int, kJoints>& parents() {
    static const std::array<int, kJoints> p = {-1, 0,  1,  2,  3,  4,  0,  6,  7,  8,  9,
                                               0,  11, 12, 13, 14, 15, 13, 17, 18, 19, 20,
                                               21, 20, 13, 24, 25, 26, 27, 28, 27};
    return p;
  }
  const Mesh& rest() const { return rest_; }

  // Template vertices for local joint rotations r (31 x 3, axis-angle) and root translation.
  Vertices pose(const Eigen::Matrix<double, kJoints, 3>& r, const Eigen::Vector3d& t) const {
    std::array<Eigen::Matrix3d, kJoints> A;
    std::array<Eigen::Vector3d, kJoints> b;
    for (int j = 0; j < kJoints; ++j) {
      const Eigen::Matrix3d R = rodrigues(r.row(j).transpose());
      const Eigen::Vector3d J = joints_.row(j).transpose();
      const int p = parents()[j];
      if (p < 0) {
        A[j] = R;
        b[j] = J + t - R * J;
      } else {
        A[j] = A[p] * R;
        b[j] = A[p] * (J - R * J) + b[p];
      }
    }
    Vertices out(rest_.V.rows(), 3);
    for (Eigen::Index i = 0; i < rest_.V.rows(); ++i) {
      const Eigen::Vector3d v = rest_.V.row(i).transpose();
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      for (int j = 0; j < kJoints; ++j) {
        const double w = weights_(i, j);
        if (w != 0.0) acc += w * (A[j] * v + b[j]);
      }
      out.row(i) = acc.transpose();
    }
    return out;
  }

  // A mild, asymmetric re-pose scaled by `amount` (1: arms ~0.35 rad, a knee, the head).
  Vertices example_pose(double amount) const {
    Eigen::Matrix<double, kJoints, 3> r = Eigen::Matrix<double, kJoints, 3>::Zero();
    r.row(18) << 0, 0, 0.35 * amount;   // LeftArm raised (about +Z, towards +Y)
    r.row(25) << 0.2 * amount, 0, -0.15 * amount;  // RightArm forward and slightly up
    r.row(19) << 0, 0, 0.3 * amount;    // LeftForeArm
    r.row(7) << -0.25 * amount, 0, 0;   // RightUpLeg forward
    r.row(8) << 0.3 * amount, 0, 0;     // RightLeg knee
    r.row(16) << 0, 0.25 * amount, 0;   // Head turned
    return pose(r, Eigen::Vector3d::Zero());
  }

  // The topology `name` ("template_low" or "alt/female_generic", ...) carried on posed
  // template vertices x through its binding (README "Other topologies and the binding").
  Mesh bind(const std::string& name, const Vertices& x) const {
    Mesh m = read_mesh(dir_ + "/" + name + ".obj");
    const auto faces = read_npy(dir_ + "/" + name + "_binding_faces.npy").matrix();
    const auto bary = read_npy(dir_ + "/" + name + "_binding_bary.npy").matrix();
    const auto offset = read_npy(dir_ + "/" + name + "_binding_offset.npy").matrix();
    for (Eigen::Index p = 0; p < m.V.rows(); ++p) {
      const int f = static_cast<int>(faces(p, 0));
      const Eigen::Vector3d x0 = x.row(rest_.F(f, 0)).transpose();
      const Eigen::Vector3d x1 = x.row(rest_.F(f, 1)).transpose();
      const Eigen::Vector3d x2 = x.row(rest_.F(f, 2)).transpose();
      const Eigen::Vector3d n = (x1 - x0).cross(x2 - x0).normalized();
      m.V.row(p) = (bary(p, 0) * x0 + bary(p, 1) * x1 + bary(p, 2) * x2 + offset(p, 0) * n).transpose();
    }
    return m;
  }

 private:
  std::string dir_;
  Mesh rest_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> weights_, joints_;
};

}  // namespace baresa::match_test
