#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/mannequin.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/json_input.hpp"

namespace baresa::synth {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  return json_input::parse(in, path);
}

NpyArray read_shaped(const std::string& path, std::vector<std::int64_t> shape) {
  NpyArray a = read_npy(path);
  bool ok = a.shape.size() == shape.size();
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape[i] == shape[i];
  if (!ok) {
    std::string s;
    for (auto d : a.shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
    throw InputError(path + ": unexpected array shape (" + s + ")");
  }
  return a;
}

// (K, n, 3) C-order array -> (3n) x K matrix, column k = mode k.
Eigen::MatrixXd modes_to_columns(const NpyArray& a) {
  const auto K = a.shape[0];
  const auto len = a.shape[1] * 3;
  Eigen::MatrixXd B(len, K);
  for (std::int64_t k = 0; k < K; ++k)
    for (std::int64_t r = 0; r < len; ++r) B(r, k) = a.data[static_cast<size_t>(k * len + r)];
  return B;
}

}  // namespace

bool is_makehuman_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  for (const char* f : {"template.obj", "shape_basis.npy", "joints_rest.npy", "joint_shape_basis.npy",
                        "weights.npy", "skeleton.json"})
    if (!fs::exists(fs::path(dir) / f)) return false;
  return true;
}

SurfaceBinding load_makehuman_binding(const std::string& dir, const std::string& prefix,
                                      Eigen::Index template_faces) {
  const std::string base = dir + "/" + prefix;
  const Mesh mesh = read_obj(base + ".obj");
  const auto n = mesh.V.rows();
  const NpyArray faces = read_shaped(base + "_binding_faces.npy", {n});
  const NpyArray bary = read_shaped(base + "_binding_bary.npy", {n, 3});
  const NpyArray offset = read_shaped(base + "_binding_offset.npy", {n});
  SurfaceBinding b;
  b.faces.resize(n);
  b.bary.resize(n, 3);
  b.offset.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double f = faces.data[static_cast<size_t>(i)];
    if (f < 0 || f >= template_faces)
      throw InputError(base + "_binding_faces.npy: face " + std::to_string(f) + " out of range");
    b.faces[i] = static_cast<int>(f);
    for (int k = 0; k < 3; ++k) b.bary(i, k) = bary.data[static_cast<size_t>(3 * i + k)];
    b.offset[i] = offset.data[static_cast<size_t>(i)];
  }
  b.output_faces = mesh.F;
  return b;
}

BodyModel load_makehuman(const std::string& dir, bool low_resolution) {
  if (!is_makehuman_dir(dir))
    throw InputError(dir + ": not a MakeHuman-format body directory (needs template.obj, shape_basis.npy, "
                           "joints_rest.npy, joint_shape_basis.npy, weights.npy, skeleton.json)");
  BodyModel m;
  m.name = low_resolution ? "makehuman-low" : "makehuman";
  m.rest = read_obj(dir + "/template.obj");
  const auto nV = m.rest.V.rows();

  const std::string skel_path = dir + "/skeleton.json";
  const nlohmann::json skel = read_json(skel_path);
  if (!skel.is_object() || !skel.contains("joints") || !skel["joints"].is_array())
    throw InputError(skel_path + ": no \"joints\" array");
  for (const auto& j : skel["joints"]) {
    json_input::require_object(j, skel_path, "a joint");
    m.skeleton.names.push_back(json_input::string_field(j, "name", skel_path));
    const long long parent = json_input::integer_field(j, "parent_index", skel_path);
    if (parent < -1 || parent >= static_cast<long long>(skel["joints"].size()))
      throw InputError(skel_path + ": parent_index " + std::to_string(parent) + " is out of range");
    m.skeleton.parents.push_back(static_cast<int>(parent));
  }
  const auto nJ = static_cast<std::int64_t>(m.skeleton.names.size());

  const NpyArray J0 = read_shaped(dir + "/joints_rest.npy", {nJ, 3});
  m.skeleton.rest_joints = Eigen::Map<const JointArray>(J0.data.data(), nJ, 3);
  const NpyArray B = read_shaped(dir + "/shape_basis.npy", {-1, nV, 3});
  m.shape_basis = modes_to_columns(B);
  const NpyArray JB = read_shaped(dir + "/joint_shape_basis.npy", {B.shape[0], nJ, 3});
  m.joint_shape_basis = modes_to_columns(JB);
  if (std::filesystem::exists(dir + "/shape_names.json")) {
    const std::string names_path = dir + "/shape_names.json";
    m.shape_names = json_input::strings(read_json(names_path), names_path, "shape_names.json");
  } else {
    for (std::int64_t k = 0; k < B.shape[0]; ++k) m.shape_names.push_back("mode_" + std::to_string(k));
  }

  const NpyArray W = read_shaped(dir + "/weights.npy", {nV, nJ});
  std::vector<Eigen::Triplet<double>> trip;
  for (std::int64_t i = 0; i < nV; ++i)
    for (std::int64_t j = 0; j < nJ; ++j) {
      const double w = W.data[static_cast<size_t>(i * nJ + j)];
      if (w != 0.0) trip.emplace_back(static_cast<int>(i), static_cast<int>(j), w);
    }
  m.weights.resize(nV, nJ);
  m.weights.setFromTriplets(trip.begin(), trip.end());
  m.weights.makeCompressed();

  if (low_resolution) m.output = load_makehuman_binding(dir, "template_low", m.rest.F.rows());
  m.check();
  return m;
}

std::vector<std::string> makehuman_motion_names(const std::string& dir) {
  const std::string idx_path = dir + "/motions/index.json";
  const nlohmann::json idx = read_json(idx_path);
  if (!idx.is_object() || !idx.contains("motions")) throw InputError(idx_path + ": no \"motions\" object");
  json_input::require_object(idx["motions"], idx_path, "\"motions\"");
  std::vector<std::string> names;
  for (const auto& [name, _] : idx["motions"].items()) names.push_back(name);
  return names;  // nlohmann::json objects iterate in sorted key order
}

std::vector<std::string> makehuman_motion_split(const std::string& dir, const std::string& split) {
  const std::string idx_path = dir + "/motions/index.json";
  const nlohmann::json idx = read_json(idx_path);
  json_input::require_object(idx, idx_path, "motions/index.json");
  std::vector<std::string> names;
  if (idx.contains("splits") && idx["splits"].is_object()) {
    if (!idx["splits"].contains(split) || !idx["splits"][split].is_array())
      throw InputError(idx_path + ": no motion split named '" + split + "'");
    names = json_input::strings(idx["splits"][split], idx_path, "split " + split);
  } else if (idx.contains("motions")) {
    json_input::require_object(idx["motions"], idx_path, "\"motions\"");
    for (const auto& [name, e] : idx["motions"].items())
      if (e.is_object() && json_input::string_or(e, "split", "", idx_path) == split) names.push_back(name);
    if (names.empty()) throw InputError(idx_path + ": no motion split named '" + split + "'");
  }
  std::sort(names.begin(), names.end());
  return names;
}

Motion load_makehuman_motion(const std::string& dir, const std::string& name, int num_joints) {
  const std::string idx_path = dir + "/motions/index.json";
  const nlohmann::json idx = read_json(idx_path);
  if (!idx.is_object() || !idx.contains("motions") || !idx["motions"].is_object() ||
      !idx["motions"].contains(name))
    throw InputError(idx_path + ": no motion named '" + name + "'");
  const auto& e = idx["motions"][name];
  json_input::require_object(e, idx_path, "motion " + name);
  Motion mo;
  mo.name = name;
  mo.fps = json_input::number_or(e, "fps", json_input::number_or(idx, "fps", 60.0, idx_path), idx_path);
  if (!(mo.fps > 0)) throw InputError(idx_path + ": motion " + name + " has a non-positive fps");
  const std::string rot_path = dir + "/" + json_input::string_field(e, "file", idx_path);
  const std::string root_path = dir + "/" + json_input::string_field(e, "root_file", idx_path);
  const NpyArray R = read_shaped(rot_path, {-1, num_joints, 3});
  const NpyArray T = read_shaped(root_path, {R.shape[0], 3});
  for (std::int64_t f = 0; f < R.shape[0]; ++f) {
    Pose p;
    p.rotations = Eigen::Map<const JointArray>(R.data.data() + f * num_joints * 3, num_joints, 3);
    p.translation = Eigen::Vector3d(T.data[3 * f], T.data[3 * f + 1], T.data[3 * f + 2]);
    mo.frames.push_back(std::move(p));
  }
  if (mo.frames.empty()) throw InputError(rot_path + ": no frames");
  return mo;
}

namespace {
// (3n) x K columns -> (K, n, 3) C-order array.
NpyArray columns_to_modes(const Eigen::MatrixXd& B) {
  NpyArray a;
  a.shape = {B.cols(), B.rows() / 3, 3};
  a.type = NpyType::Float64;
  a.data.resize(static_cast<size_t>(B.size()));
  for (Eigen::Index k = 0; k < B.cols(); ++k)
    for (Eigen::Index r = 0; r < B.rows(); ++r) a.data[static_cast<size_t>(k * B.rows() + r)] = B(r, k);
  return a;
}
}  // namespace

std::vector<std::string> save_makehuman_format(const BodyModel& model, const std::vector<Motion>& motions,
                                               const std::string& dir) {
  if (model.output) throw InputError(model.name + ": a model with an output binding cannot be saved");
  model.check();
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(dir) / "motions");
  std::vector<std::string> files;
  auto path = [&](const std::string& rel) {
    files.push_back(rel);
    return dir + "/" + rel;
  };
  write_obj(path("template.obj"), model.rest);
  write_npy(path("shape_basis.npy"), columns_to_modes(model.shape_basis));
  write_npy(path("joint_shape_basis.npy"), columns_to_modes(model.joint_shape_basis));
  write_npy(path("joints_rest.npy"), model.skeleton.rest_joints);
  write_npy(path("weights.npy"), Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>(model.weights));
  nlohmann::json joints = nlohmann::json::array();
  for (int j = 0; j < model.num_joints(); ++j) {
    const int p = model.skeleton.parents[j];
    joints.push_back({{"name", model.skeleton.names[j]},
                      {"parent", p < 0 ? nlohmann::json(nullptr) : nlohmann::json(model.skeleton.names[p])},
                      {"parent_index", p},
                      {"index", j}});
  }
  const nlohmann::json skel = {{"model", model.name}, {"joints", joints}, {"joints_rest", "joints_rest.npy"},
                               {"joint_shape_basis", "joint_shape_basis.npy"}, {"weights", "weights.npy"}};
  write_file_atomically(path("skeleton.json"), skel.dump(1) + "\n");
  write_file_atomically(path("shape_names.json"), nlohmann::json(model.shape_names).dump(1) + "\n");
  nlohmann::json index = {{"joint_order", "skeleton.json (index order)"}, {"root_translation", "metres"},
                          {"rotation", "axis-angle (radians), local, rest frames = world axes"}};
  nlohmann::json entries = nlohmann::json::object();
  const int nJ = model.num_joints();
  for (const Motion& mo : motions) {
    NpyArray rot, root;
    rot.shape = {mo.num_frames(), nJ, 3};
    root.shape = {mo.num_frames(), 3};
    for (const Pose& p : mo.frames) {
      if (p.rotations.rows() != nJ) throw InputError("motion " + mo.name + ": wrong number of joints");
      rot.data.insert(rot.data.end(), p.rotations.data(), p.rotations.data() + p.rotations.size());
      root.data.insert(root.data.end(), p.translation.data(), p.translation.data() + 3);
    }
    write_npy(path("motions/" + mo.name + ".npy"), rot);
    write_npy(path("motions/" + mo.name + "_root.npy"), root);
    entries[mo.name] = {{"file", "motions/" + mo.name + ".npy"}, {"root_file", "motions/" + mo.name + "_root.npy"},
                        {"frames", mo.num_frames()}, {"fps", mo.fps}, {"duration_s", mo.duration()}};
    if (model.name == "mannequin")  // the mannequin's fixed split (mannequin.hpp)
      for (const char* split : {"train", "test"}) {
        const auto names = mannequin_motion_split(split);
        if (std::find(names.begin(), names.end(), mo.name) != names.end()) entries[mo.name]["split"] = split;
      }
  }
  index["motions"] = entries;
  if (!motions.empty()) index["fps"] = motions.front().fps;
  write_file_atomically(path("motions/index.json"), index.dump(1) + "\n");
  return files;
}

}  // namespace baresa::synth
