#include "json_value.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <nlohmann/json.hpp>

namespace baresa::python {

namespace py = pybind11;

py::object to_python(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = v.begin(); it != v.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return std::move(d);
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : v) l.append(to_python(x));
      return std::move(l);
    }
    case nlohmann::json::value_t::string: return py::str(v.get_ref<const std::string&>());
    case nlohmann::json::value_t::boolean: return py::bool_(v.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(v.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(v.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {
      const double x = v.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    default: return py::none();  // null, discarded, binary
  }
}

py::dict to_dict(const nlohmann::json& object) {
  if (!object.is_object()) throw std::logic_error("a report that is not a JSON object");
  return to_python(object).cast<py::dict>();
}

}  // namespace baresa::python
