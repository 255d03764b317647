// The OpenCL runtime layer on whatever device is present (PoCL in CI).
#include <baresa/cl/context.hpp>
#include <baresa/cl/device.hpp>
#include <baresa/core/error.hpp>
#include <cstdlib>
#include <doctest/doctest.h>
#include <vector>

using namespace baresa;

TEST_CASE("devices are enumerated and one is selected by default, index and name") {
  const auto devices = cl::enumerate_devices();
  REQUIRE(!devices.empty());
  for (size_t i = 0; i < devices.size(); ++i) {
    CHECK(devices[i].index == static_cast<int>(i));
    CHECK(!devices[i].name.empty());
    CHECK(devices[i].compute_units > 0);
  }
  unsetenv("BARESA_DEVICE");
  const auto& def = cl::select_device(devices, "");
  bool any_gpu = false;
  for (const auto& d : devices) any_gpu |= d.is_gpu();
  CHECK(def.is_gpu() == any_gpu);
  CHECK(cl::select_device(devices, "0").index == 0);
  // Case-insensitive substring of the device name.
  std::string upper = devices[0].name.substr(0, 4);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  CHECK(cl::select_device(devices, upper).index == 0);
  CHECK_THROWS_AS(cl::select_device(devices, "99"), UsageError);  // the caller's input: exit 2
  CHECK_THROWS_AS(cl::select_device(devices, "no-such-device-xyz"), UsageError);
  setenv("BARESA_DEVICE", "0", 1);
  CHECK(cl::select_device(devices, "").index == 0);
  setenv("BARESA_DEVICE", "no-such-device-xyz", 1);
  CHECK_THROWS_AS(cl::select_device(devices, ""), UsageError);
  unsetenv("BARESA_DEVICE");
}

TEST_CASE("a trivial kernel builds once and runs through the runtime layer") {
  cl::Context& ctx = cl::Context::get();
  const std::string src = R"CL(
    __kernel void axpy(const float a, __global const float* x, __global float* y, const int n) {
      const int i = get_global_id(0);
      if (i < n) y[i] = fma(a, x[i], y[i]);
    })CL";
  const cl::Program& p1 = ctx.program("axpy.cl", src);
  const cl::Program& p2 = ctx.program("axpy.cl", src);
  CHECK(&p1 == &p2);  // cached per (options, source)
  const int n = 1000;
  std::vector<float> x(n), y(n, 1.0f);
  for (int i = 0; i < n; ++i) x[i] = static_cast<float>(i);
  cl::Buffer bx(ctx, n * sizeof(float)), by(ctx, n * sizeof(float));
  bx.write(x);
  by.write(y);
  cl::Kernel k = p1.kernel("axpy");
  k.set_args(2.0f, bx, by, n);
  ctx.run(k, {1024});
  by.read(y);
  for (int i = 0; i < n; ++i) REQUIRE(y[i] == 2.0f * static_cast<float>(i) + 1.0f);
}

TEST_CASE("the embedded selftest kernel is available without the source tree") {
  CHECK(cl::embedded_kernel_source("selftest") != nullptr);
  CHECK(cl::embedded_kernel_source("no_such_kernel") == nullptr);
  cl::Context& ctx = cl::Context::get();
  const cl::Program& p = ctx.embedded_program("selftest");
  std::vector<int> out(64, 0);
  cl::Buffer b(ctx, out.size() * sizeof(int));
  cl::Kernel k = p.kernel("selftest_iota");
  k.set_args(b);
  ctx.run(k, {64});
  b.read(out);
  for (int i = 0; i < 64; ++i) CHECK(out[i] == i * i);
}

TEST_CASE("a broken kernel throws a DeviceError carrying the build log") {
  cl::Context& ctx = cl::Context::get();
  const std::string src = "__kernel void broken(__global float* x) { x[0] = undefined_symbol_42; }";
  try {
    ctx.program("broken.cl", src);
    FAIL("the broken kernel built");
  } catch (const DeviceError& e) {
    CHECK(std::string(e.what()).find("CL_BUILD_PROGRAM_FAILURE") != std::string::npos);
    CHECK(std::string(e.what()).find("broken.cl") != std::string::npos);
    CHECK(e.details().find("undefined_symbol_42") != std::string::npos);
  }
}

TEST_CASE("kernel argument errors carry the OpenCL error name") {
  cl::Context& ctx = cl::Context::get();
  const cl::Program& p = ctx.embedded_program("selftest");
  cl::Kernel k = p.kernel("selftest_iota");
  try {
    ctx.run(k, {16});  // argument 0 never set
    FAIL("ran with unset arguments");
  } catch (const DeviceError& e) {
    CHECK(std::string(e.what()).find("CL_INVALID_KERNEL_ARGS") != std::string::npos);
  }
  CHECK_THROWS_AS(p.kernel("no_such_function"), DeviceError);
}
