#pragma once
// The evaluation protocol of `baresa eval` (paper §4, on open data) and the held-out data it
// generates, bitwise reproducibly from its seeds:
//   * body: the MakeHuman model (template_low's connectivity, or with full_size the template's
//     13,380 vertices) or the built-in mannequin;
//   * identities: fresh shape coefficients c ~ N(0, 1) clamped to ±shape_limit drawn from
//     DeterministicRandom(identity_seed) (training draws from other seeds);
//   * motions: the test split (cmu_01_01_d, shake_arms, chicken_wings, one_leg_jump on the
//     shared data); per motion a window of `window` frames spaced `stride` frames apart,
//     centred in the motion: the ground-truth sequence on template connectivity;
//   * scans (Table 1): for every identity and motion the middle frame of its window, scanned
//     (re-meshed at `voxel`, normal noise, holes; every third scan partial from 4 cameras),
//     scan seed = scan_seed + index; then `unseen_poses` scans of held-out identities in poses
//     no motion contains (unseen_poses.hpp), each turned to a random heading and moved, seed
//     unseen_seed;
//   * window scans (Table 2 from scans): positions 0, 1 and N-1 of every window scanned alike,
//     seed window_scan_seed + 3 sequence + slot;
//   * transfer: every test motion of identity 0 carried onto a further identity (the next draw
//     of the identity stream), whose own performance of the motion is the truth;
//   * training (without --model): the train-split motions performed by train_identities
//     other identities; the model is saved in OUT/model for reuse.
#include <baresa/core/mesh.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace baresa::eval {

struct EvalProtocol {
  std::string name = "full";           // "quick" or "full"
  std::string body = "mannequin";      // "mannequin" or a MakeHuman-format directory
  bool full_size = false;              // MakeHuman: the full template, else template_low
  int mannequin_resolution = 1500;     // vertices of the mannequin template
  int identities = 2;
  std::uint64_t identity_seed = 7001;  // fresh identities (not a training seed)
  double shape_limit = 2.0;
  std::vector<std::string> motions;    // test-split motions
  int window = 5;                      // frames per window (N)
  int stride = 6;                      // frames between window points (at 60 fps)
  ScanOptions scan;                    // seed is replaced per scan
  std::uint64_t scan_seed = 9001;
  int unseen_poses = 8;                // Table 1 scans in poses outside every motion
  std::uint64_t unseen_seed = 7101;
  bool window_scans = true;            // Table 2 from scans (positions 0, 1, N-1 scanned)
  int window_scan_sequences = 0;       // of the first this many windows (0: every window)
  std::uint64_t window_scan_seed = 9501;
  bool transfer = true;                // motion transfer onto a further identity
  int generation_count = 4;            // random bodies (0: none)
  int generation_steps = 4;
  int generation_geodesic_iterations = 200;
  std::uint64_t generation_seed = 1;
  Eigen::Index samples = 100000;       // surface samples per mesh for Hausdorff / Chamfer
  std::string match_schedule = "body-coarse";
  int match_iterations = 0;            // > 0 overrides every stage's iteration count
  int geodesic_iterations = 200;       // L-BFGS iterations of the BVPs (vertex and latent)
  // Latent code retrieval (Table 1, the codes of Table 2 from scans): a built-in schedule's
  // name, or empty for the model's own registration schedule (what `register` runs).
  std::string latent_schedule;
  // Training of the latent model when no --model is given (model/training.hpp): identities
  // from seeds train_seed / train_shape_seed (not identity_seed) perform the train split.
  int train_identities = 8;
  std::uint64_t train_seed = 1, train_shape_seed = 2;
  int train_frames = 0;                // frames per motion (0: whole motions)
  int train_random_motions = 0;        // random motions of the pose sampler beside the train split
  std::uint64_t train_motion_seed = 0;
  int pose_dims = 40, shape_dims = 10;
  int train_max_samples = 1500;        // pose difference samples
};

// --quick: the mannequin at 1000 vertices, one identity, two test motions, 20k samples,
// coarse scans, short schedules (finishes within two minutes on 2 cores).
EvalProtocol quick_protocol();
// The full run on a MakeHuman directory: template_low connectivity (full_size: the template's),
// 3 identities, every test-split motion of motions/index.json.
EvalProtocol full_protocol(const std::string& data_dir, bool full_size = false);

// A scan of one window position (Table 2 from scans).
struct WindowScan {
  int position = 0;  // k in the window
  Mesh scan;
  std::uint64_t seed = 0;
};

struct EvalSequence {
  std::string motion;
  int identity = 0;
  std::vector<int> frames;      // motion frame indices of the window
  std::vector<Mesh> truth;      // ground-truth meshes, template connectivity
  std::vector<WindowScan> scans;  // positions 0, 1, N-1 (empty without window_scans)
  // The same frames performed by the transfer identity (empty without transfer).
  std::vector<Mesh> transfer_truth;
  const Mesh* scan_at(int position) const;  // nullptr when not scanned
};

struct EvalScan {
  std::string label;   // "<motion> id<k> frame <f>" or "unseen <k>: <pose>"
  std::string kind;    // "noise+holes" or "partial+noise"
  std::string set;     // "test motion" or "unseen pose"
  int sequence = -1;   // index into EvalData::sequences (-1: an unseen pose)
  Mesh truth;          // the posed body it was scanned from (template connectivity)
  Mesh scan;           // unregistered: another connectivity, noise, holes
  std::uint64_t seed = 0;
};

struct EvalData {
  synth::BodySource body;
  Mesh template_mesh;  // rest pose, mean shape, the connectivity of every truth mesh
  std::vector<Eigen::VectorXd> identities;
  std::vector<EvalSequence> sequences;  // identity-major, then motion
  std::vector<EvalScan> scans;
  Eigen::VectorXd transfer_identity;  // shape of the transfer target (empty without transfer)
  double seconds = 0.0;
};

// Throws InputError for unknown motions, a window longer than a motion, or bad options.
EvalData generate_eval_data(const EvalProtocol& protocol);

// The test-split motion names of a MakeHuman directory (motions/index.json "splits").
std::vector<std::string> test_split_motions(const std::string& data_dir);

}  // namespace baresa::eval
