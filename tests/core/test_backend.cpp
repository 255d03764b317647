// The parsers of a computation's names (CLI --backend/--precision, Python backend=, method=,
// precision=): backend_from_string, precision_from_string, compute_request.
#include <doctest/doctest.h>

#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/backend.hpp>
#include <baresa/core/error.hpp>
#include <initializer_list>
#include <string>
#include <utility>

namespace {

// A name parser `parse(name, option)`: reads each (name, value) of `names`, reads back every
// value's to_string, and refuses `bad` with exactly `message` (which names `option`).
template <class Value, class Parse>
void check_name_parser(Parse parse, std::initializer_list<std::pair<const char*, Value>> names, const char* bad,
                       const char* option, const std::string& message) {
  for (const auto& [name, value] : names) {
    CHECK(parse(name, "x") == value);
    CHECK(parse(baresa::to_string(value), "x") == value);  // round trip
  }
  try {
    parse(bad, option);
    FAIL("no error");
  } catch (const baresa::InputError& e) {
    CHECK(std::string(e.what()) == message);
  }
}

}  // namespace

TEST_CASE("backend_from_string reads opencl and reference and names the option it refuses") {
  check_name_parser<baresa::Backend>(baresa::backend_from_string,
                                     {{"opencl", baresa::Backend::OpenCL}, {"reference", baresa::Backend::Reference}},
                                     "gpu", "--backend", "--backend: expected 'opencl' or 'reference', got 'gpu'");
}

TEST_CASE("precision_from_string reads fp32 and fp64 and names the option it refuses") {
  check_name_parser<baresa::Precision>(baresa::precision_from_string,
                                       {{"fp32", baresa::Precision::Float32}, {"fp64", baresa::Precision::Float64}},
                                       "double", "precision", "precision: expected 'fp32' or 'fp64', got 'double'");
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
