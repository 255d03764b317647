#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/h2/h2_json.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/latent_model.hpp>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <cstdio>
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
  double energy_scale = 0.0;                // registration.energy_scale
  double code_prior_weight = -1.0;          // registration.code_prior_weight (negative: absent)
  std::optional<std::string> start_codes;   // registration.start_codes (a file in the folder)
  std::string registration_schedule;        // schedules.register (JSON text), "" when absent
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
    // Decoded meshes are in the template's units, and every length in baresa (sigma, Chamfer,
    // the scan-scale check) is in metres.
    if (j.contains("units") && !(j["units"].is_string() && j["units"].get<std::string>() == "metres"))
      throw InputError(json_path + ": \"units\" must be \"metres\" (got " + j["units"].dump() + ")");
    if (j.contains("registration")) {
      const json& r = j["registration"];
      if (!r.is_object()) throw InputError(json_path + ": \"registration\" must be an object");
      // registration.KEY, when present: a finite number >= 0.
      const auto read_non_negative = [&](const char* key, double& value) {
        if (!r.contains(key)) return;
        if (!r[key].is_number()) throw InputError(json_path + ": registration." + key + " must be a number");
        value = r[key].get<double>();
        if (!std::isfinite(value) || value < 0)
          throw InputError(json_path + ": registration." + key + " must be a finite number >= 0");
      };
      read_non_negative("energy_scale", m.energy_scale);
      read_non_negative("code_prior_weight", m.code_prior_weight);
      if (r.contains("start_codes")) {
        if (!r["start_codes"].is_string())
          throw InputError(json_path + ": registration.start_codes must be a file name (a string)");
        const std::string f = r["start_codes"].get<std::string>();
        if (f.empty() || f.find('/') != std::string::npos || f == "." || f == "..")
          throw InputError(json_path + ": registration.start_codes must name a file inside the model folder");
        m.start_codes = f;
      }
    }
    if (j.contains("schedules")) {
      const json& sc = j["schedules"];
      if (!sc.is_object()) throw InputError(json_path + ": \"schedules\" must be an object");
      if (sc.contains("register")) {
        if (!sc["register"].is_object())
          throw InputError(json_path + ": schedules.register must be a schedule object");
        // Model folders written before the stage keys were renamed read as they were written.
        m.registration_schedule = with_current_stage_keys(sc["register"].dump());
        parse_schedule(m.registration_schedule, json_path + " (schedules.register)");  // validates
      }
    }
    return m;
  });
}

}  // namespace

double total_explained_variance(const std::vector<double>& fractions) {
  double s = 0;
  for (double x : fractions) s += x;
  return s;
}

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

namespace {

// The columns of [pose | shape] must be linearly independent. Test: the Gram matrix of the
// unit-normalised columns, C = D^-1 B^T B D^-1 (D = diag of column norms), has eigenvalues
// in (0, k]; a zero column or a smallest eigenvalue below 1e-12 (relative to the largest) is
// refused. Normalising first makes the test blind to the bases' scale.
void check_full_rank(const Eigen::MatrixXd& pose, const Eigen::MatrixXd& shape) {
  const Eigen::Index n = pose.cols(), k = pose.cols() + shape.cols();
  Eigen::MatrixXd B(pose.rows(), k);
  B << pose, shape;
  auto column_name = [n](Eigen::Index j) {
    return j < n ? "pose basis vector " + std::to_string(j) : "shape basis vector " + std::to_string(j - n);
  };
  const Eigen::VectorXd norms = B.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < k; ++j)
    if (!(norms[j] > 0)) throw InputError("latent model: " + column_name(j) + " is zero (rank-deficient basis)");
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(k, k);
  C.selfadjointView<Eigen::Lower>().rankUpdate(B.transpose());
  const Eigen::VectorXd inv = norms.cwiseInverse();
  Eigen::MatrixXd full = C.selfadjointView<Eigen::Lower>();
  C = inv.asDiagonal() * full * inv.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  if (!(lambda[0] > 1e-12 * lambda[k - 1])) {
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < k; ++i) rank += lambda[i] > 1e-12 * lambda[k - 1];
    throw InputError("latent model: the " + std::to_string(k) + " basis vectors are linearly dependent (numerical rank " +
                     std::to_string(rank) + "): the code would not be unique");
  }
}

}  // namespace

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
  check_full_rank(pose_basis_, shape_basis_);
}

std::string LatentModel::fingerprint() const {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a offset basis
  auto bytes = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  const Eigen::MatrixXd V = template_.V;  // column-major copies: one byte order for the hash
  const Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> F = template_.F.cast<std::int64_t>();
  const std::int64_t dims[4] = {V.rows(), F.rows(), pose_basis_.cols(), shape_basis_.cols()};
  bytes(dims, sizeof dims);
  bytes(V.data(), sizeof(double) * V.size());
  bytes(F.data(), sizeof(std::int64_t) * F.size());
  bytes(pose_basis_.data(), sizeof(double) * pose_basis_.size());
  bytes(shape_basis_.data(), sizeof(double) * shape_basis_.size());
  const double m[6] = {metric_.a0, metric_.a1, metric_.b1, metric_.c1, metric_.d1, metric_.a2};
  bytes(m, sizeof m);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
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
  if (!alpha.allFinite()) throw InputError("latent code has a non-finite entry");
  Eigen::VectorXd q = flatten(template_.V);
  if (pose_dims()) q.noalias() += pose_basis_ * alpha.head(pose_dims());
  if (shape_dims()) q.noalias() += shape_basis_ * alpha.tail(shape_dims());
  return unflatten(q);
}

Eigen::VectorXd LatentModel::encode(const Vertices& q) const {
  if (q.rows() != num_vertices())
    throw InputError("encode: " + std::to_string(q.rows()) + " positions, the template has " +
                     std::to_string(num_vertices()) + " vertices");
  if (!q.allFinite()) throw InputError("encode: non-finite vertex position");
  return parametrization()->encode(q);
}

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
  model.energy_scale = mj.energy_scale;
  model.code_prior_weight = mj.code_prior_weight;
  model.registration_schedule_json = mj.registration_schedule;
  if (mj.start_codes) {
    const std::string path = (dir / *mj.start_codes).string();
    const NpyArray a = read_npy(path);
    if (a.shape.size() != 2 || a.shape[1] != n + m)
      throw InputError(path + ": expected shape (count, " + std::to_string(n + m) + ") for codes of this model");
    Eigen::MatrixXd c = a.matrix();
    if (!c.allFinite()) throw InputError(path + ": non-finite code");
    model.start_codes = std::move(c);
  }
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
  if (start_codes.rows() > 0) {
    if (start_codes.cols() != code_size()) throw InputError("model: start codes of the wrong length");
    NpyArray a;
    a.type = NpyType::Float64;
    a.shape = {static_cast<std::int64_t>(start_codes.rows()), static_cast<std::int64_t>(start_codes.cols())};
    a.data.resize(static_cast<std::size_t>(start_codes.size()));
    for (Eigen::Index i = 0; i < start_codes.rows(); ++i)
      for (Eigen::Index k = 0; k < start_codes.cols(); ++k)
        a.data[static_cast<std::size_t>(i * start_codes.cols() + k)] = start_codes(i, k);
    write_npy((dir / "start_codes.npy").string(), a);
  }
  json j;
  j["format"] = "baresa-model";
  j["version"] = 1;
  j["pose_dims"] = pose_dims();
  j["shape_dims"] = shape_dims();
  j["vertices"] = num_vertices();
  j["faces"] = template_.F.rows();
  j["units"] = "metres";
  j["metric"] = h2_parameters_json(metric_);
  j["pose_explained_variance"] = pose_explained_variance;
  j["shape_explained_variance"] = shape_explained_variance;
  j["notes"] = notes;
  try {
    j["provenance"] = json::parse(provenance_json.empty() ? "{}" : provenance_json);
  } catch (const std::exception&) {
    j["provenance"] = provenance_json;
  }
  if (energy_scale > 0 || start_codes.rows() > 0 || code_prior_weight >= 0) {
    j["registration"] = json::object();
    if (energy_scale > 0) j["registration"]["energy_scale"] = energy_scale;
    if (code_prior_weight >= 0) j["registration"]["code_prior_weight"] = code_prior_weight;
    if (start_codes.rows() > 0) j["registration"]["start_codes"] = "start_codes.npy";
  }
  if (!registration_schedule_json.empty()) j["schedules"] = {{"register", json::parse(registration_schedule_json)}};
  write_file_atomically((dir / "model.json").string(), j.dump(2) + "\n");
}

}  // namespace baresa
