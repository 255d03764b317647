#pragma once
// The BaRe-ESA latent model of docs/theory.md §5.1: a template q̄ and two bases, decoded affinely,
//
//   F(α) = q̄ + Σ_{i<n} α_i k_i + Σ_{i<m} α_{n+i} h_i = q̄ + B α,   α = [pose (n); shape (m)],
//
// with the split H2 metric it was trained with. A model lives in a folder:
//
//   template.obj      q̄ (metres), the connectivity of every decoded mesh
//   pose_basis.npy    (n, V, 3) float64, k_1..k_n
//   shape_basis.npy   (m, V, 3) float64, h_1..h_m
//   model.json        {"format": "baresa-model", "version": 1, "pose_dims": n, "shape_dims": m,
//                      "vertices": V, "faces": F, "units": "metres",
//                      "metric": {"a0":..,"a1":..,"b1":..,"c1":..,"d1":..,"a2":..},
//                      "pose_explained_variance": [...], "shape_explained_variance": [...],
//                      "notes": [...], "provenance": {...}}
//
// Loading validates every array against the template and model.json and throws InputError
// naming the offending file. Saving writes every file atomically, model.json last, so a folder
// with a model.json is complete.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/parametrization.hpp>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

class LatentModel {
 public:
  LatentModel() = default;
  // pose_basis and shape_basis are (3 V) x n and (3 V) x m, columns flattened row-major
  // (entry 3i+c is component c of vertex i), as AffineParametrization takes them. Either may
  // have no columns, not both. Throws InputError on inconsistent sizes, non-finite entries or
  // a rank-deficient basis (a zero column, or columns that are numerically dependent: the
  // code would not be unique and the latent Gram matrix B^T G B would be singular).
  LatentModel(Mesh template_mesh, Eigen::MatrixXd pose_basis, Eigen::MatrixXd shape_basis,
              H2Parameters metric = {});

  static LatentModel load(const std::string& directory);
  // Creates the directory if needed; writes atomically, model.json last.
  void save(const std::string& directory) const;

  const Mesh& template_mesh() const { return template_; }
  const Faces& faces() const { return template_.F; }
  Eigen::Index num_vertices() const { return template_.V.rows(); }
  int pose_dims() const { return static_cast<int>(pose_basis_.cols()); }
  int shape_dims() const { return static_cast<int>(shape_basis_.cols()); }
  int code_size() const { return pose_dims() + shape_dims(); }
  const Eigen::MatrixXd& pose_basis() const { return pose_basis_; }
  const Eigen::MatrixXd& shape_basis() const { return shape_basis_; }
  // B = [pose | shape], (3 V) x (n + m).
  Eigen::MatrixXd basis() const;
  const H2Parameters& metric() const { return metric_; }
  // 16 hex digits identifying what decodes: a 64-bit FNV-1a hash of the template (vertices,
  // faces), both bases and the metric. Batch folders record it to refuse another model.
  std::string fingerprint() const;

  // q̄ + B α; throws InputError unless α has n + m entries.
  Vertices decode(const Eigen::VectorXd& alpha) const;
  Mesh decode_mesh(const Eigen::VectorXd& alpha) const { return Mesh{decode(alpha), template_.F}; }
  // Least-squares code (Euclidean in vertex space) of template-connectivity positions q.
  Eigen::VectorXd encode(const Vertices& q) const;
  // The parametrization q = q̄ + B α the path solver works with (built once, shared).
  std::shared_ptr<const AffineParametrization> parametrization() const;

  // α's pose part (first n) and shape part (last m); with_shape replaces the shape part.
  Eigen::VectorXd pose_part(const Eigen::VectorXd& alpha) const;
  Eigen::VectorXd shape_part(const Eigen::VectorXd& alpha) const;
  Eigen::VectorXd with_shape(const Eigen::VectorXd& alpha, const Eigen::VectorXd& shape) const;

  // Metadata kept in model.json (free-form except for the keys above).
  std::vector<double> pose_explained_variance;
  std::vector<double> shape_explained_variance;
  std::vector<std::string> notes;  // e.g. "shape basis truncated to the data's rank 12 (asked 40)"
  std::string provenance_json = "{}";  // a JSON object: data, seeds, command, date

  // Registration calibration, written by train (model.json "registration" and "schedules";
  // absent in older and imported models, see registration.hpp for what is used then):
  //   energy_scale  median of |α|² over codes of training frames: the energy of the straight
  //                 latent path from the template to a typical training body at the template's
  //                 metric (the bases are G-orthonormal there, so |α|² is that energy);
  //   start_codes   codes of training frames (one per row, n + m entries; start_codes.npy),
  //                 the candidate starts of a registration's first stage;
  //   registration_schedule_json  the calibrated default schedule (schedule.hpp JSON form);
  //   code_prior_weight  μ / ε of the code prior (registration.hpp; 0: none; negative: not
  //                 stored, the rule of calibrated_code_prior_weight is used).
  double energy_scale = 0.0;
  double code_prior_weight = -1.0;
  Eigen::MatrixXd start_codes;
  std::string registration_schedule_json;

 private:
  Mesh template_;
  Eigen::MatrixXd pose_basis_;
  Eigen::MatrixXd shape_basis_;
  H2Parameters metric_;
  mutable std::shared_ptr<const AffineParametrization> parametrization_;
};

// The variance a basis explains in all: the sum of its vectors' fractions
// (pose_explained_variance, shape_explained_variance).
double total_explained_variance(const std::vector<double>& fractions);

// (k, V, 3) array of a basis <-> (3 V) x k matrix of columns.
Eigen::MatrixXd basis_from_npy(const NpyArray& array, Eigen::Index num_vertices,
                               const std::string& name);
NpyArray basis_to_npy(const Eigen::MatrixXd& basis);

}  // namespace baresa
