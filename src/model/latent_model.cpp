#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/latent_model.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/json_input.hpp"

namespace baresa {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

void check_finite(const Eigen::MatrixXd& m, const std::string& name) {
  if (!m.allFinite()) throw InputError(name + ": non-finite entry");
}

json metric_to_json(const H2Parameters& p) {
  return json{{"a0", p.a0}, {"a1", p.a1}, {"b1", p.b1}, {"c1", p.c1}, {"d1", p.d1}, {"a2", p.a2}};
}

H2Parameters metric_from_json(const json& j, const std::string& file) {
  H2Parameters p;
  if (!j.is_object()) throw InputError(file + ": \"metric\" must be an object");
  for (const auto& [key, value] : j.items()) {
    if (!value.is_number()) throw InputError(file + ": metric." + key + " is not a number");
    const double v = value.get<double>();
    if (!std::isfinite(v) || v < 0) throw InputError(file + ": metric." + key + " must be >= 0");
    if (key == "a0") p.a0 = v;
    else if (key == "a1") p.a1 = v;
    else if (key == "b1") p.b1 = v;
    else if (key == "c1") p.c1 = v;
    else if (key == "d1") p.d1 = v;
    else if (key == "a2") p.a2 = v;
    else throw InputError(file + ": unknown metric parameter '" + key + "'");
  }
  return p;
}

std::vector<double> doubles(const json& j, const char* key, const std::string& file) {
  std::vector<double> out;
  const json* a = json_input::optional_array(j, key, file);
  if (!a) return out;
  for (const auto& v : *a) {
    if (!v.is_number()) throw InputError(file + ": \"" + std::string(key) + "\" holds a non-number");
    out.push_back(v.get<double>());
  }
  return out;
}

long long integer_key(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw InputError(file + ": missing or non-integer \"" + std::string(key) + "\"");
  const long long v = j[key].get<long long>();
  if (v < 0 || (j[key].is_number_unsigned() && j[key].get<unsigned long long>() > (1ULL << 62)))
    throw InputError(file + ": \"" + std::string(key) + "\" is negative or out of range");
  return v;
}

// The fields of model.json (format 1), each type-checked.
struct ModelJson {
  long long pose_dims = 0, shape_dims = 0, vertices = 0;
  std::optional<long long> faces;
  std::optional<H2Parameters> metric;
  std::vector<double> pose_explained_variance, shape_explained_variance;
  std::vector<std::string> notes;
  std::string provenance;  // JSON text, "" when absent
};

ModelJson read_model_json(const std::string& json_path) {
  std::ifstream in(json_path);
  if (!in) throw InputError(json_path + ": cannot open (a model folder holds model.json)");
  const json j = json_input::parse(in, json_path);
  return json_input::guarded(json_path, [&] {
    if (!j.is_object()) throw InputError(json_path + ": not a baresa model (not a JSON object)");
    const auto format = j.contains("format") && j["format"].is_string()
                            ? std::optional<std::string>(j["format"].get<std::string>())
                            : std::nullopt;
    if (format != std::optional<std::string>("baresa-model"))
      throw InputError(json_path + ": not a baresa model (\"format\" must be the string \"baresa-model\")");
    if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<long long>() != 1)
      throw InputError(json_path + ": unsupported model version (this build reads the integer version 1)");
    ModelJson m;
    m.pose_dims = integer_key(j, "pose_dims", json_path);
    m.shape_dims = integer_key(j, "shape_dims", json_path);
    m.vertices = integer_key(j, "vertices", json_path);
    if (j.contains("faces")) m.faces = integer_key(j, "faces", json_path);
    if (j.contains("metric")) m.metric = metric_from_json(j["metric"], json_path);
    m.pose_explained_variance = doubles(j, "pose_explained_variance", json_path);
    m.shape_explained_variance = doubles(j, "shape_explained_variance", json_path);
    if (const json* notes = json_input::optional_array(j, "notes", json_path))
      m.notes = json_input::strings(*notes, json_path, "\"notes\"");
    if (j.contains("provenance")) m.provenance = j["provenance"].dump();
    return m;
  });
}

}  // namespace

Eigen::MatrixXd basis_from_npy(const NpyArray& array, Eigen::Index num_vertices,
                               const std::string& name) {
  if (array.shape.size() != 3 || array.shape[1] != num_vertices || array.shape[2] != 3) {
    std::ostringstream s;
    s << name << ": basis of shape (";
    for (std::size_t i = 0; i < array.shape.size(); ++i) s << (i ? ", " : "") << array.shape[i];
    s << "), expected (k, " << num_vertices << ", 3) to match the template";
    throw InputError(s.str());
  }
  const Eigen::Index k = array.shape[0];
  const Eigen::Index rows = 3 * num_vertices;
  Eigen::MatrixXd B(rows, k);
  // C order (k, V, 3): element (j, i, c) at j*3V + 3i + c, i.e. column j is contiguous.
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index r = 0; r < rows; ++r) B(r, j) = array.data[static_cast<std::size_t>(j * rows + r)];
  check_finite(B, name);
  return B;
}

NpyArray basis_to_npy(const Eigen::MatrixXd& basis) {
  NpyArray a;
  a.type = NpyType::Float64;
  a.shape = {basis.cols(), basis.rows() / 3, 3};
  a.data.resize(static_cast<std::size_t>(basis.size()));
  for (Eigen::Index j = 0; j < basis.cols(); ++j)
    for (Eigen::Index r = 0; r < basis.rows(); ++r)
      a.data[static_cast<std::size_t>(j * basis.rows() + r)] = basis(r, j);
  return a;
}

LatentModel::LatentModel(Mesh template_mesh, Eigen::MatrixXd pose_basis,
                         Eigen::MatrixXd shape_basis, H2Parameters metric)
    : template_(std::move(template_mesh)),
      pose_basis_(std::move(pose_basis)),
      shape_basis_(std::move(shape_basis)),
      metric_(metric) {
  validate(template_, "latent model template");
  const Eigen::Index rows = 3 * template_.V.rows();
  if (pose_basis_.cols() == 0 && shape_basis_.cols() == 0)
    throw InputError("latent model with neither pose nor shape basis vectors");
  if (pose_basis_.cols() == 0) pose_basis_.resize(rows, 0);
  if (shape_basis_.cols() == 0) shape_basis_.resize(rows, 0);
  if (pose_basis_.rows() != rows || shape_basis_.rows() != rows)
    throw InputError("latent model bases have " + std::to_string(pose_basis_.rows()) + " and " +
                     std::to_string(shape_basis_.rows()) + " rows, expected 3 x " +
                     std::to_string(template_.V.rows()) + " template vertices");
  check_finite(pose_basis_, "pose basis");
  check_finite(shape_basis_, "shape basis");
}

Eigen::MatrixXd LatentModel::basis() const {
  Eigen::MatrixXd B(pose_basis_.rows(), code_size());
  B << pose_basis_, shape_basis_;
  return B;
}

std::shared_ptr<const AffineParametrization> LatentModel::parametrization() const {
  if (!parametrization_)
    parametrization_ = std::make_shared<AffineParametrization>(template_.V, basis());
  return parametrization_;
}

Vertices LatentModel::decode(const Eigen::VectorXd& alpha) const {
  if (alpha.size() != code_size())
    throw InputError("latent code of length " + std::to_string(alpha.size()) + ", expected " +
                     std::to_string(code_size()) + " (" + std::to_string(pose_dims()) + " pose + " +
                     std::to_string(shape_dims()) + " shape)");
  Eigen::VectorXd q = flatten(template_.V);
  if (pose_dims()) q.noalias() += pose_basis_ * alpha.head(pose_dims());
  if (shape_dims()) q.noalias() += shape_basis_ * alpha.tail(shape_dims());
  return unflatten(q);
}

Eigen::VectorXd LatentModel::encode(const Vertices& q) const { return parametrization()->encode(q); }

Eigen::VectorXd LatentModel::pose_part(const Eigen::VectorXd& alpha) const {
  if (alpha.size() != code_size()) decode(alpha);  // throws the size message
  return alpha.head(pose_dims());
}

Eigen::VectorXd LatentModel::shape_part(const Eigen::VectorXd& alpha) const {
  if (alpha.size() != code_size()) decode(alpha);
  return alpha.tail(shape_dims());
}

Eigen::VectorXd LatentModel::with_shape(const Eigen::VectorXd& alpha,
                                        const Eigen::VectorXd& shape) const {
  if (alpha.size() != code_size()) decode(alpha);
  if (shape.size() != shape_dims())
    throw InputError("shape code of length " + std::to_string(shape.size()) + ", expected " +
                     std::to_string(shape_dims()));
  Eigen::VectorXd out = alpha;
  out.tail(shape_dims()) = shape;
  return out;
}

LatentModel LatentModel::load(const std::string& directory) {
  const fs::path dir(directory);
  const std::string json_path = (dir / "model.json").string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(directory + ": not a model folder (no such directory)");
  const ModelJson mj = read_model_json(json_path);
  const long long n = mj.pose_dims;
  const long long m = mj.shape_dims;
  const long long nv = mj.vertices;

  const std::string template_path = (dir / "template.obj").string();
  Mesh tmpl = read_mesh(template_path);
  if (tmpl.V.rows() != nv)
    throw InputError(template_path + ": " + std::to_string(tmpl.V.rows()) +
                     " vertices, model.json says " + std::to_string(nv));
  if (mj.faces && *mj.faces != tmpl.F.rows())
    throw InputError(template_path + ": " + std::to_string(tmpl.F.rows()) +
                     " faces, model.json says " + std::to_string(*mj.faces));

  auto read_basis = [&](const char* file, long long k) -> Eigen::MatrixXd {
    const std::string path = (dir / file).string();
    if (k == 0 && !fs::exists(path)) return Eigen::MatrixXd(3 * nv, 0);
    NpyArray a = read_npy(path);
    Eigen::MatrixXd B = basis_from_npy(a, nv, path);
    if (B.cols() != k)
      throw InputError(path + ": " + std::to_string(B.cols()) + " basis vectors, model.json says " +
                       std::to_string(k));
    return B;
  };
  Eigen::MatrixXd P = read_basis("pose_basis.npy", n);
  Eigen::MatrixXd S = read_basis("shape_basis.npy", m);
  LatentModel model(std::move(tmpl), std::move(P), std::move(S), mj.metric.value_or(H2Parameters{}));
  model.pose_explained_variance = mj.pose_explained_variance;
  model.shape_explained_variance = mj.shape_explained_variance;
  model.notes = mj.notes;
  model.provenance_json = mj.provenance;
  return model;
}

void LatentModel::save(const std::string& directory) const {
  const fs::path dir(directory);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(directory + ": cannot create the model folder");
  write_obj((dir / "template.obj").string(), template_);
  write_npy((dir / "pose_basis.npy").string(), basis_to_npy(pose_basis_));
  write_npy((dir / "shape_basis.npy").string(), basis_to_npy(shape_basis_));
  json j;
  j["format"] = "baresa-model";
  j["version"] = 1;
  j["pose_dims"] = pose_dims();
  j["shape_dims"] = shape_dims();
  j["vertices"] = num_vertices();
  j["faces"] = template_.F.rows();
  j["units"] = "metres";
  j["metric"] = metric_to_json(metric_);
  j["pose_explained_variance"] = pose_explained_variance;
  j["shape_explained_variance"] = shape_explained_variance;
  j["notes"] = notes;
  try {
    j["provenance"] = json::parse(provenance_json.empty() ? "{}" : provenance_json);
  } catch (const std::exception&) {
    j["provenance"] = provenance_json;
  }
  write_file_atomically((dir / "model.json").string(), j.dump(2) + "\n");
}

}  // namespace baresa
