#pragma once
// JSON fields shared by the subcommands, so one quantity has one name and one shape:
//  * every computing command reports "seconds", "device", "precision" and "backend"
//    (host-only commands: backend "host", device "host CPU", precision "fp64");
//  * the H2 metric parameters are always the object "parameters": {"a0", ..., "a2"}, and
//    the six energy terms the object "terms" with the same keys.
#include <baresa/core/backend.hpp>
#include <baresa/h2/h2_metric.hpp>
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

inline nlohmann::json parameters_json(const H2Parameters& p) {
  return {{"a0", p.a0}, {"a1", p.a1}, {"b1", p.b1}, {"c1", p.c1}, {"d1", p.d1}, {"a2", p.a2}};
}

inline nlohmann::json terms_json(const H2Terms& t) {
  return {{"a0", t.a0}, {"a1", t.a1}, {"b1", t.b1}, {"c1", t.c1}, {"d1", t.d1}, {"a2", t.a2}};
}

}  // namespace baresa::cli
