#pragma once
// The library's reports (nlohmann::json values) as Python objects, converted once here, at the
// module's edge: an object becomes a dict (its keys in the report's order), an array a list, a
// string str, a boolean bool, an integer int, a number float, null None. A non-finite number is
// None, as the JSON text of the same report (result.json, --json) writes it.
#include <pybind11/pybind11.h>

#include <nlohmann/json_fwd.hpp>

namespace baresa::python {

pybind11::object to_python(const nlohmann::json& value);
// An object's dict (std::logic_error when the value is not an object: a library bug).
pybind11::dict to_dict(const nlohmann::json& object);

}  // namespace baresa::python
