// Minimal use of an installed baresa: read a mesh, print its area and the OpenCL device.
#include <baresa/cl/context.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: minimal MESH\n");
    return 2;
  }
  try {
    const baresa::Mesh mesh = baresa::read_mesh(argv[1]);
    const baresa::MeshReport r = baresa::report(mesh);
    std::printf("%lld vertices, %lld faces, area %.6g\n", static_cast<long long>(r.vertices),
                static_cast<long long>(r.faces), r.area);
    std::printf("device: %s\n", baresa::cl::Context::get().device().name.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "minimal: %s\n", e.what());
    return 1;
  }
  return 0;
}
