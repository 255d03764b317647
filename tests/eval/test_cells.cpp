// The resumable cells of an evaluation, the model's floor and the unseen-pose generator.
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/eval/model_floor.hpp>
#include <baresa/eval/unseen_poses.hpp>
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

#include "eval/cell_store.hpp"
#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;
using namespace baresa::eval;

TEST_CASE("a stored cell is reused only with the same run inputs and key") {
  const std::string dir = test::scratch_dir("eval-cells") + "/cells";
  const nlohmann::json inputs = {{"protocol", {{"seed", 7}}}, {"version", "x"}};
  int calls = 0;
  const auto compute = [&] {
    ++calls;
    return nlohmann::json{{"value", 0.1 + 0.2}, {"failure", "step 3 did not converge"}};
  };
  {
    CellStore store(dir, inputs);
    const auto a = store.get("table2/0/ground truth/extrapolation/BaRe-ESA", compute);
    CHECK(calls == 1);
    CHECK(store.computed() == 1);
    bool reused = false;
    const auto b = store.get("table2/0/ground truth/extrapolation/BaRe-ESA", compute, &reused);
    CHECK(reused);
    CHECK(calls == 1);
    CHECK(b == a);
    // The double reads back bit for bit (0.1 + 0.2 is not 0.3).
    CHECK(b["value"].get<double>() == 0.1 + 0.2);
    CHECK(b["failure"] == "step 3 did not converge");  // failures are results too
    store.get("table2/1/ground truth/extrapolation/BaRe-ESA", compute);
    CHECK(calls == 2);  // another key
  }
  {
    CellStore same(dir, inputs);  // a rerun: everything reused
    same.get("table2/0/ground truth/extrapolation/BaRe-ESA", compute);
    same.get("table2/1/ground truth/extrapolation/BaRe-ESA", compute);
    CHECK(calls == 2);
    CHECK(same.reused() == 2);
  }
  {
    nlohmann::json other = inputs;
    other["protocol"]["seed"] = 8;  // another seed: every cell is computed again
    CellStore changed(dir, other);
    changed.get("table2/0/ground truth/extrapolation/BaRe-ESA", compute);
    CHECK(calls == 3);
    CHECK(changed.reused() == 0);
  }
  {
    // The cell was overwritten with the new inputs: the old ones no longer find it.
    CellStore old(dir, inputs);
    CHECK_FALSE(old.find("table2/0/ground truth/extrapolation/BaRe-ESA").has_value());
    CHECK(old.find("table2/1/ground truth/extrapolation/BaRe-ESA").has_value());
  }
  // Keys that differ only in characters a file name cannot hold get different files.
  CHECK(cell_file_name("a/b") != cell_file_name("a_b"));
  CHECK(cell_file_name("a/b").find('/') == std::string::npos);
  // A truncated or foreign file is not a stored cell.
  {
    CellStore store(dir, inputs);
    std::ofstream(dir + "/" + cell_file_name("broken")) << "{\"key\": \"broken\", \"inp";
    CHECK_FALSE(store.find("broken").has_value());
  }
  const Vertices V = (Vertices(2, 3) << 0.1, 1e-17, -3.0, 1.0 / 3.0, 2e300, 0.0).finished();
  CHECK(vertices_from_json(nlohmann::json::parse(vertices_json(V).dump())) == V);
  std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}

TEST_CASE("the model's floor undoes a rigid motion and projects onto the span") {
  // Model: a sphere, pose basis = x translation, shape basis = scaling. A truth that is the
  // scaled sphere turned and moved has floor 0 (exactly representable up to a rigid motion);
  // one with an added bump has a floor equal to the bump's least-squares residual.
  const Mesh S = test::icosphere(2, 0.3);
  const Eigen::Index n = S.V.rows();
  Eigen::MatrixXd pose = Eigen::MatrixXd::Zero(3 * n, 1), shape(3 * n, 1);
  for (Eigen::Index v = 0; v < n; ++v) {
    pose(3 * v, 0) = 1.0;
    for (int c = 0; c < 3; ++c) shape(3 * v + c, 0) = S.V(v, c);
  }
  const LatentModel model(S, pose, shape);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  Vertices X = ((1.1 * S.V) * R.transpose()).rowwise() + Eigen::RowVector3d(0.4, -0.2, 1.5);
  const ModelFloor f = model_floor(model, X);
  CHECK(f.mean_error < 1e-9);
  CHECK((f.in_truth_frame - X).cwiseAbs().maxCoeff() < 1e-8);
  // Without the rigid motion the projection is far off: the floor is not the plain encode.
  const Vertices plain = model.decode(model.encode(X));
  CHECK((plain - X).rowwise().norm().mean() > 0.1);
  // A bump on one vertex: the floor cannot be below what least squares leaves of it.
  X.row(0) += Eigen::RowVector3d(0.0, 0.05, 0.0);
  const ModelFloor g = model_floor(model, X);
  CHECK(g.mean_error > 0.0);
  CHECK(g.mean_error < 3.0 * 0.05 / static_cast<double>(n));
  CHECK_THROWS_AS(model_floor(model, Vertices::Zero(3, 3)), InputError);
}

TEST_CASE("unseen poses: deterministic per stream, each family turns its joints") {
  const std::vector<std::string> makehuman = {
      "Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RHipJoint", "RightUpLeg",
      "RightLeg", "RightFoot", "RightToeBase", "LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandFinger1", "LThumb",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand"};
  for (int family = 0; family < kUnseenPoseFamilies; ++family) {
    DeterministicRandom a(5), b(5);
    std::string wa, wb;
    const synth::Pose pa = unseen_pose(family, makehuman, a, &wa);
    const synth::Pose pb = unseen_pose(family, makehuman, b, &wb);
    CHECK(pa.rotations == pb.rotations);
    CHECK(wa == wb);
    CHECK(!wa.empty());
    // Every turn is a rotation within 180 degrees; the neck always turns (secondary joints).
    CHECK(pa.rotations.rowwise().norm().maxCoeff() <= M_PI + 1e-12);
    CHECK(pa.rotations.row(14).norm() > 0.0);
    CHECK(pa.rotations.row(15).norm() == 0.0);  // Neck1 has no role
  }
  // The mannequin's joints of the same roles are found by name.
  const std::vector<std::string> mannequin = {"pelvis", "spine", "chest", "neck", "head", "l_clavicle", "l_shoulder",
                                              "l_elbow", "l_wrist", "r_clavicle", "r_shoulder", "r_elbow", "r_wrist",
                                              "l_hip", "l_knee", "l_ankle", "r_hip", "r_knee", "r_ankle"};
  DeterministicRandom r(9);
  std::string what;
  const synth::Pose squat = unseen_pose(5, mannequin, r, &what);
  CHECK(what.rfind("squat", 0) == 0);
  CHECK(squat.rotations.row(14).norm() > 0.5);  // l_knee bent
  CHECK(squat.rotations.row(5).norm() == 0.0);  // l_clavicle untouched
}
