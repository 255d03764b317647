#include <baresa/core/backend.hpp>

namespace baresa {

const char* to_string(Backend b) { return b == Backend::OpenCL ? "opencl" : "reference"; }
const char* to_string(Precision p) { return p == Precision::Float32 ? "fp32" : "fp64"; }

}  // namespace baresa
