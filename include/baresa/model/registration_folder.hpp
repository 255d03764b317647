#pragma once
// What `register` writes for one scan, in a folder the caller owns (its staging folder):
// registered.obj (template connectivity, scan frame), code.npy, refined.obj (with a refinement),
// path_00.obj.. (scan frame), compare.png (with `png`: scan | registration coloured by its
// distance to the scan, mm), result.json (the library's registration report plus scan, model,
// the `extra` keys and files; written last, so a folder with a result.json is complete).
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <string>

namespace baresa {

// `extra_json`: a JSON object whose keys are added to result.json (e.g. a sequence frame's
// figures). Returns result.json's text.
std::string write_registration_folder(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                                      const RegistrationOptions& options, const LatentContext& context,
                                      const Mesh& scan, const std::string& scan_path, const std::string& model_path,
                                      bool png, const std::string& extra_json = "{}");

}  // namespace baresa
