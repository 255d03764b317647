#pragma once
// The one place that decides how a double-precision computation runs on a device that may
// lack doubles (cl_khr_fp64). Every engine and command asks here instead of repeating the
// test, so the same device gives the same answer everywhere and the result files can say
// what was used.
//
//   requested                         device has fp64   device lacks fp64
//   OpenCL fp64, fallback Float32     OpenCL fp64       OpenCL fp32
//   OpenCL fp64, fallback Reference   OpenCL fp64       Reference (C++ double)
//   OpenCL fp64, fallback None        OpenCL fp64       DeviceError naming the device
//   OpenCL fp32 or Reference          unchanged         unchanged
//
// Float32 suits energies that are minimised (fp32 sums lose the last digits of convergence,
// not the minimiser); Reference suits Newton solves with finite-difference Jacobians
// (geodesic shooting), which fp32 cannot resolve.
#include <baresa/core/backend.hpp>
#include <string>

namespace baresa {

enum class Fp64Fallback { None, Float32, Reference };

struct ComputeChoice {
  ComputeOptions compute;  // what runs
  bool fell_back = false;  // the device lacked fp64 and the fallback was taken
};

// Opens the device (cl::Context::get) only for OpenCL fp64 requests.
ComputeChoice choose_compute(const ComputeOptions& requested, Fp64Fallback fallback);

// A computation asked for by name, checked without opening a device: backend "opencl" |
// "reference", precision "auto" | "fp32" | "fp64". The reference is C++ double whatever the
// precision; OpenCL "auto" is fp64 where the device has it, else fp32 (fallback Float32), and
// an explicit "fp64" on a device without it is choose_compute's DeviceError (fallback None).
// A bad name is an InputError naming `backend_option` or `precision_option` (the caller's
// names for the two: "backend", "method", "--backend", ...).
struct ComputeRequest {
  ComputeOptions compute;
  Fp64Fallback fallback = Fp64Fallback::None;
  ComputeOptions choose() const { return choose_compute(compute, fallback).compute; }
};
ComputeRequest compute_request(const std::string& backend, const std::string& precision, const std::string& device,
                               const std::string& backend_option = "backend",
                               const std::string& precision_option = "precision");

// "opencl" | "reference" and "fp32" | "fp64" ("fp64" for the reference, which is C++ double):
// the values of the "backend" and "precision" keys of every result file.
std::string backend_key(const ComputeOptions& compute);
std::string precision_key(const ComputeOptions& compute);

}  // namespace baresa
