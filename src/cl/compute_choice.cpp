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

ComputeRequest compute_request(const std::string& backend, const std::string& precision, const std::string& device,
                               const std::string& backend_option, const std::string& precision_option) {
  ComputeRequest r;
  r.compute.device = device;
  r.compute.backend = backend_from_string(backend, backend_option);
  if (precision != "auto" && precision != "fp32" && precision != "fp64")
    throw InputError(precision_option + ": expected 'auto', 'fp32' or 'fp64', got '" + precision + "'");
  if (r.compute.backend == Backend::Reference) {
    r.compute.precision = Precision::Float64;
    return r;
  }
  r.compute.precision = precision == "fp32" ? Precision::Float32 : Precision::Float64;
  r.fallback = precision == "auto" ? Fp64Fallback::Float32 : Fp64Fallback::None;
  return r;
}

std::string backend_key(const ComputeOptions& compute) {
  return to_string(compute.backend);
}

std::string precision_key(const ComputeOptions& compute) {
  return compute.backend == Backend::Reference || compute.precision == Precision::Float64 ? "fp64" : "fp32";
}

}  // namespace baresa
