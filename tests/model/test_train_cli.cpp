#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training_data.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#ifdef BARESA_HAVE_HDF5
#include <hdf5.h>
#endif

#include "model/model_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kBody = " --body mannequin --resolution 1200 --quiet";

struct Frames {
  std::string name;             // "<identity>_<motion>"
  std::vector<std::string> paths;
};

// The sequences of a `synth sequences` folder, each frame rounded to float32 in place (so a
// float32 HDF5 copy holds exactly the same numbers).
std::vector<Frames> round_folder_to_float(const std::string& dir) {
  const json m = json::parse(test::read_file(dir + "/manifest.json"));
  std::vector<Frames> out;
  for (const auto& id : m["identities"])
    for (const auto& seq : id["sequences"]) {
      Frames f{id["name"].get<std::string>() + "_" + seq["motion"].get<std::string>(), {}};
      for (const auto& p : seq["meshes"]) {
        const std::string path = dir + "/" + p.get<std::string>();
        Mesh mesh = read_mesh(path);
        mesh.V = mesh.V.cast<float>().cast<double>();
        write_mesh(path, mesh);
        f.paths.push_back(path);
      }
      out.push_back(f);
    }
  return out;
}

#ifdef BARESA_HAVE_HDF5
// DFAUST registration layout, written with the HDF5 C library: dataset "<subject>_<sequence>"
// of shape (V, 3, frames) float32 (element [v][c][t] at (3 v + c) frames + t), dataset "faces"
// (F, 3) int32. vertex_delta changes the declared vertex count (for the rejection check).
void write_dfaust(const std::string& path, const std::vector<Frames>& seqs, const Faces& F, int vertex_delta = 0) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(file >= 0);
  for (const auto& s : seqs) {
    std::vector<Mesh> meshes;
    for (const auto& p : s.paths) meshes.push_back(read_mesh(p));
    const hsize_t V = static_cast<hsize_t>(meshes[0].V.rows() + vertex_delta), T = meshes.size();
    std::vector<float> data(V * 3 * T, 0.0f);
    for (hsize_t t = 0; t < T; ++t)
      for (hsize_t v = 0; v < V && v < static_cast<hsize_t>(meshes[t].V.rows()); ++v)
        for (int c = 0; c < 3; ++c) data[(3 * v + c) * T + t] = static_cast<float>(meshes[t].V(v, c));
    const hsize_t dims[3] = {V, 3, T};
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    const hid_t d = H5Dcreate2(file, s.name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0);
    H5Dclose(d);
    H5Sclose(space);
  }
  const hsize_t fdims[2] = {static_cast<hsize_t>(F.rows()), 3};
  const hid_t fspace = H5Screate_simple(2, fdims, nullptr);
  const hid_t fd = H5Dcreate2(file, "faces", H5T_STD_I32LE, fspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Dwrite(fd, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, F.data()) >= 0);
  H5Dclose(fd);
  H5Sclose(fspace);
  H5Fclose(file);
}
#endif

}  // namespace

TEST_CASE("baresa train from synth folders; an HDF5 file in DFAUST layout trains the same model") {
  const std::string root = test::scratch_dir("train-cli");
  const std::string seqs = root + "/seqs", ids = root + "/ids";
  REQUIRE(test::run_cli("synth sequences" + kBody + " --count 2 --motions train --frames 8 --seed 3 --out " + seqs).code == 0);
  REQUIRE(test::run_cli("synth identities" + kBody + " --count 3 --seed 4 --out " + ids).code == 0);
  const auto frames = round_folder_to_float(seqs);
  CHECK(frames.size() == 10);  // 2 identities x 5 train motions

  const std::string opts = " --pose-dims 12 --shape-dims 2 --frame-pairs 50 --seed 9 --max-iterations 8 --json --quiet";
  auto r = test::run_cli("train --sequences " + seqs + " --identities-dir " + ids + " --out " + root + "/folder" + opts);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json summary = json::parse(r.out);
  CHECK(summary["pose_dims"] == 12);
  CHECK(summary["shape_dims"] == 2);
  CHECK(summary["pose_samples"] == 50);
  CHECK(summary["pose_pairs_available"] == 70);  // 10 sequences x 7 pairs
  CHECK(summary["shape_identities"] == 3);
  for (const char* key : {"seconds", "peak_rss_mib", "pose_explained", "shape_explained", "notes", "out", "device", "backend", "precision"})
    CHECK_MESSAGE(summary.contains(key), key);
  const LatentModel folder = LatentModel::load(root + "/folder");
  const auto prov = json::parse(folder.provenance_json);
  CHECK(prov["command"].get<std::string>().find("train --sequences") != std::string::npos);
  CHECK(prov.contains("date"));

  // Several folders (--sequences A B): twice the pairs.
  r = test::run_cli("train --sequences " + seqs + " " + seqs + " --identities-dir " + ids + " --out " + root + "/two" + opts);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(json::parse(r.out)["pose_pairs_available"] == 140);

#ifdef BARESA_HAVE_HDF5
  const std::string h5 = root + "/regs.hdf5";
  write_dfaust(h5, frames, read_mesh(seqs + "/template.ply").F);
  r = test::run_cli("train --hdf5 " + h5 + " --template " + seqs + "/template.ply --identities-dir " + ids + " --out " + root +
                    "/hdf5" + opts);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const LatentModel hdf5 = LatentModel::load(root + "/hdf5");
  CHECK(model_test::identical(hdf5.pose_basis(), folder.pose_basis()));
  CHECK(model_test::identical(hdf5.shape_basis(), folder.shape_basis()));
  CHECK(test::read_file(root + "/hdf5/pose_basis.npy") == test::read_file(root + "/folder/pose_basis.npy"));

  // A dataset whose vertex count is not the template's: exit 2, one line naming the file.
  const std::string bad = root + "/bad.hdf5";
  write_dfaust(bad, {frames[0]}, read_mesh(seqs + "/template.ply").F, -1);
  r = test::run_cli("train --hdf5 " + bad + " --template " + seqs + "/template.ply --identities-dir " + ids + " --out " + root + "/bad" + opts);
  CHECK(r.code == 2);
  CHECK(r.err.find(bad) != std::string::npos);
  CHECK(r.err.find("expected (1200, 3, frames)") != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  // Not an HDF5 file at all.
  r = test::run_cli("train --hdf5 " + seqs + "/manifest.json --template " + seqs + "/template.ply --identities-dir " + ids +
                    " --out " + root + "/bad2" + opts);
  CHECK(r.code == 2);
#else
  MESSAGE("SKIP: built without HDF5; the DFAUST-layout check is skipped");
#endif

  // Usage errors: exit 2.
  CHECK(test::run_cli("train --out " + root + "/x").code == 2);
  CHECK(test::run_cli("train --sequences " + seqs + " --hdf5 x --out " + root + "/x").code == 2);
  CHECK(test::run_cli("train --sequences " + seqs + " --out " + root + "/x --quiet").code == 2);  // shape needs identities
  CHECK(test::run_cli("train --sequences " + root + "/nothing --identities-dir " + ids + " --out " + root + "/x --quiet").code == 2);
}

TEST_CASE("baresa train --body draws the data in memory; synth --motions takes the split") {
  const std::string root = test::scratch_dir("train-body");
  auto r = test::run_cli("train" + kBody + " --identities 2 --motions test --frames 6 --pose-dims 6 --shape-dims 2" +
                         " --shape-identities 3 --frame-pairs 40 --seed 2 --max-iterations 5 --json --out " + root + "/m");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json s = json::parse(r.out);
  CHECK(s["pose_pairs_available"] == 30);  // 2 identities x 3 test motions x 5 pairs
  CHECK(s["shape_identities"] == 3);
  const LatentModel m = LatentModel::load(root + "/m");
  const auto prov = json::parse(m.provenance_json);
  CHECK(prov["data"]["motions"] == json({"shake_arms", "chicken_wings", "one_leg_jump"}));
  CHECK(prov["seeds"]["identities"] == 2);
  CHECK(prov["seeds"]["shape_identities"] == 3);

  r = test::run_cli("synth sequences" + kBody + " --count 1 --motions test --frames 2 --out " + root + "/s");
  REQUIRE(r.code == 0);
  const json man = json::parse(test::read_file(root + "/s/manifest.json"));
  std::vector<std::string> motions;
  for (const auto& seq : man["identities"][0]["sequences"]) motions.push_back(seq["motion"]);
  CHECK(motions == std::vector<std::string>{"shake_arms", "chicken_wings", "one_leg_jump"});
  r = test::run_cli("synth scans" + kBody + " --count 2 --motions train --voxel 0.03 --out " + root + "/sc");
  REQUIRE(r.code == 0);
  const auto train = model_test::mannequin().motion_selection("train");
  // A named manifest: a range-for over a member of a temporary would read freed memory.
  const json scans_manifest = json::parse(test::read_file(root + "/sc/manifest.json"));
  for (const auto& e : scans_manifest["scans"])
    CHECK(std::find(train.begin(), train.end(), e["motion"].get<std::string>()) != train.end());
  CHECK(test::run_cli("synth sequences" + kBody + " --count 1 --motions nosuch --out " + root + "/z").code == 2);
}
