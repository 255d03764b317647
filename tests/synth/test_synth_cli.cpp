#include <doctest/doctest.h>
#include <sys/wait.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/synth/makehuman.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "synth/synth_test_util.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

int run(const std::string& args, const std::string& stdout_file = "") {
  const std::string cmd = test::cli() + " " + args + (stdout_file.empty() ? " > /dev/null" : " > " + stdout_file) + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) { return test::read_file(path); }

nlohmann::json manifest(const std::string& dir) { return nlohmann::json::parse(slurp(dir + "/manifest.json")); }

// Every file the manifest lists exists, and nothing else is in the directory.
void check_listing(const std::string& dir) {
  const auto m = manifest(dir);
  std::set<std::string> listed;
  for (const auto& f : m["files"]) {
    listed.insert(f.get<std::string>());
    CHECK(fs::exists(fs::path(dir) / f.get<std::string>()));
  }
  size_t present = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) ++present;
  CHECK(present == listed.size());
}

}  // namespace

TEST_CASE("baresa synth sequences: registered sequences, manifest, bitwise reproducible per seed") {
  const std::string root = test::scratch_dir("synth-seq");
  const std::string a = root + "/a", b = root + "/b", c = root + "/c";
  const std::string common = " synth sequences --count 2 --motions jumping_jacks,hips --frames 4 --quiet --json";
  REQUIRE(run(common + " --seed 7 --out " + a, root + "/a.json") == 0);
  REQUIRE(run(common + " --seed 7 --out " + b) == 0);
  REQUIRE(run(common + " --seed 8 --out " + c) == 0);
  const auto summary = nlohmann::json::parse(slurp(root + "/a.json"));
  CHECK(summary["meshes"] == 16);
  check_listing(a);
  const auto m = manifest(a);
  CHECK(m["vertices"] == 2500);
  CHECK(m["joint_names"].size() == 19);
  REQUIRE(m["identities"].size() == 2);
  CHECK(m["identities"][0]["shape_coefficients"].size() == 12);
  const auto& seq = m["identities"][1]["sequences"][0];
  CHECK(seq["motion"] == "jumping_jacks");
  REQUIRE(seq["meshes"].size() == 4);
  const Mesh frame = read_mesh(a + "/" + seq["meshes"][3].get<std::string>());
  const Mesh tmpl = read_mesh(a + "/template.ply");
  CHECK(frame.V.rows() == 2500);
  CHECK((frame.F - tmpl.F).cwiseAbs().maxCoeff() == 0);  // template connectivity
  CHECK(test::closed_manifold_outward(frame));
  const NpyArray rot = read_npy(a + "/" + seq["rotations"].get<std::string>());
  CHECK(rot.shape == std::vector<std::int64_t>{4, 19, 3});
  // Same seed: every file identical byte for byte; another seed: other shapes.
  for (const auto& f : m["files"]) CHECK(slurp(a + "/" + f.get<std::string>()) == slurp(b + "/" + f.get<std::string>()));
  CHECK(slurp(a + "/shapes.npy") != slurp(c + "/shapes.npy"));
  // Bad input exits with 2.
  CHECK(run(" synth sequences --motions moonwalk --out " + root + "/d") == 2);
  CHECK(run(" synth sequences --count 1") == 2);
  CHECK(run(" synth frobnicate --out " + root + "/e") == 2);
  fs::remove_all(root);
}

TEST_CASE("baresa synth scans: unregistered scans with holes, stored with their registration") {
  const std::string root = test::scratch_dir("synth-scan");
  REQUIRE(run(" synth scans --count 1 --seed 3 --voxel 0.015 --quiet --out " + root + "/closed") == 0);
  REQUIRE(run(" synth scans --count 1 --seed 3 --voxel 0.015 --holes 4 --noise 1 --partial --format obj --quiet --out " + root + "/holes") == 0);
  for (const std::string d : {root + "/closed", root + "/holes"}) {
    check_listing(d);
    const auto e = manifest(d)["scans"][0];
    const Mesh scan = read_mesh(d + "/" + e["scan"].get<std::string>());
    const Mesh reg = read_mesh(d + "/" + e["registration"].get<std::string>());
    CHECK(reg.V.rows() == 2500);
    CHECK(test::closed_manifold_outward(reg));
    CHECK(scan.V.rows() != reg.V.rows());  // another connectivity and resolution
    CHECK(scan.V.rows() > 1000);
    const NpyArray sf = read_npy(d + "/" + e["source_face"].get<std::string>());
    CHECK(sf.size() == scan.V.rows());
    const MeshReport r = report(scan);
    if (d == root + "/closed") CHECK(r.boundary_edges == 0);
    else CHECK(r.boundary_edges > 0);  // holes appear when asked
  }
  fs::remove_all(root);
}

TEST_CASE("baresa synth identities: MakeHuman low-resolution bodies in one pose") {
  if (!test::have_makehuman()) return;
  const std::string root = test::scratch_dir("synth-id");
  REQUIRE(run(" synth identities --body " + test::makehuman_dir() + " --lowres --count 3 --pose punching:33 --seed 5 --quiet --out " + root) == 0);
  check_listing(root);
  const auto m = manifest(root);
  CHECK(m["vertices"] == 1558);
  CHECK(m["pose"]["motion"] == "punching");
  REQUIRE(m["identities"].size() == 3);
  const Mesh body = read_mesh(root + "/" + m["identities"][2]["mesh"].get<std::string>());
  CHECK(body.V.rows() == 1558);
  const MeshReport r = report(body);
  CHECK(r.boundary_edges == 0);
  CHECK(r.signed_volume > 0.03);
  CHECK(run(" synth identities --body /nonexistent --count 1 --out " + root + "/x") == 2);
  fs::remove_all(root);
}

TEST_CASE("baresa synth scans --topology: a MakeHuman alternative topology as the scan") {
  if (!test::have_makehuman()) return;
  const std::string root = test::scratch_dir("synth-topo");
  const std::string dir = test::makehuman_dir();
  REQUIRE(run(" synth scans --body " + dir + " --topology alt/male_generic --count 1 --holes 2 --noise 0.5 --seed 4 --quiet --out " + root) == 0);
  check_listing(root);
  const auto e = manifest(root)["scans"][0];
  const Mesh scan = read_mesh(root + "/" + e["scan"].get<std::string>());
  const Mesh reg = read_mesh(root + "/" + e["registration"].get<std::string>());
  CHECK(reg.V.rows() == 13380);
  CHECK(scan.V.rows() < 13652);  // the alt topology minus the holes
  CHECK(scan.V.rows() > 12000);
  CHECK(report(scan).boundary_edges > 0);
  // Exact correspondences: each scan vertex lies on its source face of the registration,
  // up to the binding offset (< 12 mm) and the noise.
  const NpyArray sf = read_npy(root + "/" + e["source_face"].get<std::string>());
  const NpyArray sb = read_npy(root + "/" + e["source_barycentric"].get<std::string>());
  double worst = 0;
  for (Eigen::Index i = 0; i < scan.V.rows(); ++i) {
    const int f = static_cast<int>(sf.data[i]);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) p += sb.data[3 * i + k] * reg.V.row(reg.F(f, k)).transpose();
    worst = std::max(worst, (p - scan.V.row(i).transpose()).norm());
  }
  CHECK(worst < 0.02);
  // The mannequin has no bound topologies: refused before the body is built.
  const auto on_mannequin = test::run_cli("synth scans --topology alt/male_generic --count 1 --out " + root + "/m");
  CHECK(on_mannequin.code == 2);
  CHECK_MESSAGE(on_mannequin.err.find("polygonising") == std::string::npos, on_mannequin.err);
  // An unknown name is refused with the folder's bound topologies listed, nothing written.
  const auto bogus = test::run_cli("synth scans --body " + dir + " --topology bogus --count 1 --quiet --out " + root + "/b");
  CHECK(bogus.code == 2);
  CHECK_MESSAGE(bogus.err.find("expected one of alt/female_generic") != std::string::npos, bogus.err);
  CHECK(bogus.err.find("template_low") != std::string::npos);
  CHECK_FALSE(fs::exists(root + "/b"));
  fs::remove_all(root);
}

TEST_CASE("baresa synth export: the mannequin in MakeHuman format reads back exactly") {
  const std::string root = test::scratch_dir("synth-export");
  REQUIRE(run(" synth export --motions knees,hips --frames 12 --quiet --out " + root) == 0);
  check_listing(root);
  const synth::BodyModel& m = test::test_mannequin();
  const synth::BodyModel back = synth::load_makehuman(root);
  CHECK(back.shape_names == m.shape_names);
  CHECK(back.skeleton.names == m.skeleton.names);
  REQUIRE(back.rest.V.rows() == m.rest.V.rows());
  CHECK((back.rest.V - m.rest.V).cwiseAbs().maxCoeff() == 0.0);
  CHECK((back.rest.F - m.rest.F).cwiseAbs().maxCoeff() == 0);
  CHECK((back.shape_basis - m.shape_basis).cwiseAbs().maxCoeff() == 0.0);
  CHECK(synth::makehuman_motion_names(root) == std::vector<std::string>{"hips", "knees"});
  const synth::Motion mo = synth::load_makehuman_motion(root, "knees", back.num_joints());
  const synth::Motion ref = synth::mannequin_motion(m, "knees", 60.0, 12);
  REQUIRE(mo.num_frames() == 12);
  const Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(m.num_shapes(), -1, 1);
  const auto a = synth::pose_body(back, c, mo.frames[7]), b = synth::pose_body(m, c, ref.frames[7]);
  CHECK((a.mesh.V - b.mesh.V).cwiseAbs().maxCoeff() < 1e-12);
  // And it works as a --body DIR.
  REQUIRE(run(" synth identities --body " + root + " --pose knees:5 --count 2 --quiet --out " + root + "/ids") == 0);
  fs::remove_all(root);
}

TEST_CASE("baresa synth: a non-empty --out is refused unless --overwrite, which replaces its contents") {
  const std::string root = test::scratch_dir("synth-reuse");
  const std::string out = root + "/out";
  const std::string cmd = " synth identities --count 1 --resolution 800 --quiet --out " + out;
  REQUIRE(run(cmd) == 0);
  std::ofstream(out + "/stale_scan.ply") << "left from an earlier run\n";
  CHECK(run(cmd) == 2);
  CHECK(fs::exists(out + "/stale_scan.ply"));  // untouched
  REQUIRE(run(cmd + " --overwrite") == 0);
  CHECK_FALSE(fs::exists(out + "/stale_scan.ply"));  // no stale file beside the new manifest
  check_listing(out);
  // A failed run leaves nothing (the folder did not exist before).
  CHECK(run(" synth sequences --motions moonwalk --quiet --out " + root + "/never") == 2);
  CHECK_FALSE(fs::exists(root + "/never"));
  fs::remove_all(root);
}

TEST_CASE("baresa synth sequences --random-motions: the pose sampler's motions in the sequences layout") {
  if (!test::have_makehuman()) return;
  const std::string root = test::scratch_dir("synth-random");
  const std::string body = " --body " + test::makehuman_dir() + " --lowres";
  REQUIRE(run(" synth sequences" + body + " --count 1 --random-motions 2 --frames 6 --seed 3 --quiet --out " + root + "/a") == 0);
  check_listing(root + "/a");
  const auto m = manifest(root + "/a");
  REQUIRE(m["random_motions"].size() == 2);
  CHECK(m["random_motions"][0] == "random_s3_000");
  const auto& seqs = m["identities"][0]["sequences"];
  REQUIRE(seqs.size() == 2);  // without --motions only the random ones
  CHECK(seqs[1]["motion"] == "random_s3_001");
  CHECK(seqs[1]["frames"] == 6);
  const NpyArray rot = read_npy(root + "/a/" + seqs[1]["rotations"].get<std::string>());
  CHECK(rot.shape == std::vector<std::int64_t>{6, 31, 3});
  // --motions adds the shipped motions; the random ones are the same for the same seed.
  REQUIRE(run(" synth sequences" + body + " --count 1 --motions knees --random-motions 2 --frames 6 --seed 3 --quiet --out " +
              root + "/b") == 0);
  const auto mb = manifest(root + "/b");
  REQUIRE(mb["identities"][0]["sequences"].size() == 3);
  CHECK(slurp(root + "/a/id000/random_s3_001/rotations.npy") == slurp(root + "/b/id000/random_s3_001/rotations.npy"));
  CHECK(run(" synth sequences --random-motions 1 --out " + root + "/c") == 2);  // the mannequin has no cmu_mb rig
  CHECK(run(" synth sequences" + body + " --motions none --out " + root + "/d") == 2);
  CHECK_FALSE(fs::exists(root + "/c"));
  fs::remove_all(root);
}
