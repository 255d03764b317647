#include <baresa/h2/h2_json.hpp>

#include <nlohmann/json.hpp>

namespace baresa {

nlohmann::json h2_parameters_json(const H2Parameters& p) {
  return {{"a0", p.a0}, {"a1", p.a1}, {"b1", p.b1}, {"c1", p.c1}, {"d1", p.d1}, {"a2", p.a2}};
}

nlohmann::json h2_terms_json(const H2Terms& t) {
  return {{"a0", t.a0}, {"a1", t.a1}, {"b1", t.b1}, {"c1", t.c1}, {"d1", t.d1}, {"a2", t.a2}};
}

}  // namespace baresa
