#include <baresa/cl/compute_choice.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>

namespace baresa {

ComputeChoice choose_compute(const ComputeOptions& requested, Fp64Fallback fallback) {
  ComputeChoice c{requested, false};
  if (requested.backend != Backend::OpenCL || requested.precision != Precision::Float64) return c;
  const cl::DeviceInfo& device = cl::Context::get(requested.device).device();
  if (device.fp64) return c;
  switch (fallback) {
    case Fp64Fallback::None:
      throw DeviceError("OpenCL device '" + device.name + "' has no fp64 support (cl_khr_fp64)");
    case Fp64Fallback::Float32:
      c.compute.precision = Precision::Float32;
      break;
    case Fp64Fallback::Reference:
      c.compute.backend = Backend::Reference;
      break;
  }
  c.fell_back = true;
  return c;
}

std::string backend_key(const ComputeOptions& compute) {
  return compute.backend == Backend::Reference ? "reference" : "opencl";
}

std::string precision_key(const ComputeOptions& compute) {
  return compute.backend == Backend::Reference || compute.precision == Precision::Float64 ? "fp64" : "fp32";
}

}  // namespace baresa
