#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/synth/isosurface.hpp>
#include <baresa/synth/mannequin.hpp>
#include <map>
#include <set>

#include "synth/synth_test_util.hpp"

using namespace baresa;
using namespace baresa::synth;
using baresa::test::test_mannequin;

namespace {
double stature(const Vertices& V) { return V.col(1).maxCoeff() - V.col(1).minCoeff(); }
Eigen::VectorXd unit(int K, int k, double v) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(K);
  c[k] = v;
  return c;
}
}  // namespace

TEST_CASE("marching tetrahedra of a sphere is a closed outward manifold near the sphere") {
  const ScalarField f = [](const Eigen::Vector3d& x) { return x.norm() - 0.3; };
  const Mesh m = marching_tetrahedra(f, Eigen::Vector3d::Constant(-0.35), Eigen::Vector3d::Constant(0.35), 0.03, 1.0);
  CHECK(test::closed_manifold_outward(m));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) CHECK(std::abs(m.V.row(i).norm() - 0.3) < 0.03);
  Mesh d = decimate(m, m.V.rows() / 3, f);
  relax(d, f, 3);
  CHECK(d.V.rows() == m.V.rows() / 3);
  CHECK(test::closed_manifold_outward(d));
  double worst = 0;
  for (Eigen::Index i = 0; i < d.V.rows(); ++i) worst = std::max(worst, std::abs(d.V.row(i).norm() - 0.3));
  CHECK(worst < 1e-6);
  CHECK_THROWS_AS(marching_tetrahedra(f, Eigen::Vector3d::Constant(-0.1), Eigen::Vector3d::Constant(0.1), 0.03), InputError);
}

TEST_CASE("mannequin: one closed, manifold, outward mesh of the requested size on its implicit surface") {
  const BodyModel& m = test_mannequin();
  CHECK(m.rest.V.rows() == 2500);
  CHECK(test::closed_manifold_outward(m.rest));
  const MeshReport r = report(m.rest);
  CHECK(r.signed_volume > 0.045);  // an adult body is about 0.06-0.08 m^3
  CHECK(r.signed_volume < 0.09);
  // Human proportions: stature, arm span of the A-pose, feet on the floor, facing +Z (nose).
  CHECK(stature(m.rest.V) == doctest::Approx(1.71).epsilon(0.03));
  CHECK(std::abs(m.rest.V.col(1).minCoeff()) < 0.005);
  CHECK(m.rest.V.col(2).maxCoeff() > 0.12);  // the nose and the toes point to +Z
  double worst = 0;
  for (Eigen::Index i = 0; i < m.rest.V.rows(); ++i)
    worst = std::max(worst, std::abs(mannequin_implicit(m.rest.V.row(i).transpose())));
  CHECK(worst < 1e-4);
  // Every face normal points outward: along the implicit's gradient.
  int against = 0;
  for (Eigen::Index f = 0; f < m.rest.F.rows(); ++f) {
    const Eigen::Vector3d a = m.rest.V.row(m.rest.F(f, 0)), b = m.rest.V.row(m.rest.F(f, 1)), c = m.rest.V.row(m.rest.F(f, 2));
    const Eigen::Vector3d g = field_gradient([](const Eigen::Vector3d& x) { return mannequin_implicit(x); }, (a + b + c) / 3);
    if ((b - a).cross(c - a).dot(g) <= 0) {
      ++against;
      MESSAGE("face " << f << " at " << ((a + b + c) / 3).transpose() << " faces inwards");
    }
  }
  // At 2.5k vertices a mitten tip is only a few triangles across, where a face's centroid may
  // sit nearer the hand's other side: allow one face in a thousand.
  CHECK(against <= m.rest.F.rows() / 1000);
}

TEST_CASE("mannequin: other resolutions stay closed manifolds; construction is deterministic") {
  const BodyModel a = make_mannequin({1200});
  CHECK(a.rest.V.rows() == 1200);
  CHECK(test::closed_manifold_outward(a.rest));
  const BodyModel b = make_mannequin({1200});
  CHECK((a.rest.V - b.rest.V).cwiseAbs().maxCoeff() == 0.0);
  CHECK((a.rest.F - b.rest.F).cwiseAbs().maxCoeff() == 0);
  CHECK((a.shape_basis - b.shape_basis).cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_AS(make_mannequin({10}), InputError);
}

TEST_CASE("mannequin skeleton: >= 15 joints, parents first, joints inside the body for varied shapes") {
  const BodyModel& m = test_mannequin();
  CHECK(m.num_joints() >= 15);
  CHECK(m.num_shapes() >= 8);
  for (int j = 0; j < m.num_joints(); ++j) CHECK(m.skeleton.parents[j] < j);
  for (const char* n : {"pelvis", "head", "l_wrist", "r_wrist", "l_ankle", "r_ankle", "l_knee", "neck"}) CHECK(m.skeleton.find(n) >= 0);
  std::vector<Eigen::VectorXd> shapes = {Eigen::VectorXd::Zero(m.num_shapes())};
  for (int k = 0; k < m.num_shapes(); ++k) shapes.push_back(unit(m.num_shapes(), k, 2.0)), shapes.push_back(unit(m.num_shapes(), k, -2.0));
  for (const auto& c : shapes) {
    const Mesh body{m.shaped_vertices(c), m.rest.F};
    const JointArray J = m.shaped_joints(c);
    for (int j = 0; j < m.num_joints(); ++j) {
      INFO("joint " << m.skeleton.names[j] << " shape " << c.transpose());
      CHECK(test::winding_number(body, J.row(j).transpose()) > 0.5);
    }
  }
}

TEST_CASE("mannequin weights: rows sum to 1, at most 4 bones, and they vary smoothly") {
  const BodyModel& m = test_mannequin();
  m.check();
  for (Eigen::Index i = 0; i < m.weights.rows(); ++i) {
    double s = 0;
    int n = 0;
    for (SkinWeights::InnerIterator it(m.weights, i); it; ++it) s += it.value(), ++n;
    CHECK(n <= 4);
    CHECK(std::abs(s - 1.0) < 1e-12);
  }
  // Neighbouring vertices have close weights (no hard seams): max |w_i - w_j| over edges.
  const Eigen::MatrixXd W(m.weights);
  double worst = 0;
  int steep = 0;
  for (Eigen::Index f = 0; f < m.rest.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const double d = (W.row(m.rest.F(f, c)) - W.row(m.rest.F(f, (c + 1) % 3))).cwiseAbs().maxCoeff();
      worst = std::max(worst, d);
      steep += d > 0.5 ? 1 : 0;
    }
  MESSAGE("largest weight jump along an edge " << worst << ", edges with a jump > 0.5: " << steep);
  CHECK(steep < m.rest.F.rows() / 100);
  // The top of the head follows the head, the tip of a hand the hand, a sole the foot.
  Eigen::Index top = 0, tip = 0, sole = 0;
  m.rest.V.col(0).maxCoeff(&tip);
  m.rest.V.col(1).minCoeff(&sole);
  CHECK(W(tip, m.skeleton.index("l_wrist")) > 0.99);
  CHECK(W(sole, m.skeleton.index(m.rest.V(sole, 0) > 0 ? "l_ankle" : "r_ankle")) > 0.99);
  m.rest.V.col(1).maxCoeff(&top);
  CHECK(W(top, m.skeleton.index("head")) > 0.99);
}

TEST_CASE("zero rotations reproduce the shaped rest mesh exactly") {
  const BodyModel& m = test_mannequin();
  Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(m.num_shapes(), -1.5, 1.5);
  const PosedBody p = pose_body(m, c, rest_pose(m.num_joints()));
  CHECK((p.mesh.V - m.shaped_vertices(c)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((p.joints - m.shaped_joints(c)).cwiseAbs().maxCoeff() == 0.0);
  // A pure root translation moves everything rigidly.
  Pose t = rest_pose(m.num_joints());
  t.translation = Eigen::Vector3d(0.1, -0.2, 0.3);
  const PosedBody q = pose_body(m, c, t);
  CHECK((q.mesh.V.rowwise() - t.translation.transpose() - m.shaped_vertices(c)).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("mannequin shape parameters change stature, limbs, girths and belly plausibly") {
  const BodyModel& m = test_mannequin();
  const int K = m.num_shapes();
  auto idx = [&](const std::string& n) {
    for (int k = 0; k < K; ++k)
      if (m.shape_names[k] == n) return k;
    FAIL("no shape " << n);
    return -1;
  };
  auto body = [&](const std::string& n, double v) { return m.shaped_vertices(unit(K, idx(n), v)); };
  auto joints = [&](const std::string& n, double v) { return m.shaped_joints(unit(K, idx(n), v)); };
  auto volume = [&](const Vertices& V) { return report(Mesh{V, m.rest.F}).signed_volume; };
  const double s0 = stature(m.rest.V);
  // +1 sd of stature adds 6-10 cm; +-2 sd stays within 1.5 .. 1.95 m.
  CHECK(stature(body("stature", 1)) - s0 == doctest::Approx(0.08).epsilon(0.25));
  CHECK(stature(body("stature", -2)) > 1.5);
  CHECK(stature(body("stature", 2)) < 1.95);
  for (int k = 0; k < K; ++k) CHECK(std::abs(m.shaped_vertices(unit(K, k, 2.0)).col(1).minCoeff()) < 0.005);  // on the floor
  const int lw = m.skeleton.index("l_wrist"), ls = m.skeleton.index("l_shoulder"), lh = m.skeleton.index("l_hip"),
            la = m.skeleton.index("l_ankle"), rs = m.skeleton.index("r_shoulder");
  auto dist = [](const JointArray& J, int a, int b) { return (J.row(a) - J.row(b)).norm(); };
  CHECK(dist(joints("arm_length", 1), lw, ls) - dist(m.skeleton.rest_joints, lw, ls) == doctest::Approx(0.03));
  CHECK(dist(joints("leg_length", 1), lh, la) > dist(m.skeleton.rest_joints, lh, la) + 0.025);
  CHECK(dist(joints("shoulder_width", 1), ls, rs) == doctest::Approx(dist(m.skeleton.rest_joints, ls, rs) + 0.025));
  CHECK(stature(body("leg_length", 1)) > s0 + 0.02);
  // Girths and belly add volume; the belly protrudes forwards.
  const double v0 = volume(m.rest.V);
  for (const std::string g : {"arm_girth", "leg_girth", "torso_girth", "belly"}) {
    INFO(g);
    CHECK(volume(body(g, 1)) > v0 * 1.005);
    CHECK(volume(body(g, -1)) < v0 * 0.995);
  }
  auto belly_front = [&](const Vertices& V) {
    double z = -1;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (V(i, 1) > 1.0 && V(i, 1) < 1.15 && std::abs(V(i, 0)) < 0.1) z = std::max(z, V(i, 2));
    return z;
  };
  CHECK(belly_front(body("belly", 2)) > belly_front(m.rest.V) + 0.03);
  // The basis keeps the shaped surface on the changed implicit to first order.
  const Eigen::VectorXd c = unit(K, idx("torso_girth"), 0.3);
  const Vertices V = m.shaped_vertices(c);
  double worst = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) worst = std::max(worst, std::abs(mannequin_implicit(V.row(i).transpose(), c)));
  CHECK(worst < 0.004);
  // Random plausible bodies stay closed with positive volume.
  for (int s = 0; s < 5; ++s) {
    const Eigen::VectorXd r = Eigen::VectorXd::Random(K) * 2.0;
    const Mesh b{m.shaped_vertices(r), m.rest.F};
    CHECK(test::closed_manifold_outward(b));
  }
}

TEST_CASE("every mannequin motion yields finite, closed, grounded meshes") {
  const BodyModel& m = test_mannequin();
  const Eigen::VectorXd c = Eigen::VectorXd::Zero(m.num_shapes());
  CHECK(mannequin_motion_names().size() == 8);
  const double v0 = report(m.rest).signed_volume;
  for (const auto& name : mannequin_motion_names()) {
    INFO(name);
    const Motion mo = mannequin_motion(m, name);
    CHECK(mo.num_frames() == static_cast<int>(std::lround(60 * mannequin_motion_duration(name))));
    CHECK(mo.fps == 60.0);
    double lowest = 1e9, highest_floor = -1e9, max_step = 0;
    for (int f = 0; f < mo.num_frames(); f += 3) {
      const PosedBody p = pose_body(m, c, mo.frames[f]);
      REQUIRE(p.mesh.V.allFinite());
      // Skinning moves vertices only (edge counts cannot change): no collapsed face, volume kept.
      const MeshReport r = report(p.mesh);
      CHECK(r.zero_area_faces == 0);
      CHECK(r.signed_volume == doctest::Approx(v0).epsilon(0.06));  // LBS keeps the volume roughly
      lowest = std::min(lowest, p.mesh.V.col(1).minCoeff());
      highest_floor = std::max(highest_floor, p.mesh.V.col(1).minCoeff());
      if (f + 1 < mo.num_frames())
        max_step = std::max(max_step, (mo.frames[f + 1].rotations - mo.frames[f].rotations).cwiseAbs().maxCoeff());
    }
    CHECK(lowest > -0.02);         // nothing sinks into the floor
    CHECK(highest_floor < 0.12);   // hops are small
    CHECK(max_step < 0.35);        // smooth at 60 fps (radians per frame)
    // The motion actually moves something.
    double motion_range = 0;
    for (const auto& fr : mo.frames) motion_range = std::max(motion_range, fr.rotations.cwiseAbs().maxCoeff());
    CHECK(motion_range > 0.2);
    if (name == "hips") {  // leg IK keeps the feet planted
      double drift = 0;
      const int la = m.skeleton.index("l_ankle"), ra = m.skeleton.index("r_ankle");
      for (int f = 0; f < mo.num_frames(); f += 5) {
        const PosedBody p = pose_body(m, c, mo.frames[f]);
        drift = std::max({drift, (p.joints.row(la) - m.skeleton.rest_joints.row(la)).norm(),
                          (p.joints.row(ra) - m.skeleton.rest_joints.row(ra)).norm()});
      }
      CHECK(drift < 1e-3);
    }
  }
  CHECK_THROWS_AS(mannequin_motion(m, "moonwalk"), InputError);
  const Motion short_one = mannequin_motion(m, "knees", 30.0, 10);
  CHECK(short_one.num_frames() == 10);
}
