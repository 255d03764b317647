// backend_from_string: the one parser of a backend's name (CLI --backend, Python backend=).
#include <doctest/doctest.h>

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
