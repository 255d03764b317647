// docs/theory.md §2 properties of the split H2 metric and §3 path identities, on the reference.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/h2/h2_reference.hpp>
#include <baresa/h2/mesh_connectivity.hpp>

#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;
using baresa::test::have_makehuman;

namespace {

void check_terms_close(const H2Terms& a, const H2Terms& b, double rel) {
  const double scale = std::max(std::abs(a.total()), std::abs(b.total()));
  for (int i = 0; i < 6; ++i) {
    INFO("term " << i << ": " << term(a, i) << " vs " << term(b, i));
    CHECK(std::abs(term(a, i) - term(b, i)) <= rel * std::max(std::abs(term(a, i)), 1e-3 * scale));
  }
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> d(0, 1);
  Eigen::Quaterniond q(d(rng), d(rng), d(rng), d(rng));
  return q.normalized().toRotationMatrix();
}

}  // namespace

TEST_CASE("h2 reference: literal formulas and the polynomial adjoint form agree") {
  const Mesh m = lumpy_sphere(2);
  const auto inc = vertex_face_incidence(m.F, m.V.rows());
  std::mt19937 rng(1);
  for (const auto& p : parameter_sets()) {
    const Vertices h = random_field(m.V.rows(), rng, 0.3);
    const H2Terms lit = h2ref::terms(m.F, inc, p, m.V, h, h);
    H2Terms poly;
    const double e = h2ref::energy_and_gradients(m.F, inc, p, m.V, h, &poly, nullptr, nullptr);
    check_terms_close(lit, poly, 1e-11);
    CHECK(e == doctest::Approx(lit.total()).epsilon(1e-11));
  }
}

TEST_CASE("h2 property 1: rigid invariance") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(2);
  const H2Metric G(m.F, m.V.rows(), H2Parameters{}, kRef);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::RowVector3d t(3.0 * trial - 2.0, 0.5, -7.0);
    const Vertices h = random_field(m.V.rows(), rng), k = random_field(m.V.rows(), rng);
    const Vertices Rq = (m.V * R.transpose()).rowwise() + t;
    const Vertices Rh = h * R.transpose(), Rk = k * R.transpose();
    check_terms_close(G.terms(Rq, Rh, Rk), G.terms(m.V, h, k), 1e-9);
  }
}

TEST_CASE("h2 property 2: relabelling invariance (vertex permutation, cyclic face rotation)") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(3);
  const Eigen::Index n = m.V.rows();
  const Vertices h = random_field(n, rng), k = random_field(n, rng);
  const H2Metric G(m.F, n, H2Parameters{}, kRef);
  const H2Terms base = G.terms(m.V, h, k);

  std::vector<int> perm(n);  // new index of old vertex i
  for (int i = 0; i < n; ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  Vertices pq(n, 3), ph(n, 3), pk(n, 3);
  for (int i = 0; i < n; ++i) {
    pq.row(perm[i]) = m.V.row(i);
    ph.row(perm[i]) = h.row(i);
    pk.row(perm[i]) = k.row(i);
  }
  Faces pF = m.F;
  for (Eigen::Index f = 0; f < pF.rows(); ++f)
    for (int c = 0; c < 3; ++c) pF(f, c) = perm[m.F(f, c)];
  check_terms_close(H2Metric(pF, n, H2Parameters{}, kRef).terms(pq, ph, pk), base, 1e-10);

  Faces rF = m.F;  // rotate each face's indices by a face-dependent amount
  for (Eigen::Index f = 0; f < rF.rows(); ++f)
    for (int c = 0; c < 3; ++c) rF(f, c) = m.F(f, (c + f) % 3);
  check_terms_close(H2Metric(rF, n, H2Parameters{}, kRef).terms(m.V, h, k), base, 1e-10);

  Faces sF = m.F;  // reorder the faces themselves
  std::vector<int> order(sF.rows());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i = 0; i < order.size(); ++i) sF.row(i) = m.F.row(order[i]);
  check_terms_close(H2Metric(sF, n, H2Parameters{}, kRef).terms(m.V, h, k), base, 1e-10);
}

TEST_CASE("h2 property 3: a translation costs a0 |v|^2 Area exactly") {
  const Mesh m = lumpy_sphere(2);
  const H2Parameters p{2.5, 1000, 100, 1, 1, 1};
  const H2Metric G(m.F, m.V.rows(), p, kRef);
  const Eigen::RowVector3d v(0.3, -1.2, 0.7);
  const Vertices h = Eigen::VectorXd::Ones(m.V.rows()) * v;
  const H2Terms t = G.terms(m.V, h, h);
  CHECK(t.a0 == doctest::Approx(p.a0 * v.squaredNorm() * total_area(m)).epsilon(1e-12));
  for (int i = 1; i < 6; ++i) CHECK(std::abs(term(t, i)) <= 1e-20);
}

TEST_CASE("h2 property 4: scaling about a point is pure stretch with density 2 s^2") {
  for (const Mesh& m : {lumpy_sphere(2), body_low()}) {
    if (m.V.rows() == 0) {
      have_makehuman();
      continue;
    }
    const double s = 0.37;
    const Eigen::RowVector3d p(0.1, 0.2, -0.3);
    const Vertices h = s * (m.V.rowwise() - p);
    const H2Terms t =
        H2Metric(m.F, m.V.rows(), H2Parameters{0, 1, 1, 1, 1, 0}, kRef).terms(m.V, h, h);
    const double stretch = 2 * s * s * total_area(m);
    CHECK(t.b1 == doctest::Approx(stretch).epsilon(1e-12));
    CHECK(std::abs(t.a1) <= 1e-12 * stretch);
    CHECK(std::abs(t.c1) <= 1e-12 * stretch);
    CHECK(std::abs(t.d1) <= 1e-12 * stretch);
  }
}

TEST_CASE("h2 property 5: symmetric, bilinear, positive semi-definite; definite when a0 > 0") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(5);
  const Eigen::Index n = m.V.rows();
  for (const auto& p : parameter_sets()) {
    const H2Metric G(m.F, n, p, kRef);
    const Vertices h = random_field(n, rng), k = random_field(n, rng), l = random_field(n, rng);
    check_terms_close(G.terms(m.V, h, k), G.terms(m.V, k, h), 1e-12);
    const double lin = G.inner(m.V, h, 2.0 * k - 0.5 * l);
    CHECK(lin == doctest::Approx(2.0 * G.inner(m.V, h, k) - 0.5 * G.inner(m.V, h, l)).epsilon(1e-10));
    // Each weighted term of a random field is positive; a zero weight gives exactly zero.
    const H2Terms hh = G.terms(m.V, h, h);
    const double w[6] = {p.a0, p.a1, p.b1, p.c1, p.d1, p.a2};
    for (int i = 0; i < 6; ++i) {
      if (w[i] > 0) CHECK(term(hh, i) > 0);
      else CHECK(term(hh, i) == 0.0);
    }
  }
  // Gram matrix of G on a 12-vertex icosahedron: eigenvalues >= 0, all > 0 once a0 > 0.
  // The six rigid motions (three translations, three infinitesimal rotations ω × q) are in
  // the kernel of shear and stretch alone; the icosahedron is infinitesimally rigid, so the
  // kernel is exactly those six. Bending, rotation and a2 charge rotations (a curved surface
  // turns its normals): with a0 = 0 and the other defaults only the translations remain.
  const Mesh ico = lumpy_sphere(0);
  const Eigen::Index d = 3 * ico.V.rows();
  std::vector<Vertices> rigid;
  for (int c = 0; c < 3; ++c) {
    Vertices t = Vertices::Zero(ico.V.rows(), 3);
    t.col(c).setOnes();
    rigid.push_back(t);
    Vertices r(ico.V.rows(), 3);
    for (Eigen::Index i = 0; i < r.rows(); ++i)
      r.row(i) = Eigen::Vector3d::Unit(c).cross(Eigen::Vector3d(ico.V.row(i))).transpose();
    rigid.push_back(r);
  }
  struct Kernel {
    H2Parameters p;
    int dim;  // expected dimension of the kernel
  };
  for (const Kernel& K : {Kernel{{0, 1000, 100, 0, 0, 0}, 6}, Kernel{{0, 1000, 100, 1, 1, 1}, 3},
                          Kernel{H2Parameters{}, 0}}) {
    const H2Parameters& p = K.p;
    const H2Metric G(ico.F, ico.V.rows(), p, kRef);
    Eigen::MatrixXd gram(d, d);
    for (Eigen::Index a = 0; a < d; ++a) {
      Vertices ea = Vertices::Zero(ico.V.rows(), 3);
      ea(a / 3, a % 3) = 1;
      for (Eigen::Index b = 0; b <= a; ++b) {
        Vertices eb = Vertices::Zero(ico.V.rows(), 3);
        eb(b / 3, b % 3) = 1;
        gram(a, b) = gram(b, a) = G.inner(ico.V, ea, eb);
      }
    }
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(gram).eigenvalues();
    INFO("a0 = " << p.a0 << ", c1 = " << p.c1 << ": smallest eigenvalues " << ev.head(7).transpose());
    const double big = ev.maxCoeff();
    CHECK(ev.minCoeff() >= -1e-9 * big);
    if (K.dim > 0) CHECK(ev(K.dim - 1) <= 1e-9 * big);
    CHECK(ev(K.dim) > 1e-6 * big);
    // Each rigid motion: G(h, h) = 0 exactly where it lies in the kernel, > 0 otherwise.
    for (int r = 0; r < 6; ++r) {
      const bool translation = r % 2 == 0;
      const double e = G.inner(ico.V, rigid[r], rigid[r]);
      INFO("rigid motion " << r << " (" << (translation ? "translation" : "rotation") << "): " << e);
      if (K.dim == 6 || (K.dim == 3 && translation)) CHECK(std::abs(e) <= 1e-9 * big);
      else CHECK(e > 1e-6 * big);
    }
  }
}

TEST_CASE("h2 path: constant path, reversal, straight translation") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(6);
  const H2Metric G(m.F, m.V.rows(), H2Parameters{}, kRef);
  CHECK(G.path_energy({m.V, m.V, m.V}) == 0.0);

  std::vector<Vertices> path = {m.V};
  for (int i = 0; i < 4; ++i) path.push_back(path.back() + smooth_field(m.V, rng, 0.05));
  H2Terms fwd_t, rev_t;
  const double fwd = G.path_energy(path, nullptr, &fwd_t);
  CHECK(fwd > 0);
  CHECK(fwd_t.total() == doctest::Approx(fwd).epsilon(1e-14));
  std::vector<Vertices> rev(path.rbegin(), path.rend());
  const double bwd = G.path_energy(rev, nullptr, &rev_t);
  CHECK(bwd == doctest::Approx(fwd).epsilon(1e-12));
  check_terms_close(fwd_t, rev_t, 1e-11);

  const Eigen::RowVector3d v(0.2, 0.1, -0.4);
  for (int N : {2, 3, 6}) {
    std::vector<Vertices> tr;
    for (int i = 0; i < N; ++i) tr.push_back(m.V.rowwise() + (double(i) / (N - 1)) * v);
    H2Terms t;
    const double e = G.path_energy(tr, nullptr, &t);
    CHECK(e == doctest::Approx(v.squaredNorm() * total_area(m)).epsilon(1e-10));
    CHECK(t.a0 == doctest::Approx(e).epsilon(1e-10));
  }
}

TEST_CASE("h2 path: time factor N-1 and midpoint rule") {
  const Mesh m = lumpy_sphere(1);
  std::mt19937 rng(8);
  const H2Metric G(m.F, m.V.rows(), H2Parameters{}, kRef);
  const Vertices q1 = m.V + smooth_field(m.V, rng, 0.1), q2 = q1 + smooth_field(m.V, rng, 0.1);
  const double expect = 2.0 * (G.inner(0.5 * (m.V + q1), q1 - m.V, q1 - m.V) +
                               G.inner(0.5 * (q1 + q2), q2 - q1, q2 - q1));
  CHECK(G.path_energy({m.V, q1, q2}) == doctest::Approx(expect).epsilon(1e-12));
}
