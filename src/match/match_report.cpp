#include <baresa/cl/context.hpp>
#include <baresa/cl/device.hpp>
#include <baresa/h2/h2_json.hpp>
#include <baresa/match/match_report.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

namespace baresa {

using nlohmann::json;

std::string compute_name(const ComputeOptions& c) {
  return std::string(to_string(c.backend)) + " " + to_string(c.precision);
}

json stage_report_json(const StageReport& s) {
  return {{"index", s.index},
                      {"sigma", s.sigma},
                      {"lambda", s.stage.lambda},
                      {"kernel", to_string(s.stage.kernel)},
                      {"sum_method", to_string(s.sum_method)},
                      {"bound", s.error_bound},
                      {"bound_relative", s.end_distance != 0 ? s.error_bound / std::abs(s.end_distance) : 0.0},
                      {"error_model", s.error_model},
                      {"points", s.points},
                      {"energy", s.energy},
                      {"data", s.end_data},
                      {"distance", s.end_distance},
                      {"objective", s.objective},
                      {"gradient_norm", s.gradient_norm},
                      {"iterations", s.iterations},
                      {"evaluations", s.evaluations},
                      {"stop", s.stop_reason},
                      {"seconds", s.seconds}};
}

json match_report_json(const MatchResult& r, const MatchOptions& mo, const std::string& source,
                       const std::string& target) {
  json doc;
  doc["source"] = source;
  doc["target"] = target;
  doc["schedule"] = schedule_json(mo.schedule);
  doc["parameters"] = h2_parameters_json(mo.parameters);
  doc["symmetric"] = mo.symmetric;
  doc["compute"] = {{"varifold", compute_name(mo.varifold_compute)},
                    {"h2", compute_name(mo.h2_compute)}};
  doc["points"] = r.path.size();
  doc["energy"] = r.energy;
  doc["terms"] = h2_terms_json(r.terms);
  doc["seconds"] = r.seconds;
  // The compute fields every computing command's JSON carries (README: command-line reference).
  doc["device"] = mo.h2_compute.backend == Backend::Reference
                      ? std::string("reference (C++ fp64)")
                      : cl::Context::get(mo.h2_compute.device).device().name;
  doc["precision"] = std::string("varifold ") + to_string(mo.varifold_compute.precision) +
                     ", h2 " + to_string(mo.h2_compute.precision);
  doc["backend"] = to_string(mo.h2_compute.backend);
  doc["stages"] = json::array();
  for (const auto& s : r.stages) {
    json stage = stage_report_json(s);
    if (mo.symmetric) stage["data_start"] = s.start_data;  // D_σ(q_0, S)/<S,S>, symmetric only
    doc["stages"].push_back(stage);
  }
  if (r.alignment) {
    const auto& a = *r.alignment;
    const auto& g = a.target_to_source;
    json R = json::array();
    for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
    doc["alignment"] = {{"rotation", R},
                        {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
                        {"scale", g.scale},
                        {"sigma", a.sigma},
                        {"data_before", a.distance_before},
                        {"data_after", a.distance_after},
                        {"best_start", a.best_start},
                        {"seconds", a.seconds}};
  }
  return doc;
}

}  // namespace baresa
