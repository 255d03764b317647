// Simulated-scan and render timings on the host CPU (no OpenCL involved). Baseline: the bare
// iso-surface re-meshing (grid inside test, distances, marching tetrahedra, no projection),
// measured in the same run; the other stages are printed as ratios to it.
//
//   build/bench/scan_bench [--mesh OBJ] [--voxel M] [--repeats R] [--json]
#include "bench_main.hpp"
#include <baresa/render/image.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/render/render.hpp>
#include <baresa/scan/scan.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#ifdef _OPENMP
#include <omp.h>
#endif

using namespace baresa;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Timing {
  double wall = 1e300, cpu = 1e300;  // best of the repeats
};
Timing measure(int repeats, const std::function<void()>& f) {
  Timing t;
  for (int r = 0; r < repeats; ++r) {
    const double w0 = now(), c0 = cpu_now();
    f();
    t.wall = std::min(t.wall, now() - w0);
    t.cpu = std::min(t.cpu, cpu_now() - c0);
  }
  return t;
}

}  // namespace

static int run(int argc, char** argv) {
  std::string mesh_path = bench::makehuman_dir() + "/template.obj";
  double voxel = 0.01;
  int repeats = 3;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--mesh") && i + 1 < argc) mesh_path = argv[++i];
    else if (!std::strcmp(argv[i], "--voxel") && i + 1 < argc) voxel = bench::parse_positive(argv[++i], "--voxel");
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = static_cast<int>(bench::parse_int(argv[++i], "--repeats", 1));
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else {
      std::fprintf(stderr, "usage: scan_bench [--mesh OBJ] [--voxel M] [--repeats R] [--json]\n");
      return 2;
    }
  }
  try {
    const Mesh body = read_mesh(mesh_path);
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    RemeshOptions raw;
    raw.voxel = voxel;
    raw.project = false;
    Eigen::Index raw_vertices = 0, scan_vertices = 0;
    const Timing base = measure(repeats, [&] { raw_vertices = remesh_isosurface_detailed(body, raw).mesh.V.rows(); });
    ScanOptions plain;
    plain.voxel = voxel;
    const Timing projected = measure(repeats, [&] { scan_vertices = simulate_scan(body, plain).V.rows(); });
    ScanOptions full = plain;
    full.noise = 0.001;
    full.holes = 5;
    full.partial = true;
    full.seed = 1;
    Eigen::Index full_vertices = 0;
    const Timing everything = measure(repeats, [&] { full_vertices = simulate_scan(body, full).V.rows(); });
    RenderOptions ro;
    const Timing draw = measure(repeats, [&] { encode_png(render({body}, ro)); });

    if (json) {
      nlohmann::json j{{"device", "host CPU"}, {"threads", threads}, {"mesh", mesh_path},
                       {"mesh_vertices", body.V.rows()}, {"voxel", voxel},
                       {"remesh_raw_s", base.wall}, {"scan_s", projected.wall},
                       {"scan_partial_holes_noise_s", everything.wall}, {"render_800_s", draw.wall},
                       {"scan_vertices", scan_vertices}, {"scan_full_vertices", full_vertices}};
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::printf("device: host CPU, %d OpenMP threads; mesh %s (%lld vertices); voxel %.4g m\n",
                threads, mesh_path.c_str(), static_cast<long long>(body.V.rows()), voxel);
    std::printf("best of %d runs          wall s   cpu s   ratio (wall, to baseline)\n", repeats);
    std::printf("remesh, no projection   %7.3f %7.3f   1.00  (baseline; %lld vertices)\n", base.wall,
                base.cpu, static_cast<long long>(raw_vertices));
    std::printf("scan (project+relax)    %7.3f %7.3f   %.2f  (%lld vertices)\n", projected.wall,
                projected.cpu, projected.wall / base.wall, static_cast<long long>(scan_vertices));
    std::printf("+ partial, 5 holes, noise %5.3f %7.3f   %.2f  (%lld vertices)\n", everything.wall,
                everything.cpu, everything.wall / base.wall, static_cast<long long>(full_vertices));
    std::printf("render 800x800 + PNG    %7.3f %7.3f   %.2f\n", draw.wall, draw.cpu, draw.wall / base.wall);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scan_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("scan_bench", run, argc, argv); }
