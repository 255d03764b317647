#pragma once
// A latent model from bases computed elsewhere (`baresa model import`, Python
// LatentModel(...) from arrays is the in-memory counterpart).
#include <baresa/h2/h2_metric.hpp>
#include <baresa/model/latent_model.hpp>
#include <optional>
#include <string>

namespace baresa {

struct ModelImportFiles {
  std::string template_mesh;              // the template q̄ (OBJ/PLY)
  std::optional<std::string> pose_basis;  // (n, V, 3) NPY; none: no pose basis
  std::optional<std::string> shape_basis; // (m, V, 3) NPY; none: no shape basis
  H2Parameters metric;
};

// The model of those files, its provenance (command "baresa model import", the UTC date, the
// files) and a note that the bases were not checked for G-orthonormality. InputError when
// neither basis is given or a file does not fit the template.
LatentModel import_latent_model(const ModelImportFiles& files);

}  // namespace baresa
