// Sequence registration benchmark: sequences of scans simulated from a held-out identity (shape
// seed 9001 like register_bench; frames at --fps), in a test-split motion of the shared data or a
// random smooth motion of the pose sampler (--motion random:SEED:I, motion_stream(SEED, I): no
// training motion shares its random numbers when SEED differs from the model's motion seed; the
// body stood on the floor and turned to a random heading about the vertical). Each scan as
// register_bench makes them (2 mm noise along normals, 3 holes; on the full MakeHuman template
// carried to one of the four other topologies of the shared data, on the low-resolution one an
// iso-surface at 1.5 cm), registered as one latent path by the library's defaults, once per
// --temporal-weight value (a comma list: the weight is chosen on this bench). Per frame: the
// vertex error to the truth, the model's floor (least-squares code and rigid motion of the
// truth), the single-scan registration of the same scan (register_scan, every --single-th
// frame), seconds, and seconds over one dense σ = 0.025 m distance + gradient (template against
// the frame's scan, the unit of time of unseen_pose_bench; the least of three runs). Over the sequence: the mean second
// difference |α_{k+1} − 2 α_k + α_{k−1}| of the path (whole codes and pose parts) against that of
// the independent registrations (when every frame has one), and the targets: every frame
// within 1 mm of its single-scan registration, the mean below theirs, second differences 3 x
// smaller, at most 12 (15 fps) or 6 (60 fps) dense distances per frame after the first (the first
// is a single-scan registration), no frame above 1.5 x the median.
//
//   build/bench/sequence_bench --model DIR [--motion NAME|random:SEED:I] [--frames T] [--fps F]
//       [--start K] [--topology I] [--temporal-weight T[,T..]] [--window W] [--single K]
//       [--frame-sigma S] [--frame-iterations I] [--window-iterations I] [--search-ratio R]
//       [--free-shape] [--exact-coarse] [--cut K] [--drop K] [--no-sequence] [--singles-from FILE]
//       [--partial] [--json]
//   --single K: the single-scan registration of every K-th frame (0: none); --no-sequence: those
//   alone; --cut K: frame K loses its left arm (faces beyond 20 cm of its outermost left point);
//   --drop K: frame K is missing (bridged); --exact-coarse: the frames' coarse stages with the
//   schedule's sums (not clustered); --singles-from FILE: the single-scan registrations of a
//   previous --json run of the same scans instead of new ones; --partial: every frame seen by one
//   camera in front (+Z, 20° down; the body turns under it as it moves), as `baresa scan --partial
//   --cameras 1` takes it.
//   --model: a model trained on the shared MakeHuman data (full or --template low).
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/model_floor.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <baresa/varifold/varifold.hpp>
#include <Eigen/SVD>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "bench_main.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The model's floor: eval::model_floor's mean vertex error (the least-squares projection of the
// truth up to a rigid motion).
static double model_floor(const LatentModel& model, const Vertices& X) { return eval::model_floor(model, X).mean_error; }

static double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

static double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

static Eigen::MatrixXd pose_columns(const Eigen::MatrixXd& codes, int n) { return codes.leftCols(n); }

static int run(int argc, char** argv);
int main(int argc, char** argv) { return baresa::bench::guarded_main("sequence_bench", run, argc, argv); }

static int run(int argc, char** argv) {
  std::string model_dir, motion_name, weights_text, singles_from;
  int frames = 12, start = 0, topology_index = 0, single_every = 1, window = -1;
  int frame_iterations = -1, window_iterations = -1, cut_frame = -1, drop_frame = -1;
  bool run_sequence = true, free_shape = false, as_json = false, exact_coarse = false, partial = false;
  double fps = 15.0, search_ratio = -1, frame_sigma = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return bench::option_value(argc, argv, i); };
    if (a == "--model") model_dir = next();
    else if (a == "--motion") motion_name = next();
    else if (a == "--frames") frames = static_cast<int>(bench::parse_int(next(), a, 1));
    else if (a == "--fps") fps = std::atof(next().c_str());
    else if (a == "--start") start = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--topology") topology_index = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--temporal-weight") weights_text = next();
    else if (a == "--window") window = static_cast<int>(bench::parse_int(next(), a, 1));
    else if (a == "--single") single_every = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--frame-sigma") frame_sigma = std::atof(next().c_str());
    else if (a == "--frame-iterations") frame_iterations = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--window-iterations") window_iterations = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--search-ratio") search_ratio = std::atof(next().c_str());
    else if (a == "--free-shape") free_shape = true;
    else if (a == "--exact-coarse") exact_coarse = true;
    else if (a == "--cut") cut_frame = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--drop") drop_frame = static_cast<int>(bench::parse_int(next(), a, 0));
    else if (a == "--no-sequence") run_sequence = false;
    else if (a == "--singles-from") singles_from = next();
    else if (a == "--partial") partial = true;
    else if (a == "--json") as_json = true;
    else
      throw UsageError("usage: sequence_bench --model DIR [--motion NAME|random:SEED:I] [--frames T] [--fps F] "
                       "[--start K] [--topology I] [--temporal-weight T[,T..]] [--window W] [--single K] "
                       "[--frame-sigma S] [--frame-iterations I] [--window-iterations I] [--search-ratio R] "
                       "[--free-shape] [--exact-coarse] [--cut K] [--drop K] [--no-sequence] [--singles-from FILE] [--partial] [--json]");
  }
  if (model_dir.empty() || !(fps > 0)) throw UsageError("--model DIR is required; --fps > 0");
  std::vector<double> weights;
  {
    std::stringstream ss(weights_text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double w = std::strtod(item.c_str(), &end);
      if (end == item.c_str() || *end != '\0' || !(w >= 0)) throw UsageError("--temporal-weight: expected numbers >= 0, got '" + weights_text + "'");
      weights.push_back(w);
    }
    if (weights.empty()) weights.push_back(SequenceOptions{}.temporal_weight);
  }
  const std::string mh = bench::makehuman_dir();
  const bool verbose = std::getenv("BENCH_PROGRESS") != nullptr;
  set_progress_enabled(verbose);
  const LatentModel model = LatentModel::load(model_dir);
  synth::BodySource source = synth::open_body(mh, false);
  auto vertices = [](const synth::BodySource& b) { return b.model.output_mesh(b.model.rest.V).V.rows(); };
  const bool low = vertices(source) != model.num_vertices();
  if (low) source = synth::open_body(mh, true);
  if (vertices(source) != model.num_vertices())
    throw InputError("the model's template is neither MakeHuman template");
  const std::vector<std::string> motions = source.motion_selection("test");
  if (motion_name.empty()) motion_name = motions.front();
  DeterministicRandom rng(9001);  // fresh identities
  const Eigen::VectorXd shape = synth::sample_shape(rng, source.model.num_shapes());
  synth::Motion m;
  Eigen::Matrix3d heading = Eigen::Matrix3d::Identity();
  double heading_degrees = 0.0;
  const bool random = motion_name.rfind("random:", 0) == 0;
  if (random) {  // random:SEED:I
    const auto colon = motion_name.find(':', 7);
    if (colon == std::string::npos) throw UsageError("--motion random:SEED:I, got '" + motion_name + "'");
    const auto seed = static_cast<std::uint64_t>(bench::parse_int(motion_name.substr(7, colon - 7), "--motion", 0));
    const auto index = static_cast<std::uint64_t>(bench::parse_int(motion_name.substr(colon + 1), "--motion", 0));
    const synth::PoseSampler sampler = synth::PoseSampler::open(mh);
    m = sampler.motion(synth::motion_stream(seed, index), motion_name, 5, fps);
    DeterministicRandom hr(seed * 1000003 + index);
    heading_degrees = 360.0 * hr.uniform() - 180.0;
    heading = Eigen::AngleAxisd(heading_degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  } else {
    m = source.motion(motion_name, fps);
  }
  if (start + frames > m.num_frames())
    throw InputError(motion_name + " has " + std::to_string(m.num_frames()) + " frames at " + std::to_string(fps) + " fps");
  const std::vector<std::string> topologies = {"alt/male_generic", "alt/female_generic", "alt/male_muscle_13290",
                                               "alt/female_muscle_13442"};
  const std::string topology = low ? "iso-surface" : topologies[topology_index % topologies.size()];
  const double floor_y = source.model.rest.V.col(1).minCoeff();
  std::vector<Mesh> truths, scans;
  std::vector<double> floors, dense;
  for (int k = 0; k < frames; ++k) {
    Mesh truth = synth::pose_body(source.model, shape, m.frames[start + k]).mesh;
    if (random) {  // stood on the floor, turned to the motion's heading
      truth.V.col(1).array() += floor_y - truth.V.col(1).minCoeff();
      truth.V = truth.V * heading.transpose();
    }
    ScanOptions so;
    so.voxel = 0.015;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 100 + k;
    so.partial = partial;
    so.cameras = partial ? 1 : so.cameras;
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
    floors.push_back(model_floor(model, truth.V));
    // The unit of time: one dense distance + gradient at σ = 0.025 m, template against the scan.
    VarifoldOptions dvo;
    dvo.sigma = 0.025;
    dvo.sum_method = SumMethod::Dense;
    const VarifoldKernel dk(dvo);
    const auto dt = dk.prepare_target(scans.back());
    Vertices dg;
    dk.distance(model.template_mesh(), *dt, &dg);  // warm
    double best = std::numeric_limits<double>::infinity();
    for (int rep = 0; rep < 3; ++rep) {  // the least of three: the unit, not the load's noise
      const auto td = Clock::now();
      dk.distance(model.template_mesh(), *dt, &dg);
      best = std::min(best, since(td));
    }
    dense.push_back(best);
    truths.push_back(truth);
  }

  SequenceOptions so;
  so.registration = default_registration_options(model);
  so.registration.progress = verbose;
  so.progress = verbose;
  so.fps = fps;
  so.free_shape = free_shape;
  so.coarse_clustered = !exact_coarse;
  if (window > 0) so.window = window;
  if (frame_sigma > 0) so.frame_sigma = frame_sigma;
  if (frame_iterations >= 0) so.frame_iterations = frame_iterations;
  if (window_iterations >= 0) so.window_iterations = window_iterations;
  if (search_ratio >= 0) so.search_ratio = search_ratio;
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  const int n = model.pose_dims();

  // The independent registrations, once for every weight.
  Eigen::MatrixXd single_codes = Eigen::MatrixXd::Zero(frames, model.code_size());
  std::vector<double> single_err(frames, std::numeric_limits<double>::quiet_NaN()), single_sec(frames, 0.0);
  bool all_single = single_every == 1;
  if (!singles_from.empty()) {  // a previous --json run of the same scans: its registrations
    std::ifstream in(singles_from);
    const nlohmann::json prev = nlohmann::json::parse(in);
    if (prev.at("motion") != motion_name || prev.at("fps").get<double>() != fps || prev.at("start").get<int>() != start ||
        static_cast<int>(prev.at("single_codes").size()) != frames || prev.at("model") != model_dir)
      throw InputError(singles_from + ": not a run of the same scans");
    for (int k = 0; k < frames; ++k) {
      const nlohmann::json& row = prev.at("single_frames").at(k);
      if (row.is_null()) continue;
      single_err[k] = row.at("vertex_error").get<double>();
      single_sec[k] = row.at("seconds").get<double>();
      const std::vector<double> c = prev.at("single_codes").at(k).get<std::vector<double>>();
      single_codes.row(k) = Eigen::Map<const Eigen::RowVectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
    }
    single_every = prev.at("single_every").get<int>();
  }
  for (int k = 0; singles_from.empty() && single_every > 0 && k < frames; k += single_every) {
    RegistrationOptions ro = so.registration;
    const auto t = Clock::now();
    const RegistrationResult r = register_scan(model, scans[k], ro, &context);
    single_sec[k] = since(t);
    single_err[k] = (r.registered_in_scan_frame().V - truths[k].V).rowwise().norm().mean();
    single_codes.row(k) = r.code.transpose();
    std::fprintf(stderr, "frame %2d: single %.1f mm (floor %.1f) %.1f s = %.1f x dense\n", k, 1e3 * single_err[k],
                 1e3 * floors[k], single_sec[k], single_sec[k] / dense[k]);
  }
  all_single = single_every == 1;
  std::vector<double> singles;
  for (double e : single_err)
    if (std::isfinite(e)) singles.push_back(e);
  const double single_mean = mean_of(singles);
  const double single_smooth = all_single ? mean_second_difference(single_codes) : 0.0;
  const double single_smooth_pose = all_single ? mean_second_difference(pose_columns(single_codes, n)) : 0.0;
  const double dense_limit = fps >= 60.0 - 1e-9 ? 6.0 : 12.0;  // the targets' per-frame budget

  nlohmann::json runs = nlohmann::json::array();
  for (double weight : weights) {
    if (!run_sequence) break;
    so.temporal_weight = weight;
    const auto t = Clock::now();
    const SequenceResult r = register_sequence(
        model, frames,
        [&](int k) {
          SequenceFrame f;
          f.name = "frame " + std::to_string(k);
          if (k == drop_frame) f.problem = "dropped";
          else f.scan = scans[k];
          return f;
        },
        so, &context);
    const double seq_seconds = since(t);
    nlohmann::json rows = nlohmann::json::array();
    std::vector<double> errors;
    double worst_excess_single = -1e9, worst_dense_ratio = 0, later_dense_sum = 0;
    for (int k = 0; k < frames; ++k) {
      const SequenceFrameResult& fr = r.frames[k];
      const double err = (fr.registration.registered_in_scan_frame().V - truths[k].V).rowwise().norm().mean();
      errors.push_back(err);
      const double ratio = fr.seconds / dense[k];
      // The budget is for the frames that follow the path; the first is a single-scan registration.
      if (k > 0) worst_dense_ratio = std::max(worst_dense_ratio, ratio), later_dense_sum += ratio;
      if (std::isfinite(single_err[k])) worst_excess_single = std::max(worst_excess_single, err - single_err[k]);
      nlohmann::json row = {{"frame", k}, {"vertex_error", err}, {"floor", floors[k]}, {"data", fr.data},
                            {"predicted_data", fr.predicted_data}, {"start_sigma", fr.start_sigma},
                            {"searched", fr.searched}, {"search_kept", fr.search_kept},
                            {"heading_degrees", fr.heading_degrees}, {"seconds", fr.seconds},
                            {"dense_distance_seconds", dense[k]}, {"seconds_over_dense", ratio}};
      if (std::isfinite(single_err[k])) row["single"] = {{"vertex_error", single_err[k]}, {"seconds", single_sec[k]}};
      std::fprintf(stderr,
                   "tau %g frame %2d: %.1f mm (floor %.1f, single %.1f), D %.3g (predicted %.3g), from sigma %.3g, "
                   "heading %+.0f deg, %.1f s = %.1f x dense%s\n",
                   weight, k, 1e3 * err, 1e3 * floors[k], 1e3 * single_err[k], fr.data, fr.predicted_data,
                   fr.start_sigma, fr.heading_degrees, fr.seconds, ratio,
                   fr.searched ? (fr.search_kept ? " (searched, kept)" : " (searched)") : "");
      rows.push_back(row);
    }
    const double mean = mean_of(errors), median = median_of(errors);
    const double worst = *std::max_element(errors.begin(), errors.end());
    const double smooth = mean_second_difference(r.codes);
    const double smooth_pose = mean_second_difference(pose_columns(r.codes, n));
    nlohmann::json targets = {
        {"every_frame_within_1mm_of_single", !singles.empty() && worst_excess_single <= 0.001},
        {"mean_below_single_mean", !singles.empty() && mean < single_mean},
        {"second_difference_3x_smaller", all_single && smooth > 0 && single_smooth >= 3.0 * smooth},
        {"seconds_within_dense_budget", worst_dense_ratio <= dense_limit},
        {"no_frame_above_1_5_median", worst <= 1.5 * median}};
    runs.push_back({{"temporal_weight", weight}, {"mu", r.mu}, {"frames", rows}, {"mean_vertex_error", mean},
                    {"median_vertex_error", median}, {"worst_over_median", worst / median},
                    {"worst_excess_over_single", singles.empty() ? nlohmann::json(nullptr) : nlohmann::json(worst_excess_single)},
                    {"seconds_per_frame", seq_seconds / frames}, {"worst_seconds_over_dense", worst_dense_ratio},
                    {"mean_seconds_over_dense", frames > 1 ? later_dense_sum / (frames - 1) : 0.0},
                    {"first_seconds_over_dense", r.frames[0].seconds / dense[0]},
                    {"mean_second_difference", smooth}, {"mean_second_difference_pose", smooth_pose},
                    {"targets", targets}});
    if (!as_json) {
      std::printf("tau %g (mu %g): mean %.2f mm (single-scan %.2f), median %.2f, worst %.2f (%.2f x median); "
                  "worst frame minus its single-scan %.2f mm\n",
                  weight, r.mu, 1e3 * mean, 1e3 * single_mean, 1e3 * median, 1e3 * worst, worst / median,
                  1e3 * worst_excess_single);
      std::printf("  %.2f s per frame; frames after the first: worst %.1f x dense, mean %.1f x (budget %.0f); the "
                  "first %.1f x; second difference %.4g (pose %.4g) vs independent %.4g (pose %.4g): %.2f x smaller\n",
                  seq_seconds / frames, worst_dense_ratio, frames > 1 ? later_dense_sum / (frames - 1) : 0.0,
                  dense_limit, r.frames[0].seconds / dense[0], smooth, smooth_pose, single_smooth, single_smooth_pose,
                  smooth > 0 ? single_smooth / smooth : 0.0);
      std::printf("  targets: %s\n", targets.dump().c_str());
    }
  }
  nlohmann::json doc = {{"model", model_dir},
                        {"vertices", model.num_vertices()},
                        {"pose_dims", model.pose_dims()},
                        {"shape_dims", model.shape_dims()},
                        {"motion", motion_name},
                        {"motion_heading_degrees", heading_degrees},
                        {"fps", fps},
                        {"start", start},
                        {"topology", topology},
                        {"partial", partial},
                        {"window", so.window},
                        {"free_shape", so.free_shape},
                        {"single_mean_vertex_error", single_mean},
                        {"single_seconds_per_frame", mean_of(single_sec)},
                        {"single_mean_second_difference", single_smooth},
                        {"single_mean_second_difference_pose", single_smooth_pose},
                        {"dense_distance_seconds", mean_of(dense)},
                        {"runs", runs},
                        {"single_every", single_every},
                        {"device", context.device},
                        {"cpu", cpu_name()},
                        {"threads", std::thread::hardware_concurrency()}};
  nlohmann::json single_rows = nlohmann::json::array(), single_frames = nlohmann::json::array();
  for (int k = 0; k < frames; ++k) {
    const Eigen::VectorXd c = single_codes.row(k).transpose();
    single_rows.push_back(std::vector<double>(c.data(), c.data() + c.size()));
    single_frames.push_back(std::isfinite(single_err[k])
                                ? nlohmann::json{{"vertex_error", single_err[k]}, {"seconds", single_sec[k]}}
                                : nlohmann::json(nullptr));
  }
  doc["single_codes"] = single_rows;
  doc["single_frames"] = single_frames;
  if (as_json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("sequence_bench: %s (heading %.0f deg), %d frames at %g fps from %d, topology %s%s, model %lld vertices "
              "%d + %d dims, window %d%s; device %s; CPU %s\n",
              motion_name.c_str(), heading_degrees, frames, fps, start, topology.c_str(), partial ? ", one camera" : "",
              static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(), so.window,
              so.free_shape ? ", free shape" : "", context.device.c_str(), cpu_name().c_str());
  std::printf("  single-scan: mean %.2f mm, %.2f s per frame; one dense distance %.3f s\n", 1e3 * single_mean,
              mean_of(single_sec), mean_of(dense));
  return 0;
}
