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
const char* to_string(Precision p);

}  // namespace baresa
