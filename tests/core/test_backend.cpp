// The parsers of a computation's names (CLI --backend/--precision, Python backend=, method=,
// precision=): backend_from_string, precision_from_string, compute_request.
#include <doctest/doctest.h>

#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/backend.hpp>
#include <baresa/core/error.hpp>
#include <string>

TEST_CASE("backend_from_string reads opencl and reference and names the option it refuses") {
  CHECK(baresa::backend_from_string("opencl", "backend") == baresa::Backend::OpenCL);
  CHECK(baresa::backend_from_string("reference", "backend") == baresa::Backend::Reference);
  for (const baresa::Backend b : {baresa::Backend::OpenCL, baresa::Backend::Reference})
    CHECK(baresa::backend_from_string(baresa::to_string(b), "x") == b);  // round trip
  try {
    baresa::backend_from_string("gpu", "--backend");
    FAIL("no error");
  } catch (const baresa::InputError& e) {
    CHECK(std::string(e.what()) == "--backend: expected 'opencl' or 'reference', got 'gpu'");
  }
}

TEST_CASE("precision_from_string reads fp32 and fp64 and names the option it refuses") {
  CHECK(baresa::precision_from_string("fp32", "precision") == baresa::Precision::Float32);
  CHECK(baresa::precision_from_string("fp64", "precision") == baresa::Precision::Float64);
  for (const baresa::Precision p : {baresa::Precision::Float32, baresa::Precision::Float64})
    CHECK(baresa::precision_from_string(baresa::to_string(p), "x") == p);  // round trip
  try {
    baresa::precision_from_string("double", "precision");
    FAIL("no error");
  } catch (const baresa::InputError& e) {
    CHECK(std::string(e.what()) == "precision: expected 'fp32' or 'fp64', got 'double'");
  }
}

TEST_CASE("compute_request: the reference is double whatever is asked, auto falls back to fp32, fp64 does not") {
  using baresa::compute_request;
  const auto reference = compute_request("reference", "fp32", "dev");
  CHECK(reference.compute.backend == baresa::Backend::Reference);
  CHECK(reference.compute.precision == baresa::Precision::Float64);
  CHECK(reference.compute.device == "dev");
  const auto automatic = compute_request("opencl", "auto", "");
  CHECK(automatic.compute.backend == baresa::Backend::OpenCL);
  CHECK(automatic.compute.precision == baresa::Precision::Float64);
  CHECK(automatic.fallback == baresa::Fp64Fallback::Float32);
  const auto fp64 = compute_request("opencl", "fp64", "");
  CHECK(fp64.compute.precision == baresa::Precision::Float64);
  CHECK(fp64.fallback == baresa::Fp64Fallback::None);
  CHECK(compute_request("opencl", "fp32", "").compute.precision == baresa::Precision::Float32);
  // Names are checked without a device, and the messages name the caller's options.
  try {
    compute_request("opencl", "half", "", "method", "precision");
    FAIL("no error");
  } catch (const baresa::InputError& e) {
    CHECK(std::string(e.what()) == "precision: expected 'auto', 'fp32' or 'fp64', got 'half'");
  }
  CHECK_THROWS_WITH_AS(compute_request("gpu", "auto", "", "method"), "method: expected 'opencl' or 'reference', got 'gpu'",
                       baresa::InputError);
}
