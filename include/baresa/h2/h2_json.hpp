#pragma once
// The H2 metric's six weights and the six terms of an energy as the reports write them: one
// JSON object {"a0", "a1", "b1", "c1", "d1", "a2"} (match.json's "parameters", every report's
// "terms", a model's "metric").
#include <baresa/h2/h2_metric.hpp>
#include <nlohmann/json_fwd.hpp>

namespace baresa {

nlohmann::json h2_parameters_json(const H2Parameters& parameters);
nlohmann::json h2_terms_json(const H2Terms& terms);

}  // namespace baresa
