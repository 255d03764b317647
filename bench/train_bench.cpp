// Latent model training on the shared MakeHuman data (issue "Latent body model"):
//   train split motions performed by 24 identities (seed 1) -> pose basis (n = 130),
//   40 identities (seed 2) in the rest pose -> shape basis (m = min(40, rank));
// reports n, m, wall time, peak RSS, and the basis' reach: mean and max vertex error of the
// least-squares projection of held-out frames (fresh identities, seed 3, test-split motions)
// onto span[pose_1..n | shape_1..m] for n in {10, 30, 60, 130}, m in {5, 16, 40}. The pose
// basis for n < 130 is the prefix of the trained one (tangent PCA is nested); the shape basis
// for each n is re-derived from the same geodesic velocities, G-orthogonal to pose_1..n, as
// training with that n would give.
//
// usage: build/bench/train_bench [--data DIR] [--identities K] [--samples K] [--shape-identities M]
//                                [--held-out-identities H] [--frames-per-sequence F] [--json FILE]
#include <baresa/core/progress.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <baresa/model/training.hpp>
#include <baresa/synth/body_source.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/resource.h>
#include <thread>

#include "bench_main.hpp"

using namespace baresa;

namespace {

double peak_rss_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;
}

struct ProjectionError {
  double mean = 0, max = 0;
};

// Least-squares projection error (Euclidean, per vertex) of frames onto q̄ + span B.
ProjectionError projection_error(const Eigen::VectorXd& qbar, const Eigen::MatrixXd& B, const std::vector<Vertices>& frames) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(B.rows(), B.cols());
  ProjectionError e;
  long count = 0;
  for (const Vertices& f : frames) {
    const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(f.data(), f.size()) - qbar;
    const Eigen::VectorXd r = d - Q * (Q.transpose() * d);
    for (Eigen::Index i = 0; i < r.size() / 3; ++i, ++count) {
      const double v = r.segment<3>(3 * i).norm();
      e.mean += v;
      e.max = std::max(e.max, v);
    }
  }
  e.mean /= std::max(1L, count);
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = bench::makehuman_dir();
  int identities = 24, samples = 0, shape_identities = 40, held_ids = 4, per_seq = 10;
  std::string json_out;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--data") data = v;
    else if (a == "--identities") identities = std::atoi(v.c_str());
    else if (a == "--samples") samples = std::atoi(v.c_str());
    else if (a == "--shape-identities") shape_identities = std::atoi(v.c_str());
    else if (a == "--held-out-identities") held_ids = std::atoi(v.c_str());
    else if (a == "--frames-per-sequence") per_seq = std::atoi(v.c_str());
    else if (a == "--json") json_out = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::FILE* cpu = popen("lscpu | grep 'Model name' | sed 's/.*: *//'", "r");
  char cpubuf[256] = "";
  if (cpu) {
    if (!std::fgets(cpubuf, sizeof cpubuf, cpu)) cpubuf[0] = 0;
    pclose(cpu);
  }
  std::string cpu_name(cpubuf);
  while (!cpu_name.empty() && cpu_name.back() == '\n') cpu_name.pop_back();

  const auto t0 = std::chrono::steady_clock::now();
  const synth::BodySource body = synth::open_body(data);
  BodyTrainingData d;
  d.identities = identities;
  d.seed = 1;
  d.motions = "train";
  d.shape_identities = shape_identities;
  d.shape_seed = 2;
  TrainingOptions o;
  o.pose_dims = 130;
  o.shape_dims = 40;
  o.max_samples = samples;
  o.seed = 1;
  TrainingReport rep;
  const LatentModel model = train_latent_model(body, d, o, &rep);
  const double train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double train_rss = peak_rss_mib();
  std::fprintf(stderr, "trained n = %d, m = %d in %.1f s, peak RSS %.0f MiB\n", model.pose_dims(), model.shape_dims(),
               train_seconds, train_rss);

  // Held-out frames: fresh identities in the test split, frames evenly spaced.
  const BodySequences held(body, draw_shapes(body, held_ids, 3), body.motion_selection("test"));
  std::vector<Vertices> frames;
  for (int s = 0; s < held.num_sequences(); ++s) {
    std::vector<int> which;
    const int T = held.num_frames(s);
    for (int k = 0; k < per_seq; ++k) {
      const int f = static_cast<int>((k + 0.5) * T / per_seq);
      if (which.empty() || which.back() < f) which.push_back(f);
    }
    for (const Vertices& v : held.frames(s, which)) frames.push_back(v);
  }
  const Eigen::VectorXd qbar = Eigen::Map<const Eigen::VectorXd>(model.template_mesh().V.data(), 3 * model.num_vertices());
  double template_err = 0;
  for (const Vertices& f : frames) template_err += (f - model.template_mesh().V).rowwise().norm().mean();
  template_err /= frames.size();

  // Shape bases per n from the training's geodesic velocities.
  const Eigen::MatrixXd& U = rep.shape_velocities;
  const H2Metric metric(model.faces(), model.num_vertices(), model.metric(), {Backend::Reference, Precision::Float64, ""});

  nlohmann::json rows = nlohmann::json::array();
  std::printf("# train_bench: MakeHuman %lld vertices, %d identities x train split, %d pose samples of %lld pairs, "
              "%d shape identities; CPU %s, %u hardware threads\n",
              static_cast<long long>(model.num_vertices()), identities, rep.pose_samples, rep.pose_pairs,
              shape_identities, cpu_name.c_str(), std::thread::hardware_concurrency());
  std::printf("# training: n = %d, m = %d, %.1f s wall, peak RSS %.0f MiB (pose %.1f s, shape %.1f s of which "
              "geodesics %.1f s)\n",
              model.pose_dims(), model.shape_dims(), train_seconds, train_rss, rep.pose_seconds, rep.shape_seconds,
              rep.geodesic_seconds);
  std::printf("# held out: %zu frames (%d fresh identities, test split); template alone: mean %.2f mm\n",
              frames.size(), held_ids, 1000 * template_err);
  std::printf("%5s %4s %14s %13s\n", "n", "m", "mean_err_mm", "max_err_mm");
  for (int n : {10, 30, 60, 130}) {
    if (n > model.pose_dims()) continue;
    const Eigen::MatrixXd Pn = model.pose_basis().leftCols(n);
    TangentPcaOptions so;
    so.max_dims = 40;
    so.progress = false;
    so.orthogonal_to = &Pn;
    const TangentPcaResult sr = tangent_pca(metric, model.template_mesh().V, U, so);
    for (int m : {0, 5, 16, 40}) {
      if (m > sr.basis.cols()) continue;
      Eigen::MatrixXd B(Pn.rows(), n + m);
      B << Pn, sr.basis.leftCols(m);
      const ProjectionError e = projection_error(qbar, B, frames);
      std::printf("%5d %4d %14.2f %13.2f\n", n, m, 1000 * e.mean, 1000 * e.max);
      std::fflush(stdout);
      rows.push_back({{"n", n}, {"m", m}, {"mean_err_mm", 1000 * e.mean}, {"max_err_mm", 1000 * e.max}});
    }
  }
  if (!json_out.empty()) {
    std::ofstream out(json_out);
    out << nlohmann::json{{"cpu", cpu_name},
                          {"vertices", model.num_vertices()},
                          {"pose_dims", model.pose_dims()},
                          {"shape_dims", model.shape_dims()},
                          {"pose_samples", rep.pose_samples},
                          {"train_seconds", train_seconds},
                          {"peak_rss_mib", train_rss},
                          {"template_err_mm", 1000 * template_err},
                          {"rows", rows}}
               .dump(2)
        << "\n";
  }
  return 0;
}
