// Kernel varifold throughput and the cost of each sum method against dense sums.
//
// Part 1 (sizes): D_σ(S,T) with <T,T> prepared, energy alone and energy + gradient, dense
// and truncated, against a straightforward OpenMP C++ double loop measured in the same run.
// Pairs per evaluation: |S|·(|S| + |T|) (the S-S and S-T sums).
// Part 2 (bodies): the MakeHuman template (26,756 faces) against a scan (--scan, e.g. one of
// `baresa synth scans --topology alt/female_generic --noise 2 --holes 3`), E + gradient at
// each --body-sigmas for the current and the varifold: every method (dense, truncated, grid,
// and what auto picks) with its seconds, speed-up over the dense row of the same run,
// relative error of D and of the gradient against dense, and the bound it reports.
//
//   build/bench/varifold_bench [--sizes 4000,20000,80000] [--sigma 0.1] [--body OBJ]
//                              [--scan PLY] [--body-sigmas 0.4,0.2,0.1,0.05,0.025]
//                              [--sum-methods dense,truncated,grid,auto] [--kernels current,varifold]
//                              [--mannequin 13500] [--skip-sizes] [--device SPEC] [--json]
//
// Sizes use body-like surfaces (a bumpy closed capsule of ~1.7 m, N faces; T another one of
// M = N faces). Without --scan, part 2 uses alt/female_generic.obj of the shared data (a
// re-meshed body in the rest pose) and the built-in mannequin against a reshaped copy.
#include "bench_main.hpp"
#include <baresa/cl/context.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/synth/mannequin.hpp>
#include <baresa/varifold/varifold.hpp>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace baresa;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A closed, body-sized surface: a capsule of `rings` x `segments` quads (two triangles
// each) on an ellipsoid 0.35 x 1.7 x 0.25 m with bumps, `phase` changing the bumps.
Mesh body_like(int faces, double phase) {
  const int segments = std::max(8, static_cast<int>(std::sqrt(faces / 2.0 / 2.0)));
  const int rings = std::max(3, faces / (2 * segments) + 1);
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>((rings - 1) * segments + 2), 3);
  auto point = [&](double th, double ph) {
    const double bump = 1.0 + 0.12 * std::sin(5 * th + phase) * std::cos(3 * ph) +
                        0.05 * std::sin(13 * th - 2 * phase) * std::sin(7 * ph);
    return Eigen::Vector3d(0.175 * bump * std::sin(th) * std::cos(ph), 0.85 * std::cos(th),
                           0.125 * bump * std::sin(th) * std::sin(ph));
  };
  m.V.row(0) = point(0, 0);
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s)
      m.V.row(1 + (r - 1) * segments + s) = point(M_PI * r / rings, 2 * M_PI * s / segments);
  m.V.row(m.V.rows() - 1) = point(M_PI, 0);
  std::vector<Eigen::Vector3i> f;
  const int last = static_cast<int>(m.V.rows()) - 1;
  auto id = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) f.push_back({0, id(1, s + 1), id(1, s)});
  for (int r = 1; r < rings - 1; ++r)
    for (int s = 0; s < segments; ++s) {
      f.push_back({id(r, s), id(r, s + 1), id(r + 1, s)});
      f.push_back({id(r, s + 1), id(r + 1, s + 1), id(r + 1, s)});
    }
  for (int s = 0; s < segments; ++s) f.push_back({last, id(rings - 1, s), id(rings - 1, s + 1)});
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

// --- Baseline: a straightforward OpenMP C++ double loop over face samples --------------
struct Plain {
  std::vector<double> c, n, a;  // AoS xyz
};
Plain plain(const FaceSamples& s) {
  Plain p;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      p.c.push_back(s.centers(i, k));
      p.n.push_back(s.normals(i, k));
    }
    p.a.push_back(s.areas[i]);
  }
  return p;
}

// Rows [0, rows) of <S,S> - 2<S,T> (energy) and, with grad, dD/d(c,n,a) of those rows.
double baseline(const Plain& S, const Plain& T, int rows, double sigma, bool grad,
                std::vector<double>& g) {
  const double inv = 1.0 / (sigma * sigma);
  const int ns = static_cast<int>(S.a.size()), nt = static_cast<int>(T.a.size());
  g.assign(static_cast<size_t>(rows) * 7, 0.0);
  double total = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : total)
  for (int i = 0; i < rows; ++i) {
    const double* ci = &S.c[3 * i];
    const double* ni = &S.n[3 * i];
    double e = 0, gc[3] = {0, 0, 0}, gn[3] = {0, 0, 0};
    for (int set = 0; set < 2; ++set) {
      const Plain& Y = set ? T : S;
      const int m = set ? nt : ns;
      const double sign = set ? -2.0 : 1.0;
      for (int j = 0; j < m; ++j) {
        const double dx = ci[0] - Y.c[3 * j], dy = ci[1] - Y.c[3 * j + 1], dz = ci[2] - Y.c[3 * j + 2];
        const double t = ni[0] * Y.n[3 * j] + ni[1] * Y.n[3 * j + 1] + ni[2] * Y.n[3 * j + 2];
        const double wK = sign * Y.a[j] * std::exp(-(dx * dx + dy * dy + dz * dz) * inv);
        e += wK * t * t;
        if (grad) {
          const double kk = wK * t * t, kd = 2 * wK * t;
          gc[0] += kk * dx, gc[1] += kk * dy, gc[2] += kk * dz;
          gn[0] += kd * Y.n[3 * j], gn[1] += kd * Y.n[3 * j + 1], gn[2] += kd * Y.n[3 * j + 2];
        }
      }
    }
    total += S.a[i] * e;
    if (grad) {
      double* gi = &g[7 * static_cast<size_t>(i)];
      for (int k = 0; k < 3; ++k) gi[k] = -4 * S.a[i] * inv * gc[k], gi[3 + k] = 2 * S.a[i] * gn[k];
      gi[6] = 2 * e;
    }
  }
  return total;
}

// Seconds per call of f: one warm-up call, then repeats until `budget` seconds (at least 3);
// the fastest call (the machine is shared: the minimum is the least disturbed estimate).
template <class F>
double seconds_per_call(F&& f, double budget = 1.5) {
  f();
  int calls = 0;
  const double t0 = now();
  double t = t0, best = 1e300;
  while (calls < 3 || t - t0 < budget) {
    const double a = now();
    f();
    ++calls;
    t = now();
    best = std::min(best, t - a);
  }
  return best;
}

struct Row {
  std::string what;
  std::string method;  // the method that ran (never "auto": auto rows say what it picked)
  std::string precision = "fp32";
  long long n = 0, m = 0;
  bool gradient = false;
  double sigma = 0;
  std::string kernel = "varifold";
  double seconds = 0, cpu_seconds = 0, pairs_per_s = 0, baseline_pairs_per_s = 0, vs_dense = 0;
  double rel_error = -1, grad_rel_error = -1, bound = -1, distance = 0;
  std::string note;
};

double cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::vector<double> parse_list(const std::string& s, const std::string& option) {
  std::vector<double> v;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ',')) v.push_back(bench::parse_positive(tok, option));
  return v;
}

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> v;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ',')) v.push_back(static_cast<int>(bench::parse_int(tok, "--sizes", 1)));
  return v;
}

}  // namespace

static int run(int argc, char** argv) {
  bool json = false, skip_sizes = false;
  std::string sizes_arg = "4000,20000,80000", body, scan, device, sigmas_arg = "0.4,0.2,0.1,0.05,0.025";
  std::string methods_arg = "dense,truncated,grid,auto", kernels_arg = "current,varifold";
  double sigma = 0.1;
  int mannequin_vertices = 13500;
  const std::string mh = bench::makehuman_dir();
  body = mh + "/template.obj";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return bench::option_value(argc, argv, i); };
    if (a == "--json") json = true;
    else if (a == "--skip-sizes") skip_sizes = true;
    else if (a == "--sizes") sizes_arg = next();
    else if (a == "--sigma") sigma = bench::parse_positive(next(), a);
    else if (a == "--body") body = next();
    else if (a == "--scan" || a == "--body-target") scan = next();
    else if (a == "--body-sigmas") sigmas_arg = next();
    else if (a == "--body-sigma") sigmas_arg = next();
    else if (a == "--sum-methods") methods_arg = next();
    else if (a == "--methods") {  // the old name: the sum methods are --sum-methods everywhere
      std::cerr << "varifold_bench: --methods is now --sum-methods\n";
      return 2;
    }
    else if (a == "--kernels") kernels_arg = next();
    else if (a == "--device") device = next();
    else if (a == "--mannequin") mannequin_vertices = static_cast<int>(bench::parse_int(next(), a, 500));
    else {
      std::cerr << "usage: varifold_bench [--sizes N,N,..] [--sigma S] [--skip-sizes] [--body OBJ] [--scan PLY]\n"
                   "                      [--body-sigmas S,S,..] [--mannequin VERTICES] [--sum-methods M,M,..]\n"
                   "                      [--kernels K,K] [--device SPEC] [--json]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  const std::vector<double> body_sigmas = parse_list(sigmas_arg, "--body-sigmas");
  std::vector<SumMethod> methods;
  std::vector<OrientationKernel> kernels;
  {
    std::stringstream in(methods_arg);
    std::string tok;
    while (std::getline(in, tok, ',')) methods.push_back(sum_method_from_string(tok));
    std::stringstream kin(kernels_arg);
    while (std::getline(kin, tok, ',')) kernels.push_back(orientation_kernel_from_string(tok));
  }
  if (scan.empty()) scan = mh + "/alt/female_generic.obj";
  const std::string device_name = cl::Context::get(device).device().name;
  std::vector<Row> rows;

  auto opts = [&](double s, SumMethod m, Precision p = Precision::Float32) {
    VarifoldOptions o;
    o.sigma = s;
    o.sum_method = m;
    o.compute.device = device;
    o.compute.precision = p;
    return o;
  };

  for (int n : skip_sizes ? std::vector<int>{} : parse_sizes(sizes_arg)) {
    const Mesh S = body_like(n, 0.0), T = body_like(n, 0.4);
    const long long ns = S.num_faces(), nt = T.num_faces(), pairs = ns * (ns + nt);
    const Plain ps = plain(face_samples(S)), pt = plain(face_samples(T));
    // Baseline on a row subset (~4e8 pairs at most), scaled to pairs/s.
    const int brows = static_cast<int>(std::min<long long>(ns, std::max<long long>(64, 400000000LL / (ns + nt))));
    std::vector<double> g;
    for (bool grad : {false, true}) {
      const double tb = seconds_per_call([&] { baseline(ps, pt, brows, sigma, grad, g); }, 0.5);
      const double base_pps = brows * static_cast<double>(ns + nt) / tb;
      // fp32 dense and truncated, and fp64 dense (Precision::Float64, rows up to 20k faces).
      double fp32_dense_t = 0;
      for (int mode = 0; mode < 3; ++mode) {
        const bool truncate = mode == 1, fp64 = mode == 2;
        if (fp64 && (ns > 20000 || !cl::Context::get(device).device().fp64)) continue;
        VarifoldKernel vk(opts(sigma, truncate ? SumMethod::Truncated : SumMethod::Dense,
                               fp64 ? Precision::Float64 : Precision::Float32));
        const auto target = vk.prepare_target(T);
        Vertices grad_v;
        const double t = seconds_per_call([&] { vk.distance(S, *target, grad ? &grad_v : nullptr); });
        Row r;
        r.what = "body-like";
        r.method = to_string(target->sum_method());
        r.sigma = sigma;
        if (fp64) {
          r.precision = "fp64";
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.1fx the fp32 dense time", t / fp32_dense_t);
          r.note = buf;
        }
        if (mode == 0) fp32_dense_t = t;
        r.n = ns, r.m = nt, r.gradient = grad, r.seconds = t;
        r.pairs_per_s = pairs / t;
        r.baseline_pairs_per_s = base_pps;
        if (brows < ns) r.note += (r.note.empty() ? "" : "; ") + std::string("baseline on ") + std::to_string(brows) + " rows";
        rows.push_back(r);
        if (!json)
          std::fprintf(stderr, "  done N=%lld %s %s %s\n", ns, grad ? "energy+grad" : "energy",
                       r.method.c_str(), r.precision.c_str());
      }
    }
  }

  // Bodies: every method against the dense row of the same run, E + gradient.
  std::vector<std::pair<std::string, std::pair<Mesh, Mesh>>> bodies;
  if (std::filesystem::exists(body) && std::filesystem::exists(scan))
    bodies.push_back({std::filesystem::path(body).filename().string() + " vs " +
                          std::filesystem::path(scan).filename().string(),
                      {read_mesh(body), read_mesh(scan)}});
  else {
    // The built-in mannequin (uniformly meshed body, ~27k faces) against a reshaped copy.
    const synth::BodyModel model = synth::make_mannequin({mannequin_vertices});
    Eigen::VectorXd c = Eigen::VectorXd::Zero(model.num_shapes());
    if (c.size() > 0) c[0] = 0.3;
    if (c.size() > 1) c[1] = -0.2;
    bodies.push_back({"mannequin vs reshaped", {model.rest, model.output_mesh(model.shaped_vertices(c))}});
  }
  for (const auto& [name, meshes] : bodies) {
    const Mesh& S = meshes.first;
    const Mesh& T = meshes.second;
    const long long ns = S.num_faces(), nt = T.num_faces(), pairs = ns * (ns + nt);
    for (OrientationKernel kernel : kernels)
      for (double s : body_sigmas) {
        double dense_t = 0, dense_d = 0;
        Vertices gd;
        for (SumMethod m : methods) {
          VarifoldOptions o = opts(s, m);
          o.kernel = kernel;
          VarifoldKernel vk(o);
          std::shared_ptr<const VarifoldKernel::Target> target;
          try {
            target = vk.prepare_target(T);
          } catch (const InputError& e) {  // e.g. a grid too large at fine σ
            if (!json) std::fprintf(stderr, "  %s sigma %g %s: %s\n", to_string(kernel), s, to_string(m), e.what());
            continue;
          }
          Vertices gv;
          VarifoldBreakdown b;
          const double c0 = cpu_now();
          int calls = 0;
          const double t = seconds_per_call([&] {
            b = vk.breakdown(S, *target, &gv);
            ++calls;
          }, 1.0);
          const double cpu = (cpu_now() - c0) / calls;
          Row r;
          r.what = name;
          r.method = std::string(to_string(target->sum_method()));
          if (m == SumMethod::Auto) r.method = "auto: " + r.method;
          if (target->sum_method() == SumMethod::Grid) {
            char buf[48];
            std::snprintf(buf, sizeof buf, " k=%g p=%d", target->grid_ratio(), target->grid_order());
            r.method += buf;
          }
          r.kernel = to_string(kernel);
          r.sigma = s;
          r.n = ns, r.m = nt, r.gradient = true, r.seconds = t, r.cpu_seconds = cpu;
          r.pairs_per_s = pairs / t;
          r.distance = b.distance();
          r.bound = b.error_bound / std::abs(b.distance());
          if (m == SumMethod::Dense) {
            dense_t = t, dense_d = b.distance(), gd = gv;
          } else if (dense_t > 0) {
            r.vs_dense = dense_t / t;
            r.rel_error = std::abs(b.distance() - dense_d) / std::abs(dense_d);
            r.grad_rel_error = (gv - gd).norm() / gd.norm();
          }
          rows.push_back(r);
          if (!json)
            std::fprintf(stderr, "  done %s sigma %g %s: %.4f s\n", to_string(kernel), s, r.method.c_str(), t);
        }
      }
  }

  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  if (json) {
    nlohmann::json out = {{"device", device_name}, {"sigma", sigma}, {"load_average_1min", load[0]},
                          {"threads", omp_get_max_threads()}, {"rows", nlohmann::json::array()}};
    for (const Row& r : rows)
      out["rows"].push_back({{"mesh", r.what}, {"method", r.method}, {"kernel", r.kernel}, {"sigma", r.sigma},
                             {"n", r.n}, {"m", r.m}, {"gradient", r.gradient},
                             {"precision", r.precision}, {"seconds", r.seconds}, {"cpu_seconds", r.cpu_seconds},
                             {"pairs_per_s", r.pairs_per_s},
                             {"baseline_pairs_per_s", r.baseline_pairs_per_s},
                             {"speedup_vs_baseline", r.baseline_pairs_per_s > 0 ? r.pairs_per_s / r.baseline_pairs_per_s : 0.0},
                             {"speedup_vs_dense", r.vs_dense}, {"distance", r.distance},
                             {"rel_error_vs_dense", r.rel_error}, {"gradient_rel_error_vs_dense", r.grad_rel_error},
                             {"bound_relative_to_d", r.bound}, {"note", r.note}});
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("varifold_bench on %s (OpenMP baseline and grid: %d threads, C++ double); load average %.2f at the end\n",
              device_name.c_str(), omp_get_max_threads(), load[0]);
  std::printf("pairs per evaluation = N*(N+M); truncated and grid rows count the same (dense-equivalent) pairs;\n"
              "s/eval = fastest call, cpu s = mean user+sys per call (all threads); vs dense = dense row's s/eval over this row's\n\n");
  std::printf("| mesh | kernel | sigma | N | M | terms | method | prec | s/eval | cpu s | pairs/s | vs baseline | vs dense | rel err D | rel err grad | bound/D | note |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    char base[32] = "-", dense[32] = "-", err[32] = "-", gerr[32] = "-", bound[32] = "-";
    if (r.baseline_pairs_per_s > 0) std::snprintf(base, sizeof base, "%.1fx", r.pairs_per_s / r.baseline_pairs_per_s);
    if (r.vs_dense > 0) std::snprintf(dense, sizeof dense, "%.1fx", r.vs_dense);
    if (r.rel_error >= 0) std::snprintf(err, sizeof err, "%.2g", r.rel_error);
    if (r.grad_rel_error >= 0) std::snprintf(gerr, sizeof gerr, "%.2g", r.grad_rel_error);
    if (r.bound >= 0) std::snprintf(bound, sizeof bound, "%.2g", r.bound);
    std::printf("| %s | %s | %.3g | %lld | %lld | %s | %s | %s | %.4f | %.4f | %.3g | %s | %s | %s | %s | %s | %s |\n",
                r.what.c_str(), r.kernel.c_str(), r.sigma, r.n, r.m, r.gradient ? "energy+grad" : "energy",
                r.method.c_str(), r.precision.c_str(), r.seconds, r.cpu_seconds, r.pairs_per_s, base, dense, err,
                gerr, bound, r.note.c_str());
  }
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("varifold_bench", run, argc, argv); }
