#pragma once
// JSON fields shared by the subcommands, so one quantity has one name and one shape:
//  * every computing command reports "seconds", "device", "precision" and "backend"
//    (host-only commands: backend "host", device "host CPU", precision "fp64");
//  * the H2 metric parameters are always the object "parameters": {"a0", ..., "a2"}, and
//    the six energy terms the object "terms" with the same keys (h2/h2_json.hpp).
#include <baresa/core/backend.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace baresa::cli {

inline void add_compute_fields(nlohmann::json& j, double seconds, const std::string& device,
                               const std::string& precision, const std::string& backend) {
  j["seconds"] = seconds;
  j["device"] = device;
  j["precision"] = precision;
  j["backend"] = backend;
}

// Work done on the host in double precision (scans, pictures, synthetic bodies).
inline void add_host_compute_fields(nlohmann::json& j, double seconds) {
  add_compute_fields(j, seconds, "host CPU", "fp64", "host");
}

}  // namespace baresa::cli
