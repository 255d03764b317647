#include <baresa/varifold/face_samples.hpp>
#include <doctest/doctest.h>

#include "varifold/varifold_test_meshes.hpp"

using namespace baresa;

TEST_CASE("face_samples: centroid, unit normal and area of a triangle; zero-area face") {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 2, 0, 0, 0, 3, 0, 1, 0, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 1, 3;  // second face degenerate (collinear)
  const FaceSamples s = face_samples(m);
  CHECK(s.areas[0] == doctest::Approx(3.0));
  CHECK(s.centers(0, 0) == doctest::Approx(2.0 / 3.0));
  CHECK(s.centers(0, 1) == doctest::Approx(1.0));
  CHECK(s.normals(0, 2) == doctest::Approx(1.0));
  CHECK(s.areas[1] == 0.0);
  CHECK(s.normals.row(1).norm() == 0.0);
}

TEST_CASE("face_samples_pullback agrees with central differences") {
  const Mesh m = test::jitter(test::icosphere(1), 0.05, 3);
  const Eigen::Index nf = m.num_faces();
  // E = Σ_f u_f·c_f + v_f·n_f + w_f a_f with fixed random u, v, w.
  FacePoints u = FacePoints::Random(nf, 3), v = FacePoints::Random(nf, 3);
  Eigen::VectorXd w = Eigen::VectorXd::Random(nf);
  auto energy = [&](const Mesh& q) {
    const FaceSamples s = face_samples(q);
    return (u.array() * s.centers.array()).sum() + (v.array() * s.normals.array()).sum() +
           w.dot(s.areas);
  };
  const Vertices g = face_samples_pullback(m, u, v, w);
  const double h = 1e-6;
  double max_err = 0.0, max_g = 0.0;
  for (Eigen::Index i = 0; i < m.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) {
      Mesh p = m, q = m;
      p.V(i, k) += h;
      q.V(i, k) -= h;
      const double fd = (energy(p) - energy(q)) / (2 * h);
      max_err = std::max(max_err, std::abs(fd - g(i, k)));
      max_g = std::max(max_g, std::abs(g(i, k)));
    }
  CHECK(max_err < 1e-6 * max_g);
}
