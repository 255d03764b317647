// Clustered (multiscale) kernel sums against dense: relative error of D and speed-up, for
// several σ and κ, on 27k-face bodies at the start (rest-pose template against a posed,
// shaped scan) and near the end (a close fit) of a registration.
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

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

}  // namespace

int main(int argc, char** argv) {
  try {
    int resolution = 13400;
    int repeats = 2;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--resolution" && i + 1 < argc) resolution = std::atoi(argv[++i]);
      else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
      else throw InputError("usage: cluster_bench [--resolution V] [--repeats R]");
    }
    const synth::BodySource body = synth::open_body("mannequin", false, resolution);
    const Mesh S = body.model.rest;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(body.model.num_shapes());
    c[0] = 1.0;
    const auto motion = body.motion("knees", 30.0, 11);
    const Mesh posed = synth::pose_body(body.model, c, motion.frames.back()).mesh;
    const Mesh near = synth::pose_body(body.model, 0.1 * c, motion.frames[1]).mesh;
    std::printf("# mannequin %ld faces; source rest pose; far = shaped + knees frame 10, near = frame 1\n",
                static_cast<long>(S.num_faces()));
    {
      VarifoldOptions probe;
      probe.sigma = 0.1;
      std::printf("# device: %s (speed-up = dense seconds / clustered seconds, same run)\n",
                  VarifoldKernel(probe).device_name().c_str());
    }
    std::printf("%-8s %-6s %-5s %-5s %10s %10s %10s %10s\n", "kernel", "sigma", "case", "kappa",
                "clusters", "rel_err", "dense_s", "speedup");
    for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold})
      for (double sigma : {0.4, 0.2, 0.1})
        for (int which = 0; which < 2; ++which) {
          const Mesh& T = which == 0 ? posed : near;
          VarifoldOptions o;
          o.sigma = sigma;
          o.kernel = k;
          o.method = SumMethod::Dense;
          const Row dense = run(o, S, T, repeats);
          for (double kappa : {4.0, 8.0, 16.0}) {
            o.method = SumMethod::Clustered;
            o.cluster_ratio = kappa;
            const Row r = run(o, S, T, repeats);
            std::printf("%-8s %-6.3g %-5s %-5.3g %10lld %10.2e %10.4f %10.1f\n", to_string(k), sigma,
                        which == 0 ? "far" : "near", kappa, r.clusters,
                        std::abs(r.d - dense.d) / dense.d, dense.seconds, dense.seconds / r.seconds);
            std::fflush(stdout);
          }
        }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "cluster_bench: error: " << e.what() << "\n";
    return 2;
  }
}
