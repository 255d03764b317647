// The one fp64-or-fallback decision (cl/compute_choice.hpp) against the device's own
// cl_khr_fp64 flag, for every request and fallback.
#include <doctest/doctest.h>

#include <baresa/cl/compute_choice.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>

using namespace baresa;

TEST_CASE("choose_compute: fp64 where the device has it, else the named fallback; other requests untouched") {
  const bool fp64 = cl::Context::get("").device().fp64;
  const ComputeOptions want{Backend::OpenCL, Precision::Float64, ""};
  for (const Fp64Fallback f : {Fp64Fallback::Float32, Fp64Fallback::Reference, Fp64Fallback::None}) {
    if (!fp64 && f == Fp64Fallback::None) {
      CHECK_THROWS_AS(choose_compute(want, f), DeviceError);
      continue;
    }
    const ComputeChoice c = choose_compute(want, f);
    CHECK(c.fell_back == !fp64);
    if (fp64) {
      CHECK(c.compute.backend == Backend::OpenCL);
      CHECK(c.compute.precision == Precision::Float64);
    } else if (f == Fp64Fallback::Float32) {
      CHECK(c.compute.backend == Backend::OpenCL);
      CHECK(c.compute.precision == Precision::Float32);
    } else {
      CHECK(c.compute.backend == Backend::Reference);
    }
  }
  const ComputeChoice f32 = choose_compute({Backend::OpenCL, Precision::Float32, ""}, Fp64Fallback::Reference);
  CHECK(f32.compute.precision == Precision::Float32);
  CHECK_FALSE(f32.fell_back);
  const ComputeChoice ref = choose_compute({Backend::Reference, Precision::Float32, "no-such-device"}, Fp64Fallback::None);
  CHECK(ref.compute.backend == Backend::Reference);  // the device is never opened
  CHECK(precision_key(ref.compute) == "fp64");        // the reference is C++ double
  CHECK(backend_key(ref.compute) == "reference");
  CHECK(precision_key({Backend::OpenCL, Precision::Float32, ""}) == "fp32");
}
