// libFuzzer target: the mesh validators and the report on meshes built from arbitrary bytes:
// byte 0 = number of vertices (mod 32), then 3 doubles per vertex, then int32 face indices
// (3 per face) until the bytes run out. Whatever passes validate() must be safe to report.
#include <baresa/core/mesh_checks.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_report.hpp>
#include <cstring>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t nv = data[0] % 32;
  std::size_t at = 1;
  baresa::Mesh m;
  m.V.resize(static_cast<Eigen::Index>(nv), 3);
  for (std::size_t i = 0; i < nv * 3; ++i) {
    double x = 0;
    if (at + 8 <= size) std::memcpy(&x, data + at, 8);
    at += 8;
    m.V.data()[i] = x;
  }
  const std::size_t nf = at < size ? (size - at) / 12 : 0;
  m.F.resize(static_cast<Eigen::Index>(nf), 3);
  for (std::size_t i = 0; i < nf * 3; ++i) {
    std::int32_t v;
    std::memcpy(&v, data + at + 4 * i, 4);
    m.F.data()[i] = v;
  }
  baresa::fuzz::expect_input_error_only([&] {
    baresa::validate(m, "fuzz mesh");
    (void)baresa::report(m);
    (void)baresa::face_areas(m);
    baresa::validate_precision(m.V, baresa::Precision::Float32, "fuzz mesh");
    baresa::validate_nondegenerate(m, "fuzz mesh");
  });
  return 0;
}
