#include <baresa/core/backend.hpp>

#include <baresa/core/error.hpp>

namespace baresa {

const char* to_string(Backend b) { return b == Backend::OpenCL ? "opencl" : "reference"; }
Backend backend_from_string(const std::string& text, const std::string& what) {
  if (text == "opencl") return Backend::OpenCL;
  if (text == "reference") return Backend::Reference;
  throw InputError(what + ": expected 'opencl' or 'reference', got '" + text + "'");
}

const char* to_string(Precision p) { return p == Precision::Float32 ? "fp32" : "fp64"; }
Precision precision_from_string(const std::string& text, const std::string& what) {
  if (text == "fp32") return Precision::Float32;
  if (text == "fp64") return Precision::Float64;
  throw InputError(what + ": expected 'fp32' or 'fp64', got '" + text + "'");
}

}  // namespace baresa
