// Sequence registration benchmark: sequences of scans simulated from a held-out identity in a
// test-split motion (shape seed 9001 like register_bench; frames at --fps), each scan as
// register_bench makes them (2 mm noise along normals, 3 holes; on the full MakeHuman template
// carried to one of the four other topologies of the shared data, on the low-resolution one an
// iso-surface at 1.5 cm), registered as one latent path by the library's defaults. Per frame:
// the vertex error to the truth, the model's floor (least-squares code of the truth), the
// single-scan registration of the same scan (register_scan, every --single-th frame), seconds.
// Over the sequence: the mean second difference |α_{k+1} − 2 α_k + α_{k−1}| of the path against
// that of the independent registrations (when every frame has one).
//
//   build/bench/sequence_bench --model DIR [--motion NAME] [--frames T] [--fps F] [--start K]
//       [--topology I] [--temporal-weight T] [--window W] [--single K] [--warm-stages S]
//       [--warm-iterations I] [--window-iterations I] [--search-ratio R] [--cut K] [--drop K]
//       [--no-sequence] [--json]
//   --single K: the single-scan registration of every K-th frame (0: none); --no-sequence: those
//   alone; --cut K: frame K loses its left arm (faces beyond 20 cm of its outermost left point);
//   --drop K: frame K is missing (bridged).
//   --model: a model trained on the shared MakeHuman data (full or --template low).
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "bench_main.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


int main(int argc, char** argv) {
  std::string model_dir, motion_name;
  int frames = 12, start = 0, topology_index = 0, single_every = 1, window = -1;
  int warm_stages = -1, warm_iterations = -1, window_iterations = -1, cut_frame = -1, drop_frame = -1;
  bool run_sequence = true;
  double fps = 15.0, weight = -1, search_ratio = -1;
  bool as_json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sequence_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--model") model_dir = next();
    else if (a == "--motion") motion_name = next();
    else if (a == "--frames") frames = std::atoi(next().c_str());
    else if (a == "--fps") fps = std::atof(next().c_str());
    else if (a == "--start") start = std::atoi(next().c_str());
    else if (a == "--topology") topology_index = std::atoi(next().c_str());
    else if (a == "--temporal-weight") weight = std::atof(next().c_str());
    else if (a == "--window") window = std::atoi(next().c_str());
    else if (a == "--single") single_every = std::atoi(next().c_str());
    else if (a == "--warm-stages") warm_stages = std::atoi(next().c_str());
    else if (a == "--warm-iterations") warm_iterations = std::atoi(next().c_str());
    else if (a == "--window-iterations") window_iterations = std::atoi(next().c_str());
    else if (a == "--search-ratio") search_ratio = std::atof(next().c_str());
    else if (a == "--cut") cut_frame = std::atoi(next().c_str());
    else if (a == "--drop") drop_frame = std::atoi(next().c_str());
    else if (a == "--no-sequence") run_sequence = false;
    else if (a == "--json") as_json = true;
    else {
      std::fprintf(stderr, "usage: sequence_bench --model DIR [--motion NAME] [--frames T] [--fps F] [--start K] "
                           "[--topology I] [--temporal-weight T] [--window W] [--single K] [--warm-stages S] "
                           "[--warm-iterations I] [--window-iterations I] [--search-ratio R] [--cut K] [--drop K] [--no-sequence] [--json]\n");
      return 2;
    }
  }
  if (model_dir.empty() || frames < 1 || !(fps > 0) || single_every < 0) {
    std::fprintf(stderr, "sequence_bench: --model DIR is required; --frames >= 1, --fps > 0, --single >= 0\n");
    return 2;
  }
  const char* shared = std::getenv("BARESA_SHARED_DIR");
  const std::string mh = std::string(shared ? shared : "../shared") + "/data/makehuman";
  const bool verbose = std::getenv("BENCH_PROGRESS") != nullptr;
  set_progress_enabled(verbose);
  const LatentModel model = LatentModel::load(model_dir);
  synth::BodySource source = synth::open_body(mh, false);
  auto vertices = [](const synth::BodySource& b) { return b.model.output_mesh(b.model.rest.V).V.rows(); };
  const bool low = vertices(source) != model.num_vertices();
  if (low) source = synth::open_body(mh, true);
  if (vertices(source) != model.num_vertices()) {
    std::fprintf(stderr, "sequence_bench: the model's template is neither MakeHuman template\n");
    return 2;
  }
  const std::vector<std::string> motions = source.motion_selection("test");
  if (motion_name.empty()) motion_name = motions.front();
  const synth::Motion m = source.motion(motion_name, fps);
  if (start < 0 || start + frames > m.num_frames()) {
    std::fprintf(stderr, "sequence_bench: %s has %d frames at %g fps\n", motion_name.c_str(), m.num_frames(), fps);
    return 2;
  }
  const std::vector<std::string> topologies = {"alt/male_generic", "alt/female_generic", "alt/male_muscle_13290",
                                               "alt/female_muscle_13442"};
  const std::string topology = low ? "iso-surface" : topologies[topology_index % topologies.size()];
  DeterministicRandom rng(9001);  // fresh identities
  const Eigen::VectorXd shape = synth::sample_shape(rng, source.model.num_shapes());
  std::vector<Mesh> truths, scans;
  for (int k = 0; k < frames; ++k) {
    const Mesh truth = synth::pose_body(source.model, shape, m.frames[start + k]).mesh;
    ScanOptions so;
    so.voxel = 0.015;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 100 + k;
    if (low) {
      scans.push_back(simulate_scan(truth, so));
    } else {
      const synth::SurfaceBinding binding = synth::load_makehuman_binding(mh, topology, truth.F.rows());
      const Mesh surface{binding.apply(truth.V, truth.F), binding.output_faces};
      scans.push_back(scan_meshed_surface(surface, binding.faces, binding.bary, so).mesh);
    }
    if (k == cut_frame) {  // the left arm cut off: every face beyond 20 cm of the outermost left point (+X)
      Mesh& scan = scans.back();
      const double cut = scan.V.col(0).maxCoeff() - 0.20;
      std::vector<int> keep;
      for (Eigen::Index f = 0; f < scan.F.rows(); ++f)
        if ((scan.V(scan.F(f, 0), 0) + scan.V(scan.F(f, 1), 0) + scan.V(scan.F(f, 2), 0)) / 3.0 < cut)
          keep.push_back(static_cast<int>(f));
      Faces F(keep.size(), 3);
      for (std::size_t i = 0; i < keep.size(); ++i) F.row(i) = scan.F.row(keep[i]);
      scan.F = F;
    }
    truths.push_back(truth);
  }

  SequenceOptions so;
  so.registration = default_registration_options(model);
  so.registration.progress = verbose;
  so.progress = verbose;
  so.fps = fps;
  if (weight >= 0) so.temporal_weight = weight;
  if (window > 0) so.window = window;
  if (warm_stages > 0) so.warm_stages = warm_stages;
  if (warm_iterations >= 0) so.warm_iterations = warm_iterations;
  if (window_iterations >= 0) so.window_iterations = window_iterations;
  if (search_ratio >= 0) so.search_ratio = search_ratio;
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  auto t = Clock::now();
  SequenceResult r;
  if (run_sequence)
    r = register_sequence(
        model, frames,
        [&](int k) {
          SequenceFrame f;
          f.name = "frame " + std::to_string(k);
          if (k == drop_frame) f.problem = "dropped";
          else f.scan = scans[k];
          return f;
        },
        so, &context);
  else {  // the references alone: every frame at the template
    r.codes = Eigen::MatrixXd::Zero(frames, model.code_size());
    r.frames.resize(frames);
    for (auto& f : r.frames) f.registration.vertices = {model.template_mesh().V}, f.registration.faces = model.faces();
  }
  const double seq_seconds = since(t);

  nlohmann::json rows = nlohmann::json::array();
  Eigen::MatrixXd single_codes = Eigen::MatrixXd::Zero(frames, model.code_size());
  bool all_single = single_every == 1;
  double worst_excess_floor = -1e9, worst_excess_single = -1e9, single_seconds = 0, err_sum = 0;
  int singles = 0;
  std::vector<double> errors;
  for (int k = 0; k < frames; ++k) {
    const Mesh reg = r.frames[k].registration.registered_in_scan_frame();
    const double err = (reg.V - truths[k].V).rowwise().norm().mean();
    const double floor = (model.decode(model.encode(truths[k].V)) - truths[k].V).rowwise().norm().mean();
    errors.push_back(err);
    err_sum += err;
    worst_excess_floor = std::max(worst_excess_floor, err - floor);
    nlohmann::json row = {{"frame", k},
                          {"vertex_error", err},
                          {"floor", floor},
                          {"data", r.frames[k].data},
                          {"searched", r.frames[k].searched},
                          {"seconds", r.frames[k].seconds}};
    std::string single_text;
    if (single_every > 0 && k % single_every == 0) {
      RegistrationOptions ro = so.registration;
      ro.progress = verbose;
      t = Clock::now();
      const RegistrationResult s = register_scan(model, scans[k], ro, &context);
      const double sec = since(t);
      single_seconds += sec;
      ++singles;
      const double serr = (s.registered_in_scan_frame().V - truths[k].V).rowwise().norm().mean();
      single_codes.row(k) = s.code.transpose();
      worst_excess_single = std::max(worst_excess_single, err - serr);
      row["single"] = {{"vertex_error", serr}, {"seconds", sec}};
      char buf[64];
      std::snprintf(buf, sizeof buf, ", single %.1f mm %.1f s", 1e3 * serr, sec);
      single_text = buf;
    }
    std::fprintf(stderr, "frame %2d: %.1f mm (floor %.1f)%s, D %.3g (predicted %.3g), %.1f s%s\n", k, 1e3 * err,
                 1e3 * floor, single_text.c_str(), r.frames[k].data, r.frames[k].predicted_data, r.frames[k].seconds,
                 r.frames[k].searched ? (r.frames[k].search_kept ? " (searched, kept)" : " (searched)") : "");
    rows.push_back(row);
  }
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double worst = sorted.back();
  const double smooth = mean_second_difference(r.codes);
  const double single_smooth = all_single ? mean_second_difference(single_codes) : 0.0;
  nlohmann::json doc = {{"model", model_dir},
                        {"vertices", model.num_vertices()},
                        {"pose_dims", model.pose_dims()},
                        {"shape_dims", model.shape_dims()},
                        {"motion", motion_name},
                        {"fps", fps},
                        {"start", start},
                        {"topology", topology},
                        {"temporal_weight", so.temporal_weight},
                        {"window", so.window},
                        {"frames", rows},
                        {"mean_vertex_error", err_sum / frames},
                        {"median_vertex_error", median},
                        {"worst_over_median", worst / median},
                        {"worst_excess_over_floor", worst_excess_floor},
                        {"worst_excess_over_single", singles ? worst_excess_single : 0.0},
                        {"seconds_per_frame", seq_seconds / frames},
                        {"single_seconds_per_frame", singles ? single_seconds / singles : 0.0},
                        {"mean_second_difference", smooth},
                        {"single_mean_second_difference", single_smooth},
                        {"device", context.device},
                        {"cpu", cpu_name()},
                        {"threads", std::thread::hardware_concurrency()}};
  nlohmann::json seq_codes = nlohmann::json::array(), single_rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < r.codes.rows(); ++i) {
    const Eigen::VectorXd a = r.codes.row(i).transpose(), b = single_codes.row(i).transpose();
    seq_codes.push_back(std::vector<double>(a.data(), a.data() + a.size()));
    single_rows.push_back(std::vector<double>(b.data(), b.data() + b.size()));
  }
  doc["codes"] = seq_codes;
  if (singles) doc["single_codes"] = single_rows;
  if (as_json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("sequence_bench: %s, %d frames at %g fps from %d, topology %s, model %lld vertices %d + %d dims\n",
              motion_name.c_str(), frames, fps, start, topology.c_str(), static_cast<long long>(model.num_vertices()),
              model.pose_dims(), model.shape_dims());
  std::printf("  temporal weight %g (mu %g), window %d; device %s; CPU %s\n", so.temporal_weight, r.mu, so.window,
              context.device.c_str(), cpu_name().c_str());
  std::printf("  mean vertex error %.2f mm, median %.2f, worst %.2f (%.2f x median)\n", 1e3 * err_sum / frames,
              1e3 * median, 1e3 * worst, worst / median);
  std::printf("  worst frame minus its floor %.2f mm", 1e3 * worst_excess_floor);
  if (singles) std::printf("; worst frame minus its single-scan registration %.2f mm", 1e3 * worst_excess_single);
  std::printf("\n  %.2f s per frame (sequence)", seq_seconds / frames);
  if (singles) std::printf(", single-scan %.2f s per frame", single_seconds / singles);
  std::printf("\n  mean second difference %.4g", smooth);
  if (all_single) std::printf(", independent registrations %.4g (ratio %.2f)", single_smooth, single_smooth / smooth);
  std::printf("\n");
  return 0;
}
