#pragma once
// The library's registration folder (model/registration_folder.hpp) with JSON values, for the
// commands that still add keys to it as JSON (demo, register-sequence).
#include <baresa/model/registration_folder.hpp>
#include <nlohmann/json.hpp>

namespace baresa::cli {

inline nlohmann::json write_registration(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                                         const RegistrationOptions& options, const LatentContext& context,
                                         const Mesh& scan, const std::string& scan_path,
                                         const std::string& model_path, bool png,
                                         const nlohmann::json& extra = nlohmann::json::object()) {
  return nlohmann::json::parse(
      write_registration_folder(dir, model, r, options, context, scan, scan_path, model_path, png, extra.dump()));
}

inline std::string strip_name(int i, const char* prefix, const char* ext) { return numbered_file_name(i, prefix, ext); }

}  // namespace baresa::cli
