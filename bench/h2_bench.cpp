// Energy + gradient of a 5-point path on the MakeHuman body (13,380 vertices): OpenCL fp32 and
// fp64 against the C++ double reference, measured in the same run.
//
//   build/bench/h2_bench [--mesh OBJ] [--points N] [--repeats R] [--device SPEC] [--json]
#include "bench_main.hpp"
#include <baresa/cl/context.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh_io.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using namespace baresa;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// CPU time of the whole process (all threads, PoCL's workers included): robust against other
// processes competing for the cores, unlike wall time.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// A smooth, squat-like 5-point path: vertices below the hips move down and out, the arms
// swing, all growing linearly in time, plus a slow drift.
std::vector<Vertices> make_path(const Vertices& V, int N) {
  std::vector<Vertices> path;
  for (int i = 0; i < N; ++i) {
    const double t = double(i) / (N - 1);
    Vertices q = V;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      const double x = V(v, 0), y = V(v, 1), z = V(v, 2);
      const double below = std::max(0.0, -y);  // metres below the origin (hips)
      q(v, 1) = y - 0.15 * t * below;
      q(v, 2) = z + 0.10 * t * below * below;
      q(v, 0) = x + 0.05 * t * std::sin(3 * y) * (std::abs(x) > 0.2 ? 1.0 : 0.0);
      q(v, 2) += 0.02 * t;
    }
    path.push_back(q);
  }
  return path;
}

struct Row {
  std::string name;
  std::string device;
  double ms_energy = 0;
  double ms_grad = 0;
  double ms_grad_min = 0;
  double cpu_ms_grad = 0;  // mean process CPU time per energy + gradient
  double energy = 0;
  double rel_energy = 0;
  double rel_grad = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

static int run(int argc, char** argv) {
  std::string mesh_path;
  int N = 5, repeats = 20;
  bool json = false;
  std::string device;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") json = true;
    else if (a == "--mesh" && i + 1 < argc) mesh_path = argv[++i];
    else if (a == "--points" && i + 1 < argc) N = static_cast<int>(bench::parse_int(argv[++i], a, 2));
    else if (a == "--repeats" && i + 1 < argc) repeats = static_cast<int>(bench::parse_int(argv[++i], a, 1));
    else if (a == "--device" && i + 1 < argc) device = argv[++i];
    else {
      std::fprintf(stderr, "usage: h2_bench [--mesh OBJ] [--points N] [--repeats R] [--device SPEC] [--json]\n");
      return 2;
    }
  }
  if (mesh_path.empty()) {
    mesh_path = bench::makehuman_dir() + "/template.obj";
  }
  try {
    const Mesh mesh = read_mesh(mesh_path);
    const auto path = make_path(mesh.V, N);
    const H2Parameters params;  // (1, 1000, 100, 1, 1, 1)

    const H2Metric ref(mesh.F, mesh.V.rows(), params, {Backend::Reference, Precision::Float64, ""});
    std::vector<Vertices> g_ref;
    H2Terms t_ref;
    const double e_ref = ref.path_energy(path, &g_ref, &t_ref);

    auto measure = [&](const std::string& name, const H2Metric& G, int reps) {
      Row r;
      r.name = name;
      r.device = G.device_description();
      std::vector<Vertices> g;
      const double t_first = now();
      G.path_energy(path, &g);  // warm-up: program build, buffer allocation
      const double first = now() - t_first;
      std::vector<double> te, tg;
      double cpu = 0;
      for (int k = 0; k < reps; ++k) {
        double t0 = now();
        r.energy = G.path_energy(path);
        te.push_back(now() - t0);
        const double c0 = cpu_now();
        t0 = now();
        G.path_energy(path, &g);
        tg.push_back(now() - t0);
        cpu += cpu_now() - c0;
      }
      r.cpu_ms_grad = 1e3 * cpu / reps;
      r.ms_energy = 1e3 * median(te);
      r.ms_grad = 1e3 * median(tg);
      r.ms_grad_min = 1e3 * *std::min_element(tg.begin(), tg.end());
      r.rel_energy = std::abs(r.energy - e_ref) / std::abs(e_ref);
      double num = 0, den = 0;
      for (size_t i = 0; i < g.size(); ++i) {
        num += (g[i] - g_ref[i]).squaredNorm();
        den += g_ref[i].squaredNorm();
      }
      r.rel_grad = std::sqrt(num / den);
      if (!json)
        std::fprintf(stderr, "h2_bench: %s first call (build + allocation) %.3f s\n", name.c_str(),
                     first);
      return r;
    };

    std::vector<Row> rows;
    rows.push_back(measure("reference", ref, std::max(1, repeats / 10)));
    const H2Metric f32(mesh.F, mesh.V.rows(), params, {Backend::OpenCL, Precision::Float32, device});
    rows.push_back(measure("opencl-fp32", f32, repeats));
    if (cl::Context::get(device).device().fp64) {
      const H2Metric f64(mesh.F, mesh.V.rows(), params,
                         {Backend::OpenCL, Precision::Float64, device});
      rows.push_back(measure("opencl-fp64", f64, repeats));
    }

    const double base = rows[0].ms_grad;
    if (json) {
      nlohmann::json j;
      j["mesh"] = mesh_path;
      j["vertices"] = mesh.V.rows();
      j["faces"] = mesh.F.rows();
      j["points"] = N;
      j["params"] = {params.a0, params.a1, params.b1, params.c1, params.d1, params.a2};
      j["terms_reference"] = {{"a0", t_ref.a0}, {"a1", t_ref.a1}, {"b1", t_ref.b1},
                              {"c1", t_ref.c1}, {"d1", t_ref.d1}, {"a2", t_ref.a2}};
      for (const Row& r : rows)
        j["results"].push_back({{"name", r.name},
                                {"device", r.device},
                                {"ms_energy", r.ms_energy},
                                {"ms_energy_gradient", r.ms_grad},
                                {"ms_energy_gradient_min", r.ms_grad_min},
                                {"cpu_ms_energy_gradient", r.cpu_ms_grad},
                                {"speedup_vs_reference", base / r.ms_grad},
                                {"energy", r.energy},
                                {"rel_err_energy", r.rel_energy},
                                {"rel_err_gradient", r.rel_grad}});
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("H2 path energy, %lld vertices, %lld faces, N = %d, params (1,1000,100,1,1,1)\n",
                  static_cast<long long>(mesh.V.rows()), static_cast<long long>(mesh.F.rows()), N);
      std::printf("wall times: median over %d calls (min in brackets; reference: %d calls);\n"
                  "cpu: process CPU time per E+grad, all threads; speedup: median E+grad\n",
                  repeats, std::max(1, repeats / 10));
      std::printf("%-12s %-40s %8s %18s %9s %8s %9s %9s\n", "backend", "device", "E [ms]",
                  "E+grad [ms]", "cpu [ms]", "speedup", "rel.err E", "rel.err g");
      for (const Row& r : rows)
        std::printf("%-12s %-40s %8.2f %9.2f (%6.2f) %9.2f %7.1fx %9.1e %9.1e\n", r.name.c_str(),
                    r.device.c_str(), r.ms_energy, r.ms_grad, r.ms_grad_min, r.cpu_ms_grad,
                    base / r.ms_grad, r.rel_energy, r.rel_grad);
      std::printf("reference terms: a0 %.4g  a1 %.4g  b1 %.4g  c1 %.4g  d1 %.4g  a2 %.4g\n",
                  t_ref.a0, t_ref.a1, t_ref.b1, t_ref.c1, t_ref.d1, t_ref.a2);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "h2_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("h2_bench", run, argc, argv); }
