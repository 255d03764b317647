#pragma once
// The demo: the BaRe-ESA problems end to end on built-in data only (the procedural mannequin).
//
//   1. a small latent model trained on the mannequin's train motions (the test motions are
//      held out), or with direct_bases the Euclidean SVD of frame differences and the
//      mannequin's shape modes;
//   2. two fresh identities in poses of held-out motions, scanned (2.5 cm re-meshing, 2 mm
//      noise, 3 holes): scan a at frame 8 of 16 of the first test motion, scan b at frame 12
//      of the third;
//   3. their latent codes retrieved (register_scan), each error to the truth beside the
//      model's best (the least-squares projection of the truth, LatentModel::encode);
//   4. an interpolation between the two scans (free ends with data terms) and the linear
//      model's straight line;
//   5. the rest of scan a's motion (frames 8..15), as the mean body performs it, transferred
//      onto scan a's code, β + (α_t − α_0): every frame has a truth (a's body in that pose);
//   6. a contact sheet with every panel labelled and summary.json.
//
// run_demo computes; write_demo writes the folder's files (the registration folders are the
// front-end's: what `register` writes, written by the same writer).
#include <baresa/core/mesh.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/render/image.hpp>
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <map>
#include <string>
#include <vector>

namespace baresa::eval {

struct DemoOptions {
  // Mannequin vertices, 800..20000. 2500: mean edge 2.8 cm, fine enough for the calibrated
  // schedule's σ = 0.05 m stage (calibrated_registration_schedule drops stages narrower than
  // 1.4 edges; at 1500 vertices, 3.6 cm, the retrieval ended at σ = 0.1 m).
  long long resolution = 2500;
  bool direct_bases = false;  // no training: SVD of frame differences, the mannequin's shape modes
  Schedule schedule;          // retrieval schedule; empty: the trained model's own
  // Pre-alignment of the scans. None: they are simulated in the model's frame, where a rigid
  // alignment onto the template would only move them (run_demo says why).
  PreAlignment alignment = PreAlignment::None;
  std::string device;         // OpenCL device selection ("" the first)
  bool progress = true;       // progress lines on stderr
};

// Throws UsageError for a resolution outside 800..20000.
void check_demo_options(const DemoOptions& options);

struct DemoSubject {
  std::string name;    // "a", "b"
  std::string motion;  // the held-out motion its pose is taken from
  int frame = 0;       // of 16
  Eigen::VectorXd shape;
  Mesh truth;  // the body, template connectivity, the model's frame
  Mesh scan;   // its simulated scan
};

struct DemoRegistration {
  RegistrationResult result;
  FitMetrics scan_fit;    // registered (scan frame) against the scan
  FitMetrics truth_fit;   // the truth against the scan: what a perfect registration scores
  double error = 0.0;           // mean vertex error to the truth, metres
  double template_error = 0.0;  // of the template
  double best_error = 0.0;      // of the model's best
  Vertices best;                // the model's best, decode(encode(truth))
  double seconds = 0.0;
};

struct DemoTransfer {
  std::string motion;
  int first_frame = 0;         // of 16
  PathCodes codes;             // transferred codes
  std::vector<Mesh> frames;    // decoded, scan a's frame
  std::vector<Vertices> truth;  // a's body in each frame's pose
  std::vector<double> errors;       // mean vertex error per frame, metres
  std::vector<double> best_errors;  // the model's best per frame
  double mean_error() const;
  double mean_best_error() const;
};

struct DemoResult {
  LatentModel model;
  std::string bases;  // how the bases were made, in words
  std::vector<std::string> train_motions, held_out_motions;
  RegistrationOptions registration_options;
  LatentContext context;
  std::vector<DemoSubject> subjects;           // a, b
  std::vector<DemoRegistration> registrations;  // of a, b
  InterpolationResult interpolation;
  double linear_energy = 0.0;  // the linear model's straight line between the two codes
  double start_error = 0.0, end_error = 0.0;  // interpolation ends to the truths, metres
  DemoTransfer transfer;
  std::map<std::string, double> seconds;  // per step; "computation" (run_demo), "total" (write_demo)
};

// Steps 1-5 (throws what the library throws: InputError, DeviceError).
DemoResult run_demo(const DemoOptions& options);

// Writes into `dir` (an existing, empty staging folder): model/, scan_a.ply, scan_b.ply,
// truth_a.obj, truth_b.obj, interpolation/ and transfer/ (frame_000.obj.., codes.npy),
// contact_sheet.png and summary.json (demo_summary_json). `shown_dir` is the folder's name
// as the user will see it after the commit (paths in summary.json).
void write_demo(const std::string& dir, const std::string& shown_dir, DemoResult& result);

// The contact sheet: row 1 scan | registration | truth for a and b, then the model's best of
// a and b (colour: error to the truth, 0..kDemoColourRangeMm, clipped); row 2 the
// interpolation a -> b; row 3 the transfer (colour: error to the true motion).
Image demo_contact_sheet(const DemoResult& result);
constexpr double kDemoColourRangeMm = 20.0;

// summary.json: model, registration (per scan: errors in mm beside the model's best), the
// interpolation, the transfer, device, seconds (the object; the file holds its dump(2)).
nlohmann::json demo_summary_json(const DemoResult& result, const std::string& shown_dir);

}  // namespace baresa::eval
