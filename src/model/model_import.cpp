#include <baresa/model/model_import.hpp>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/utc_time.hpp>
#include <nlohmann/json.hpp>

namespace baresa {

LatentModel import_latent_model(const ModelImportFiles& f) {
  using nlohmann::json;
  if (!f.pose_basis && !f.shape_basis) throw InputError("model import: give a pose basis and/or a shape basis");
  const Mesh tmpl = read_mesh(f.template_mesh);
  const Eigen::Index nV = tmpl.V.rows();
  Eigen::MatrixXd P(3 * nV, 0), S(3 * nV, 0);
  if (f.pose_basis) P = basis_from_npy(read_npy(*f.pose_basis), nV, *f.pose_basis);
  if (f.shape_basis) S = basis_from_npy(read_npy(*f.shape_basis), nV, *f.shape_basis);
  LatentModel m(tmpl, P, S, f.metric);
  m.provenance_json = json{{"command", "baresa model import"},
                           {"date", utc_timestamp()},
                           {"data", {{"template", f.template_mesh},
                                     {"pose_basis", f.pose_basis ? json(*f.pose_basis) : json(nullptr)},
                                     {"shape_basis", f.shape_basis ? json(*f.shape_basis) : json(nullptr)}}}}
                          .dump();
  m.notes.push_back("imported: bases made elsewhere, not checked for G-orthonormality");
  return m;
}

}  // namespace baresa
