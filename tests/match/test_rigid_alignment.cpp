// Rigid pre-alignment: the quaternion chain rule, the initial rotations, and recovery of a
// known motion (including a half turn that only the multi-start finds).
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/rigid_alignment.hpp>

#include "match/mannequin_fixture.hpp"
#include "match/match_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;

TEST_CASE("initial rotations and similarity transforms") {
  for (int n : {1, 4, 24}) {
    const auto r = initial_rotations(n);
    REQUIRE(static_cast<int>(r.size()) == n);
    CHECK(r[0].isIdentity());
    for (const auto& m : r) {
      CHECK((m * m.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-14);
      CHECK(m.determinant() == doctest::Approx(1.0));
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) CHECK((r[i] - r[j]).norm() > 0.5);
  }
  CHECK_THROWS_AS(initial_rotations(3), InputError);

  SimilarityTransform t;
  t.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation << 0.1, -0.2, 0.3;
  t.scale = 1.3;
  Vertices V = Vertices::Random(10, 3);
  CHECK((t.inverse().apply(t.apply(V)) - V).norm() < 1e-12);
}

namespace {

// Moves S by a known similarity g and checks that rigid_align(S, g S) undoes it.
RigidAlignmentResult check_recovery(const Mesh& S, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                    bool with_scale, double s) {
  SimilarityTransform g;  // moves the target away from the source
  g.rotation = R;
  g.translation = t;
  g.scale = s;
  Mesh T{g.apply(S.V), S.F};
  RigidAlignmentOptions o;
  o.scale = with_scale;
  o.compute = ComputeOptions{Backend::OpenCL, Precision::Float32, ""};
  const RigidAlignmentResult r = rigid_align(S, T, o);
  // target_to_source should undo g: the aligned target lies on the source.
  const Vertices back = r.target_to_source.apply(T.V);
  const double err = (back - S.V).rowwise().norm().maxCoeff();
  const double err_before = (T.V - S.V).rowwise().norm().maxCoeff();
  MESSAGE("alignment: max vertex error " << err_before << " -> " << err << " m, D/<T,T> "
                                         << r.distance_before << " -> " << r.distance_after
                                         << ", start " << r.best_start);
  CHECK(err < 5e-3);
  CHECK(r.distance_after < 1e-3 * r.distance_before);
  CHECK((r.target_to_source.rotation * R - Eigen::Matrix3d::Identity()).norm() < 5e-3);
  if (with_scale) CHECK(r.target_to_source.scale == doctest::Approx(1.0 / s).epsilon(5e-3));
  else CHECK(r.target_to_source.scale == 1.0);
  return r;
}

const Eigen::Matrix3d& small_rotation() {
  static const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.25, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  return r;
}

// Facing backwards (a half turn about the vertical axis plus a tilt): only a start near the
// half turn about y reaches it.
Eigen::Matrix3d turned_rotation() {
  return Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitY()).toRotationMatrix() * small_rotation();
}

}  // namespace

TEST_CASE("rigid_align recovers a rotation + translation (and a half turn via multi-start)") {
  if (!baresa::test::have_makehuman()) return;
  set_progress_enabled(false);
  const match_test::MakeHumanPoser poser(baresa::test::makehuman_dir());
  const Mesh S = poser.bind("template_low", poser.rest().V);
  check_recovery(S, small_rotation(), Eigen::Vector3d(0.1, 0.05, -0.2), false, 1.0);
  const RigidAlignmentResult r =
      check_recovery(S, turned_rotation(), Eigen::Vector3d(-0.3, 0.0, 0.1), true, 1.1);
  CHECK(r.best_start == 2);
}

TEST_CASE("rigid_align on the built-in mannequin: rotation + translation, half turn with scale") {
  set_progress_enabled(false);
  const Mesh S = match_test::mannequin_posed("knees", 6);  // slightly bent: no mirror symmetry front/back
  check_recovery(S, small_rotation(), Eigen::Vector3d(0.1, 0.05, -0.2), false, 1.0);
  const RigidAlignmentResult r =
      check_recovery(S, turned_rotation(), Eigen::Vector3d(-0.3, 0.0, 0.1), true, 1.1);
  CHECK(r.best_start == 2);
}

TEST_CASE("rigid motion objective gradient agrees with central differences") {
  Mesh S = match_test::icosphere(1, 0.4);
  S.V.col(0) *= 1.5;  // no symmetry about the rotation axes
  S.V.col(1) *= 0.7;
  Mesh T = match_test::icosphere(2, 0.4);
  T.V.col(2) *= 1.3;
  VarifoldOptions vo;
  vo.sigma = 0.3;
  vo.kernel = OrientationKernel::Current;
  vo.compute = ComputeOptions{Backend::Reference, Precision::Float64, ""};
  const VarifoldKernel kernel(vo);
  const auto t = kernel.prepare_target(T);
  const Eigen::Vector3d cS(0.01, -0.02, 0.03), cT(0.05, 0.0, -0.01);
  for (int size : {7, 8}) {
    Eigen::VectorXd p(size);
    p.head<7>() << 0.9, 0.2, -0.3, 0.1, 0.05, -0.04, 0.02;
    if (size == 8) p[7] = 0.1;
    Eigen::VectorXd g;
    rigid_motion_objective(kernel, *t, S, cS, cT, p, &g);
    REQUIRE(g.size() == size);
    const double h = 1e-6;
    for (int k = 0; k < size; ++k) {
      Eigen::VectorXd a = p, b = p;
      a[k] += h;
      b[k] -= h;
      const double fd = (rigid_motion_objective(kernel, *t, S, cS, cT, a, nullptr) -
                         rigid_motion_objective(kernel, *t, S, cS, cT, b, nullptr)) / (2 * h);
      INFO("parameter " << k << " of " << size);
      CHECK(std::abs(fd - g[k]) <= 1e-6 * std::max(1.0, g.cwiseAbs().maxCoeff()));
    }
    // The quaternion's scale does not matter: the gradient is orthogonal to q.
    CHECK(std::abs(g.head<4>().dot(p.head<4>())) < 1e-9);
    // The gradient with respect to the source's vertices at fixed centres (the search's pose
    // fit chains it through the bases), every coordinate of a few vertices.
    Vertices gv;
    Eigen::VectorXd unused;
    rigid_motion_objective(kernel, *t, S, cS, cT, p, &unused, &gv);
    REQUIRE(gv.rows() == S.V.rows());
    for (int i : {0, 5, static_cast<int>(S.V.rows()) - 1})
      for (int c = 0; c < 3; ++c) {
        Mesh a = S, b = S;
        a.V(i, c) += h;
        b.V(i, c) -= h;
        const double fd = (rigid_motion_objective(kernel, *t, a, cS, cT, p, nullptr) -
                           rigid_motion_objective(kernel, *t, b, cS, cT, p, nullptr)) / (2 * h);
        INFO("vertex " << i << " coordinate " << c << " of " << size << " parameters");
        CHECK(std::abs(fd - gv(i, c)) <= 1e-6 * std::max(1.0, gv.cwiseAbs().maxCoeff()));
        CHECK(std::abs(gv(i, c)) > 0);
      }
  }
}

TEST_CASE("rigid_align with scale recovers a millimetre copy (1000x) of the body") {
  set_progress_enabled(false);
  const Mesh S = match_test::mannequin_posed("knees", 6);
  check_recovery(S, small_rotation(), Eigen::Vector3d(0.1, 0.05, -0.2), true, 1000.0);
}

TEST_CASE("rigid_align with scale refuses a fit far from the size ratio") {
  set_progress_enabled(false);
  const Mesh S = match_test::mannequin_posed("knees", 6);
  // A target whose bounding box is inflated by one far-away triangle: the body inside is the
  // source's size, the diagonal 20x; the scale the fit reaches is far from the ratio.
  Mesh T = S;
  const Eigen::Index n = T.V.rows();
  T.V.conservativeResize(n + 3, 3);
  T.V.row(n) << 40.0, 0.0, 0.0;
  T.V.row(n + 1) << 40.0, 1e-3, 0.0;
  T.V.row(n + 2) << 40.0, 0.0, 1e-3;
  T.F.conservativeResize(T.F.rows() + 1, 3);
  T.F.row(T.F.rows() - 1) << int(n), int(n + 1), int(n + 2);
  RigidAlignmentOptions o;
  o.scale = true;
  o.compute = ComputeOptions{Backend::OpenCL, Precision::Float32, ""};
  CHECK_THROWS_WITH_AS(rigid_align(S, T, o), doctest::Contains("times the source's size"), InputError);
}

TEST_CASE("rigid_align with scale refuses a fit whose data term did not fall") {
  set_progress_enabled(false);
  const Mesh S = match_test::mannequin_posed("knees", 6);
  // A millimetre copy turned inside out (every face reversed): under the oriented kernel no
  // motion overlaps it, the fit can only shrink the source towards a relative distance of 1,
  // and the scale it ends at means nothing. Refused, never returned.
  Mesh T{(1000.0 * S.V).eval(), S.F};
  T.F.col(1).swap(T.F.col(2));
  RigidAlignmentOptions o;
  o.scale = true;
  o.compute = ComputeOptions{Backend::OpenCL, Precision::Float32, ""};
  CHECK_THROWS_WITH_AS(rigid_align(S, T, o), doctest::Contains("did not fit"), InputError);
  // The same copy the right way out is fitted (the data term falls to nearly 0).
  T.F = S.F;
  const RigidAlignmentResult r = rigid_align(S, T, o);
  CHECK(r.distance_after < 1e-2 * r.distance_before);
  CHECK(r.target_to_source.scale == doctest::Approx(1e-3).epsilon(5e-3));
}
