#pragma once
// MetricValues <-> JSON, shared by the cell store and report.json (a NaN or an absent optional
// is null; a stored cell reads back the same doubles bit for bit).
#include <baresa/eval/report.hpp>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace baresa::eval {

inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
inline nlohmann::json number_or_null(const std::optional<double>& v) {
  return v ? number_or_null(*v) : nlohmann::json(nullptr);
}
inline double number_from(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

inline nlohmann::json metrics_json(const MetricValues& m) {
  return {{"mse", number_or_null(m.mse)},
          {"vertex_error", number_or_null(m.vertex_error)},
          {"hausdorff", number_or_null(m.hausdorff)},
          {"chamfer", number_or_null(m.chamfer)},
          {"chamfer_squared", number_or_null(m.chamfer_squared)},
          {"varifold", number_or_null(m.varifold)},
          {"sqrt_varifold", number_or_null(m.sqrt_varifold)}};
}

inline MetricValues metrics_from_json(const nlohmann::json& j) {
  MetricValues m;
  if (j.contains("mse") && j["mse"].is_number()) m.mse = j["mse"].get<double>();
  if (j.contains("vertex_error") && j["vertex_error"].is_number())
    m.vertex_error = j["vertex_error"].get<double>();
  m.hausdorff = number_from(j.value("hausdorff", nlohmann::json()));
  m.chamfer = number_from(j.value("chamfer", nlohmann::json()));
  m.chamfer_squared = number_from(j.value("chamfer_squared", nlohmann::json()));
  m.varifold = number_from(j.value("varifold", nlohmann::json()));
  m.sqrt_varifold = number_from(j.value("sqrt_varifold", nlohmann::json()));
  return m;
}

}  // namespace baresa::eval
