// Motion transfer benchmark: identity A's motion carried onto identity B with a latent model,
// against B's TRUE motion (the same joint rotations on B's body), for every test-split motion.
// Codes are least-squares encodings of the true frames (so the transfer rule alone is
// measured). Columns, mean vertex error over the frames after the first (mm):
//   transfer   the library's rule (model/transfer.hpp: β + (α_t − α_0));
//   swap       the shape-swap rule [pose(α_t); shape(β)] (the paper's reading), for reference;
//   best       the model's own best: B's true frames encoded and decoded (the floor).
//
//   build/bench/transfer_bench --model DIR [--fps F] [--frames K] [--seed S]
//   (a model trained on the shared MakeHuman data, e.g. `baresa train --body
//   ../shared/data/makehuman --identities 24 --motions train --pose-dims 130 --shape-dims 40
//   --seed 11`)
#include <baresa/core/deterministic_random.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/synth/body_source.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_main.hpp"

using namespace baresa;

int main(int argc, char** argv) {
  std::string model_dir;
  double fps = 15.0;
  int frames = 12;
  unsigned long long seed = 77;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "usage: transfer_bench --model DIR [--fps F] [--frames K] [--seed S]\n");
      return 2;
    }
    if (a == "--model") model_dir = argv[++i];
    else if (a == "--fps") fps = std::atof(argv[++i]);
    else if (a == "--frames") frames = std::atoi(argv[++i]);
    else if (a == "--seed") seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: transfer_bench --model DIR [--fps F] [--frames K] [--seed S]\n");
      return 2;
    }
  }
  if (model_dir.empty()) {
    std::fprintf(stderr, "transfer_bench: --model DIR is required (a model trained on the shared MakeHuman data)\n");
    return 2;
  }
  const synth::BodySource body = synth::open_body(bench::makehuman_dir());
  const LatentModel model = LatentModel::load(model_dir);
  if (model.num_vertices() != body.model.rest.V.rows()) {
    std::fprintf(stderr, "transfer_bench: the model has %lld vertices, the MakeHuman template %lld\n",
                 static_cast<long long>(model.num_vertices()), static_cast<long long>(body.model.rest.V.rows()));
    return 2;
  }
  DeterministicRandom rng(seed);
  const Eigen::VectorXd shape_a = synth::sample_shape(rng, body.model.num_shapes());
  const Eigen::VectorXd shape_b = synth::sample_shape(rng, body.model.num_shapes());
  std::printf("transfer_bench: model %d + %d dims, identities from seed %llu, %d frames at %.0f fps\n",
              model.pose_dims(), model.shape_dims(), seed, frames, fps);
  std::printf("  %-16s %-14s %-14s %-14s %-10s\n", "motion", "transfer mm", "swap mm", "best mm", "ratio");
  double worst_ratio = 0;
  for (const std::string& name : body.motion_selection("test")) {
    const synth::Motion m = body.motion(name, fps);
    const int K = std::min(frames, m.num_frames());
    PathCodes motion_a;
    std::vector<Vertices> truth_b;
    for (int t = 0; t < K; ++t) {
      motion_a.push_back(model.encode(synth::pose_body(body.model, shape_a, m.frames[t]).mesh.V));
      truth_b.push_back(synth::pose_body(body.model, shape_b, m.frames[t]).mesh.V);
    }
    const Eigen::VectorXd beta = model.encode(truth_b.front());
    const PathCodes moved = transfer_motion(model, motion_a, beta);
    double e_transfer = 0, e_swap = 0, e_best = 0;
    for (int t = 1; t < K; ++t) {
      e_transfer += (model.decode(moved[t]) - truth_b[t]).rowwise().norm().mean();
      e_swap += (model.decode(model.with_shape(motion_a[t], model.shape_part(beta))) - truth_b[t]).rowwise().norm().mean();
      e_best += (model.decode(model.encode(truth_b[t])) - truth_b[t]).rowwise().norm().mean();
    }
    const double k = K - 1;
    const double ratio = e_transfer / e_best;
    worst_ratio = std::max(worst_ratio, ratio);
    std::printf("  %-16s %-14.2f %-14.2f %-14.2f %-10.2f\n", name.c_str(), 1e3 * e_transfer / k, 1e3 * e_swap / k,
                1e3 * e_best / k, ratio);
  }
  std::printf("  worst ratio transfer / best: %.2f\n", worst_ratio);
  return 0;
}
