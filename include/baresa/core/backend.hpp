#pragma once
// How a computation runs. Every engine (VarifoldKernel, H2Metric, ...) offers the OpenCL path
// and a plain double-precision C++ reference behind one interface, so tests compare the two
// by swapping this argument and users without a device still get answers.
#include <string>

namespace baresa {

enum class Backend {
  OpenCL,     // kernels on the selected OpenCL device
  Reference,  // plain C++ double precision (the test oracle)
};

enum class Precision { Float32, Float64 };

struct ComputeOptions {
  Backend backend = Backend::OpenCL;
  Precision precision = Precision::Float32;
  // Device spec as for `--device` (index or name substring); empty: BARESA_DEVICE or default.
  std::string device;
};

const char* to_string(Backend b);
// The one parser of a backend's name, "opencl" or "reference"; anything else is an InputError
// "WHAT: expected 'opencl' or 'reference', got 'TEXT'" (WHAT names the option).
Backend backend_from_string(const std::string& text, const std::string& what);
const char* to_string(Precision p);
// The one parser of a precision's name, "fp32" or "fp64"; anything else is an InputError
// "WHAT: expected 'fp32' or 'fp64', got 'TEXT'".
Precision precision_from_string(const std::string& text, const std::string& what);

}  // namespace baresa
