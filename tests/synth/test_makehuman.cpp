#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/synth/makehuman.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "synth/synth_test_util.hpp"
#include "test_support.hpp"

using namespace baresa;
using namespace baresa::synth;

namespace {
const BodyModel& makehuman() {
  static const BodyModel m = load_makehuman(test::makehuman_dir());
  return m;
}
}  // namespace

TEST_CASE("MakeHuman loader reproduces reference_poses.json to 1e-6 m") {
  if (!test::have_makehuman()) return;
  const std::string dir = test::makehuman_dir();
  const BodyModel& m = makehuman();
  CHECK(m.num_joints() == 31);
  CHECK(m.num_shapes() == 16);
  CHECK(m.rest.V.rows() == 13380);
  std::ifstream in(dir + "/reference_poses.json");
  const auto ref = nlohmann::json::parse(in);
  int checked = 0;
  for (const auto& c : ref["cases"]) {
    const Motion mo = load_makehuman_motion(dir, c["motion"], m.num_joints());
    const int frame = c["frame"];
    Eigen::VectorXd coeffs(m.num_shapes());
    for (int k = 0; k < m.num_shapes(); ++k) coeffs[k] = c["shape_coefficients"][k];
    const PosedBody posed = pose_body(m, coeffs, mo.frames.at(frame));
    double worst = 0;
    for (const auto& [idx, xyz] : c["posed_vertices"].items()) {
      const int i = std::stoi(idx);
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(posed.mesh.V(i, d) - xyz[d].get<double>()));
      ++checked;
    }
    for (const auto& [name, xyz] : c["posed_joints"].items()) {
      const int j = m.skeleton.index(name);
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(posed.joints(j, d) - xyz[d].get<double>()));
      ++checked;
    }
    MESSAGE("case " << c["motion"] << " frame " << frame << ": max error " << worst << " m");
    CHECK(worst < 1e-6);
  }
  CHECK(checked == 27);
}

TEST_CASE("MakeHuman rest pose reproduces the shaped template exactly; low-res binding") {
  if (!test::have_makehuman()) return;
  const std::string dir = test::makehuman_dir();
  const BodyModel& m = makehuman();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m.num_shapes());
  c[0] = 1.3;
  c[3] = -0.7;
  const PosedBody p = pose_body(m, c, rest_pose(m.num_joints()));
  CHECK((p.mesh.V - m.shaped_vertices(c)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((p.joints - m.shaped_joints(c)).cwiseAbs().maxCoeff() == 0.0);

  const BodyModel low = load_makehuman(dir, true);
  const Mesh low_rest = low.output_mesh(low.rest.V);
  const Mesh ref = read_obj(dir + "/template_low.obj");
  REQUIRE(low_rest.V.rows() == 1558);
  CHECK((low_rest.V - ref.V).cwiseAbs().maxCoeff() < 1e-5);
  CHECK((low_rest.F - ref.F).cwiseAbs().maxCoeff() == 0);
  // A posed low-resolution body keeps the template's faces (skinning moves vertices only, so
  // edge counts cannot change and are not checked), has no collapsed face and keeps its volume.
  const Motion mo = load_makehuman_motion(dir, "jumping_jacks", low.num_joints());
  const PosedBody lp = pose_body(low, c, mo.frames[40]);
  CHECK((lp.mesh.F - low_rest.F).cwiseAbs().maxCoeff() == 0);
  CHECK((lp.mesh.V - low_rest.V).rowwise().norm().maxCoeff() > 0.05);  // it did move
  const MeshReport r = report(lp.mesh);
  CHECK(r.zero_area_faces == 0);
  CHECK(r.signed_volume > 0.04);
}

TEST_CASE("MakeHuman motions load with the index's frame counts") {
  if (!test::have_makehuman()) return;
  const std::string dir = test::makehuman_dir();
  const auto names = makehuman_motion_names(dir);
  CHECK(names.size() == 13);
  for (const char* n : {"jumping_jacks", "punching", "knees", "running_on_spot", "shake_arms",
                        "chicken_wings", "one_leg_jump", "hips", "cmu_01_01_a"})
    CHECK(std::find(names.begin(), names.end(), n) != names.end());
  const Motion mo = load_makehuman_motion(dir, "knees", 31);
  CHECK(mo.num_frames() == 156);
  CHECK(mo.fps == 60.0);
  const Motion half = resample(mo, 30.0);
  CHECK(half.num_frames() == 78);
  CHECK((half.frames[5].rotations - mo.frames[10].rotations).cwiseAbs().maxCoeff() < 1e-12);
  CHECK_THROWS_AS(load_makehuman_motion(dir, "no_such_motion", 31), InputError);
}

TEST_CASE("MakeHuman joints lie inside the body for varied shapes") {
  if (!test::have_makehuman()) return;
  const BodyModel& m = makehuman();
  for (int k = 0; k < 4; ++k)
    for (double v : {-2.0, 2.0}) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(m.num_shapes());
      c[k] = v;
      const Mesh body{m.shaped_vertices(c), m.rest.F};
      const JointArray J = m.shaped_joints(c);
      int outside = 0;
      for (int j = 0; j < m.num_joints(); ++j)
        if (test::winding_number(body, J.row(j).transpose()) < 0.5) ++outside;
      CHECK(outside == 0);
    }
}
