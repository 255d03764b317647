// Cluster and grid approximations of the kernel sums against dense sums: relative error of D
// for monopole clusters (SumMethod::Clustered), first-order (dipole) cluster moments
// evaluated here in double over all cluster pairs (energy only: a measurement, not a method),
// and the grid Gauss transform (SumMethod::Grid), at several σ and κ = σ/h, on 27k-face
// bodies: the MakeHuman template against a scan (--body, --scan), or the built-in mannequin
// (rest pose against a shaped, posed body and against a near fit) when those are absent.
//
//   build/bench/cluster_bench [--body OBJ] [--scan PLY] [--resolution V] [--repeats R]
//
// Dipole moments: each cluster I (grid cell of side h) carries W_I = Σ a_i w_i and
// P_I = Σ a_i w_i (c_i - C_I)ᵀ, w = n (current) or n nᵀ (varifold, Frobenius product); a
// pair of clusters is expanded to first order about their centroids,
//   Σ_ij a_i b_j K(c_i - d_j) w_i·w_j ≈ K(Δ) W_I·W_J + ∇K(Δ)·(P_Iᵀ W_J - P_Jᵀ W_I),  Δ = C_I - D_J,
// which leaves an error of second order in h/σ.
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "varifold/varifold_detail.hpp"

#include "bench_main.hpp"

using namespace baresa;

namespace {

double seconds_of(const std::function<void()>& f, int repeats) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

struct Row {
  double d = 0, seconds = 0;
  long long clusters = 0;
};

Row run(const VarifoldOptions& o, const Mesh& S, const Mesh& T, int repeats) {
  VarifoldKernel k(o);
  auto target = k.prepare_target(T);
  Row r;
  Vertices g;
  r.d = k.distance(S, *target, &g);
  r.seconds = seconds_of([&] { k.distance(S, *target, &g); }, repeats);
  r.clusters = target->num_clusters();
  return r;
}

// Dipole cluster moments of one mesh (grid cells of side h anchored at `anchor`).
struct Dipoles {
  std::vector<Eigen::Vector3d> centroid;
  std::vector<Eigen::VectorXd> W;   // d
  std::vector<Eigen::MatrixXd> P;   // d x 3
};

Dipoles dipoles(const FaceSamples& s, double h, OrientationKernel k) {
  const varifold_detail::FaceClustering c = varifold_detail::cluster_faces(s, h);
  const int d = k == OrientationKernel::Current ? 3 : 9;
  Dipoles D;
  std::vector<double> area(static_cast<size_t>(c.count), 0.0);
  D.centroid.assign(static_cast<size_t>(c.count), Eigen::Vector3d::Zero());
  D.W.assign(static_cast<size_t>(c.count), Eigen::VectorXd::Zero(d));
  D.P.assign(static_cast<size_t>(c.count), Eigen::MatrixXd::Zero(d, 3));
  auto weight = [&](const Eigen::Vector3d& n) {
    Eigen::VectorXd w(d);
    if (d == 3) w = n;
    else
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) w[3 * a + b] = n[a] * n[b];
    return w;
  };
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const int I = c.cluster[static_cast<size_t>(i)];
    if (I < 0) continue;
    area[static_cast<size_t>(I)] += s.areas[i];
    D.centroid[static_cast<size_t>(I)] += s.areas[i] * Eigen::Vector3d(s.centers.row(i));
  }
  for (int I = 0; I < c.count; ++I) D.centroid[static_cast<size_t>(I)] /= area[static_cast<size_t>(I)];
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const int I = c.cluster[static_cast<size_t>(i)];
    if (I < 0) continue;
    const Eigen::VectorXd w = s.areas[i] * weight(Eigen::Vector3d(s.normals.row(i)));
    D.W[static_cast<size_t>(I)] += w;
    D.P[static_cast<size_t>(I)] +=
        w * (Eigen::Vector3d(s.centers.row(i)) - D.centroid[static_cast<size_t>(I)]).transpose();
  }
  return D;
}

double dipole_inner(const Dipoles& X, const Dipoles& Y, double sigma) {
  const double inv = 1.0 / (sigma * sigma);
  double sum = 0.0;
#pragma omp parallel for reduction(+ : sum) schedule(dynamic, 8)
  for (long long I = 0; I < static_cast<long long>(X.W.size()); ++I) {
    const Eigen::MatrixXd PtI = X.P[static_cast<size_t>(I)].transpose();  // 3 x d
    for (size_t J = 0; J < Y.W.size(); ++J) {
      const Eigen::Vector3d delta = X.centroid[static_cast<size_t>(I)] - Y.centroid[J];
      const double K = std::exp(-delta.squaredNorm() * inv);
      const Eigen::Vector3d gradK = -2.0 * inv * K * delta;
      const Eigen::Vector3d first = PtI * Y.W[J] - Y.P[J].transpose() * X.W[static_cast<size_t>(I)];
      sum += K * X.W[static_cast<size_t>(I)].dot(Y.W[J]) + gradK.dot(first);
    }
  }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    int resolution = 13400;
    int repeats = 2;
    std::string body = bench::makehuman_dir() + "/template.obj", scan;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--resolution" && i + 1 < argc) resolution = std::atoi(argv[++i]);
      else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
      else if (a == "--body" && i + 1 < argc) body = argv[++i];
      else if (a == "--scan" && i + 1 < argc) scan = argv[++i];
      else throw InputError("usage: cluster_bench [--body OBJ] [--scan PLY] [--resolution V] [--repeats R]");
    }
    std::vector<std::pair<std::string, std::pair<Mesh, Mesh>>> cases;
    if (!scan.empty() && std::filesystem::exists(body) && std::filesystem::exists(scan)) {
      cases.push_back({"scan", {read_mesh(body), read_mesh(scan)}});
      std::printf("# %s (%ld faces) against %s (%ld faces)\n", body.c_str(),
                  static_cast<long>(cases[0].second.first.num_faces()), scan.c_str(),
                  static_cast<long>(cases[0].second.second.num_faces()));
    } else {
      const synth::BodySource src = synth::open_body("mannequin", false, resolution);
      const Mesh S = src.model.rest;
      Eigen::VectorXd c = Eigen::VectorXd::Zero(src.model.num_shapes());
      c[0] = 1.0;
      const auto motion = src.motion("knees", 30.0, 11);
      cases.push_back({"far", {S, synth::pose_body(src.model, c, motion.frames.back()).mesh}});
      cases.push_back({"near", {S, synth::pose_body(src.model, 0.1 * c, motion.frames[1]).mesh}});
      std::printf("# mannequin %ld faces; source rest pose; far = shaped + knees frame 10, near = frame 1\n",
                  static_cast<long>(S.num_faces()));
    }
    {
      VarifoldOptions probe;
      probe.sigma = 0.1;
      std::printf("# device: %s (speed-up = dense seconds / method seconds, E + gradient, same run;\n"
                  "# dipole: energy only, double, all cluster pairs: no speed-up column)\n",
                  VarifoldKernel(probe).device_name().c_str());
    }
    std::printf("%-8s %-6s %-5s %-5s %10s %12s %12s %12s %10s %10s\n", "kernel", "sigma", "case", "kappa",
                "clusters", "monopole", "dipole", "grid_p8", "dense_s", "grid_x");
    for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold})
      for (double sigma : {0.4, 0.2})
        for (const auto& [name, meshes] : cases) {
          const Mesh& S = meshes.first;
          const Mesh& T = meshes.second;
          VarifoldOptions o;
          o.sigma = sigma;
          o.kernel = k;
          o.sum_method = SumMethod::Dense;
          const Row dense = run(o, S, T, repeats);
          const FaceSamples fs = face_samples(S), ft = face_samples(T);
          for (double kappa : {4.0, 8.0}) {
            o.sum_method = SumMethod::Clustered;
            o.cluster_ratio = kappa;
            const Row mono = run(o, S, T, repeats);
            const double h = sigma / kappa;
            const Dipoles ds = dipoles(fs, h, k), dt = dipoles(ft, h, k);
            const double dip = dipole_inner(ds, ds, sigma) - 2.0 * dipole_inner(ds, dt, sigma) +
                               dipole_inner(dt, dt, sigma);
            VarifoldOptions g = o;
            g.sum_method = SumMethod::Grid;
            g.grid_ratio = kappa;
            g.grid_order = 8;
            const Row grid = run(g, S, T, repeats);
            std::printf("%-8s %-6.3g %-5s %-5.3g %10lld %12.2e %12.2e %12.2e %10.4f %10.1f\n", to_string(k), sigma,
                        name.c_str(), kappa, mono.clusters, std::abs(mono.d - dense.d) / dense.d,
                        std::abs(dip - dense.d) / dense.d, std::abs(grid.d - dense.d) / dense.d, dense.seconds,
                        dense.seconds / grid.seconds);
            std::fflush(stdout);
          }
        }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "cluster_bench: error: " << e.what() << "\n";
    return 2;
  }
}
