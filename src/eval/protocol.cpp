#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/protocol.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/eval/unseen_poses.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/json_input.hpp"

namespace baresa::eval {

namespace {

// The scans of both protocols: re-meshed at `voxel`, 2 mm normal noise, `holes` holes of 4 cm.
ScanOptions protocol_scans(double voxel, int holes) {
  ScanOptions o;
  o.voxel = voxel;
  o.noise = 0.002;
  o.holes = holes;
  o.hole_radius = 0.04;
  return o;
}

}  // namespace

// Both protocols keep EvalProtocol's defaults (protocol.hpp) where they name no value: the full
// run's window (5 frames), schedules, samples and iteration counts.
EvalProtocol quick_protocol() {
  EvalProtocol p;
  p.name = "quick";
  p.body = "mannequin";
  p.mannequin_resolution = 1000;
  p.identities = 1;
  p.motions = {"shake_arms", "one_leg_jump"};
  p.stride = 5;
  p.scan = protocol_scans(0.02, 2);
  p.samples = 20000;
  p.match_iterations = 40;
  p.geodesic_iterations = 40;
  p.latent_schedule = "latent-coarse";
  p.train_identities = 3;
  p.train_frames = 60;
  p.pose_dims = 16;
  p.shape_dims = 4;
  p.train_max_samples = 300;
  p.unseen_poses = 2;
  p.window_scan_sequences = 1;
  p.generation_count = 2;
  p.generation_steps = 4;
  p.generation_geodesic_iterations = 60;
  return p;
}

std::vector<std::string> test_split_motions(const std::string& data_dir) {
  const std::string path = data_dir + "/motions/index.json";
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  const nlohmann::json j = json_input::parse(in, path);
  if (!j.is_object() || !j.contains("splits") || !j["splits"].is_object() || !j["splits"].contains("test"))
    throw InputError(path + ": no splits.test list");
  return json_input::strings(j["splits"]["test"], path, "splits.test");
}

EvalProtocol full_protocol(const std::string& data_dir, bool full_size) {
  EvalProtocol p;
  p.name = full_size ? "full, full-size template" : "full";
  p.body = data_dir;
  p.full_size = full_size;
  p.identities = 3;
  p.motions = test_split_motions(data_dir);
  p.scan = protocol_scans(0.01, 3);
  // latent_schedule stays empty: the model's own, what `register` runs on it.
  // The recipe `train` is documented with (README, docs/models.md): 24 identities performing
  // the train split and 40 random motions, 300 pose + 40 shape dimensions.
  p.train_identities = 24;
  p.train_seed = 11;
  p.train_shape_seed = 12;
  p.train_frames = 0;
  p.train_random_motions = 40;
  p.train_motion_seed = 11;
  p.pose_dims = 300;
  p.shape_dims = 40;
  p.train_max_samples = 0;  // train's default
  return p;
}

const Mesh* EvalSequence::scan_at(int position) const {
  for (const auto& w : scans)
    if (w.position == position) return &w.scan;
  return nullptr;
}

namespace {

// One scan of `truth` with the protocol's scan options and `seed` (partial: from 4 cameras).
Mesh scan_of(const Mesh& truth, const EvalProtocol& p, std::uint64_t seed, bool partial, const std::string& label) {
  ScanOptions o = p.scan;
  o.seed = seed;
  o.partial = partial;
  progress("eval: scanning " + label);
  return simulate_scan(truth, o);
}

// Every (identity, test motion) window: N frames `stride` apart, centred in the motion, with the
// transfer identity's performance of identity 0's windows.
void add_motion_windows(EvalData& d, const EvalProtocol& p) {
  const synth::BodyModel& model = d.body.model;
  const int span = (p.window - 1) * p.stride;
  for (int id = 0; id < p.identities; ++id)
    for (const std::string& name : p.motions) {
      const synth::Motion motion = d.body.motion(name, 60.0);
      if (motion.num_frames() <= span)
        throw InputError("eval: motion '" + name + "' has " + std::to_string(motion.num_frames()) +
                         " frames, a window needs " + std::to_string(span + 1));
      EvalSequence s;
      s.motion = name;
      s.identity = id;
      const int start = (motion.num_frames() - 1 - span) / 2;
      for (int k = 0; k < p.window; ++k) {
        const int f = start + k * p.stride;
        s.frames.push_back(f);
        s.truth.push_back(synth::pose_body(model, d.identities[id], motion.frames[f]).mesh);
        if (p.transfer && id == 0)
          s.transfer_truth.push_back(synth::pose_body(model, d.transfer_identity, motion.frames[f]).mesh);
      }
      d.sequences.push_back(std::move(s));
    }
}

// Table 1's test-motion scans: the middle frame of every window, every third one partial.
void add_test_motion_scans(EvalData& d, const EvalProtocol& p) {
  for (size_t i = 0; i < d.sequences.size(); ++i) {
    const EvalSequence& s = d.sequences[i];
    EvalScan sc;
    sc.sequence = static_cast<int>(i);
    const int mid = p.window / 2;
    sc.truth = s.truth[mid];
    sc.seed = p.scan_seed + i;
    const bool partial = i % 3 == 2;
    sc.kind = partial ? "partial (4 cameras) + noise + holes" : "noise + holes";
    sc.label = s.motion + " id" + std::to_string(s.identity) + " frame " +
               std::to_string(s.frames[mid]);
    sc.set = "test motion";
    sc.scan = scan_of(sc.truth, p, sc.seed, partial, sc.label);
    d.scans.push_back(std::move(sc));
  }
}

// Unseen poses: a fresh identity per scan, one pose family in turn, stood on the floor,
// turned to a random heading about the vertical and moved up to 1.5 m from the origin.
void add_unseen_pose_scans(EvalData& d, const EvalProtocol& p) {
  const synth::BodyModel& model = d.body.model;
  DeterministicRandom urng(p.unseen_seed);
  const double floor_y = model.rest.V.col(1).minCoeff();
  for (int u = 0; u < p.unseen_poses; ++u) {
    const Eigen::VectorXd shape = synth::sample_shape(urng, model.num_shapes(), p.shape_limit);
    std::string what;
    const synth::Pose pose = unseen_pose(u % kUnseenPoseFamilies, model.skeleton.names, urng, &what);
    const double heading = 2 * M_PI * urng.uniform();
    const Eigen::Vector3d offset(3.0 * urng.uniform() - 1.5, 0.0, 3.0 * urng.uniform() - 1.5);
    EvalScan sc;
    sc.truth = synth::pose_body(model, shape, pose).mesh;
    sc.truth.V.col(1).array() += floor_y - sc.truth.V.col(1).minCoeff();
    const Eigen::Matrix3d H = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
    sc.truth.V = (sc.truth.V * H.transpose()).rowwise() + offset.transpose();
    sc.seed = p.unseen_seed + 1 + static_cast<std::uint64_t>(u);
    sc.kind = "noise + holes";
    sc.set = "unseen pose";
    char buf[64];
    std::snprintf(buf, sizeof buf, ", heading %.0f deg", heading * 180.0 / M_PI);
    sc.label = "unseen " + std::to_string(u) + ": " + what + buf;
    sc.scan = scan_of(sc.truth, p, sc.seed, p.scan.partial, sc.label);
    d.scans.push_back(std::move(sc));
  }
}

// Window scans for Table 2 from scans: positions 0, 1 and N-1.
void add_window_scans(EvalData& d, const EvalProtocol& p) {
  if (p.window_scans)
    for (size_t i = 0; i < d.sequences.size(); ++i) {
      if (p.window_scan_sequences > 0 && static_cast<int>(i) >= p.window_scan_sequences) break;
      EvalSequence& s = d.sequences[i];
      const int positions[3] = {0, 1, p.window - 1};
      for (int slot = 0; slot < 3; ++slot) {
        WindowScan w;
        w.position = positions[slot];
        w.seed = p.window_scan_seed + 3 * i + static_cast<std::uint64_t>(slot);
        const std::string label = s.motion + " id" + std::to_string(s.identity) + " frame " +
                                  std::to_string(s.frames[w.position]) + " (window position " +
                                  std::to_string(w.position) + ")";
        w.scan = scan_of(s.truth[w.position], p, w.seed, p.scan.partial, label);
        s.scans.push_back(std::move(w));
      }
    }
}

}  // namespace

EvalData generate_eval_data(const EvalProtocol& p) {
  const auto t0 = std::chrono::steady_clock::now();
  if (p.window < 3) throw InputError("eval: a window needs at least 3 frames");
  if (p.stride < 1 || p.identities < 1) throw InputError("eval: stride and identities must be >= 1");
  EvalData d;
  const bool mannequin = p.body == "mannequin";
  d.body = synth::open_body(p.body, !mannequin && !p.full_size, p.mannequin_resolution);
  const synth::BodyModel& model = d.body.model;
  d.template_mesh = model.output_mesh(model.rest.V);

  DeterministicRandom rng(p.identity_seed);
  for (int k = 0; k < p.identities; ++k)
    d.identities.push_back(synth::sample_shape(rng, model.num_shapes(), p.shape_limit));
  // The transfer target: the next draw of the same stream (not a held-out identity of Table 1).
  if (p.transfer) d.transfer_identity = synth::sample_shape(rng, model.num_shapes(), p.shape_limit);

  add_motion_windows(d, p);
  add_test_motion_scans(d, p);
  add_unseen_pose_scans(d, p);
  add_window_scans(d, p);
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

}  // namespace baresa::eval
