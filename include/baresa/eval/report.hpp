#pragma once
// The evaluation report of `baresa eval` (paper Tables 1-4 on open data). Each table is a
// function of the pieces it needs, so a method that is not available simply is not passed:
//   Table 1  registration_table: registration of held-out scans (test-motion frames and unseen
//            poses), vertex error / MSE to the ground truth and Hausdorff / Chamfer / varifold
//            to the scan, per method (latent fit, refinement, match, the model's floor);
//   Table 2  sequence_table: interpolation (from the first and last frames of a window) and
//            extrapolation (from the first two frames), from ground-truth frames and from raw
//            scans of them, against the ground-truth frames;
//   Table 3  timing_table + machine_info: time per task and method, device, machine, beside the
//            paper's GPU figures;
//   Table 4  model_comparison_table: means of Table 2 for chosen methods side by side;
//   transfer_table, GenerationSummary: motion transfer and random generation;
//   write_report: DIR/report.md, DIR/report.json and the figures (PNG renders, SVG charts).
// Every (input, method) cell is a row: a method that fails on an input keeps its row with its
// failure, and every mean compares methods over the same inputs (those on which all of them
// succeeded), with the count and the failures beside it.
#include <baresa/eval/metrics.hpp>
#include <baresa/eval/protocol.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/model/latent_model.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa::eval {

struct MetricValues {
  std::optional<double> mse;          // when the meshes share the connectivity (m²)
  std::optional<double> vertex_error;  // mean |a_v - b_v| then (m)
  double hausdorff = 0.0, chamfer = 0.0, chamfer_squared = 0.0, varifold = 0.0,
         sqrt_varifold = 0.0;
};
MetricValues measure(const Mesh& result, const Mesh& reference, const CompareOptions& options);
// Mean of each metric over a list (mse / vertex_error only when every entry has them).
MetricValues mean_metrics(const std::vector<MetricValues>& values);

class CellStore;  // the resumable cells of a run (src/eval/cell_store.hpp); null: none kept

// ---- methods -------------------------------------------------------------------------------
// A registration method maps a scan to one or more meshes of template connectivity, each a row
// of Table 1 under its name (e.g. the latent fit and its refinement from one registration).
// What a latent registration says of itself (register_scan's unexplained check, warnings and
// second search), kept with its row so that the report says which registrations warned.
struct RegistrationSelfCheck {
  double unexplained = 0.0;           // fraction of the scan farther than the check's distance
  std::vector<std::string> warnings;  // the registration's warnings (empty: none)
  bool retried = false;               // the second search ran
  bool retry_taken = false;           // and its body is the result
};
struct RegistrationOutput {
  Mesh mesh;
  double seconds = 0.0;  // the time this row took (the refinement: latent fit + refinement)
  std::optional<RegistrationSelfCheck> check;  // latent registrations only
};
struct RegistrationMethod {
  std::vector<std::string> names;  // one per output, in order
  std::function<std::vector<RegistrationOutput>(const EvalScan& scan)> run;
};
// A registration of a window scan (Table 2 from scans): the code, the scan-to-model transform
// and the scan in the model frame (g T), as register_scan returns them.
struct ScanRegistration {
  Eigen::VectorXd code;
  SimilarityTransform scan_to_model;
  Mesh scan_in_model_frame;
  double seconds = 0.0;
  std::optional<RegistrationSelfCheck> check;
};
// A sequence method predicts the N frames of a window from two meshes: the first and last
// frame (interpolate) or the first two frames (extrapolate), given as ground-truth meshes
// (template connectivity) or, for the *_scans predictors, as registered raw scans; the frames
// it returns are in the inputs' frame (the scans' for scans). Any may be unset.
using SequencePredictor = std::function<std::vector<Mesh>(const Mesh& a, const Mesh& b, int n)>;
using ScanSequencePredictor =
    std::function<std::vector<Mesh>(const ScanRegistration& a, const ScanRegistration& b, int n)>;
struct SequenceMethod {
  std::string name;
  SequencePredictor interpolate, extrapolate;
  ScanSequencePredictor interpolate_scans, extrapolate_scans;
};

// Vertex-space H2 matching of the template to the scan (`baresa match`, protocol's schedule).
RegistrationMethod vertex_match_method(const Mesh& template_mesh, const EvalProtocol& protocol,
                                       const std::string& device = {});
// The linear model: q_k = q_0 + t_k (q_1 - q_0) (t_k = k/(N-1) to interpolate, t_k = k to
// extrapolate from frames 0 and 1), in vertex space.
SequenceMethod linear_method(const std::string& name = "linear (vertex space)");
// Vertex-space H2 geodesic between the end frames (the BVP of docs/theory.md §3); interpolation only.
SequenceMethod h2_geodesic_method(const Mesh& template_mesh, const EvalProtocol& protocol,
                                  const std::string& device = {});

// ---- Table 1 -------------------------------------------------------------------------------
struct RegistrationResult {
  int scan = 0;  // index into EvalData::scans
  std::string method;
  std::string failure;   // non-empty: the method failed on this scan (no metrics)
  MetricValues metrics;  // mse / vertex_error against the scan's ground truth; the rest against the scan
  double seconds = 0.0;
  std::optional<Mesh> registration;  // kept for the figures' scans
  std::optional<RegistrationSelfCheck> check;  // the method's own verdict (latent registrations)
};
struct RegistrationTable {
  std::vector<std::string> methods;
  std::vector<RegistrationResult> results;  // scan-major, every (scan, method), failed ones too
};
// `keep_meshes`: the first scans whose registrations are kept (for the figures).
RegistrationTable registration_table(const EvalData& data,
                                     const std::vector<RegistrationMethod>& methods,
                                     const CompareOptions& options, CellStore* store = nullptr,
                                     int keep_meshes = 3);
// Per method: the mean over the scans of `set` ("" all) on which every method succeeded, and
// how many scans failed for it.
struct RegistrationMean {
  std::string method;
  MetricValues mean;
  double seconds = 0.0;  // mean over the same scans
  int scans = 0, failed = 0;
  int warned = 0;  // scans of the set whose registration by this method warned (RegistrationSelfCheck)
};
std::vector<RegistrationMean> registration_means(const EvalData& data, const RegistrationTable& t,
                                                 const std::string& set = {});

// ---- Table 2 -------------------------------------------------------------------------------
// Registrations of every window scan (latent fit), indexed [sequence][slot] like
// EvalSequence::scans; a failed one holds its error.
struct WindowRegistrations {
  std::vector<std::vector<std::optional<ScanRegistration>>> done;
  std::vector<std::vector<std::string>> failure;
};
using ScanRegistrar = std::function<ScanRegistration(const Mesh& scan)>;
// A self-check as report.json and the cells store it ({unexplained, warnings, retried,
// retry_taken}), and back; a cell written before checks were kept reads as none.
nlohmann::json self_check_json(const std::optional<RegistrationSelfCheck>& check);
std::optional<RegistrationSelfCheck> self_check_from_json(const nlohmann::json& j);
// "warned: 3.4 % of the scan unexplained, searched again, the second kept", "no warning", or ""
// without a check: the report's words for one registration.
std::string self_check_words(const std::optional<RegistrationSelfCheck>& check);
WindowRegistrations register_window_scans(const EvalData& data, const ScanRegistrar& registrar,
                                          CellStore* store = nullptr);

struct SequenceResult {
  int sequence = 0;  // index into EvalData::sequences
  std::string task;  // "interpolation" or "extrapolation"
  std::string input;  // "ground truth" or "scans"
  std::string method;
  std::string failure;  // non-empty: no path (no metrics)
  std::vector<MetricValues> per_frame;  // every window position 0..N-1 against its truth
  MetricValues mean;     // strict: over the positions not given (interpolation 1..N-2, extrapolation 2..N-1)
  MetricValues paper;    // the paper's protocol: over every position 0..N-1 ("each break point")
  double seconds = 0.0;
};
// First and last window position of the strict mean.
std::pair<int, int> strict_positions(const std::string& task, int n);
struct SequenceTable {
  std::vector<std::string> methods;
  std::vector<SequenceResult> results;  // every (sequence, input, task, method) a method offers
};
// `scans` null: ground-truth inputs only.
SequenceTable sequence_table(const EvalData& data, const std::vector<SequenceMethod>& methods,
                             const CompareOptions& options, CellStore* store = nullptr,
                             const WindowRegistrations* scans = nullptr);
// Mean over the sequences of one motion (empty: all) on which every method of `over` (empty:
// `method` alone) succeeded, for a task, input and method; nullopt when there is none.
// `paper`: the paper's protocol mean instead of the strict one.
std::optional<MetricValues> sequence_mean(const EvalData& data, const SequenceTable& table,
                                          const std::string& task, const std::string& method,
                                          const std::string& motion = {},
                                          const std::string& input = "ground truth",
                                          const std::vector<std::string>& over = {},
                                          bool paper = false, int* count = nullptr);
int sequence_failures(const SequenceTable& table, const std::string& task, const std::string& input,
                      const std::string& method);

// ---- Table 3 -------------------------------------------------------------------------------
struct MachineInfo {
  std::string cpu, os, device, compiler, version;
  unsigned cores = 0;
};
MachineInfo machine_info(const std::string& device = {});
struct TimingRow {
  std::string task, method;
  int count = 0;
  double mean_seconds = 0.0, total_seconds = 0.0;
  std::string paper;  // the paper's figure for this task (GTX 2070 GPU), "" none
};
std::vector<TimingRow> timing_table(const RegistrationTable& registration,
                                    const SequenceTable& sequences,
                                    const std::vector<TimingRow>& extra = {});

// ---- Table 4 -------------------------------------------------------------------------------
struct ComparisonRow {
  std::string task, input, method;
  MetricValues mean;
  int sequences = 0;  // the sequences the mean is over: those where every compared method succeeded
  int failed = 0;     // sequences on which this method failed
};
std::vector<ComparisonRow> model_comparison_table(const EvalData& data, const SequenceTable& table,
                                                  const std::vector<std::string>& methods);

// ---- transfer and generation ----------------------------------------------------------------
struct TransferResult {
  int sequence = 0;
  std::string method;  // "BaRe-ESA transfer", "target held still", "floor (projection of the truth)"
  std::string failure;
  std::vector<MetricValues> per_frame;  // positions 1..N-1 against the target's own motion
  MetricValues mean;
};
std::vector<TransferResult> transfer_table(const EvalData& data, const LatentModel& model,
                                           const CompareOptions& options, CellStore* store = nullptr);
struct GenerationSummary {
  int requested = 0, generated = 0;
  std::string failure;           // non-empty: generation failed (no bodies)
  int fitted_codes = 0;
  std::vector<double> nearest_fit;  // per body: mean vertex distance to the nearest fitted body (m)
  std::vector<double> residual;     // per body: largest |Phi|/s of its shooting
  double seconds = 0.0;
};
// `protocol.generation_count` bodies by generate_bodies (model/generation.hpp) fitted to
// `codes` (the retrieved codes of the window scans), its steps, seed and geodesic iterations.
GenerationSummary generation_summary(const LatentModel& model, const std::vector<Eigen::VectorXd>& codes,
                                     const EvalProtocol& protocol, const std::string& device,
                                     CellStore* store = nullptr);

// ---- the report ----------------------------------------------------------------------------
struct Report {
  EvalProtocol protocol;
  std::string command;                 // the command line that produced it
  std::string model;                   // the latent model used ("" none)
  RegistrationTable table1;
  SequenceTable table2;
  std::vector<TimingRow> table3;
  MachineInfo machine;
  std::vector<ComparisonRow> table4;
  std::vector<std::string> table4_methods;
  std::vector<TransferResult> transfer;
  std::optional<GenerationSummary> generation;
  std::vector<std::string> missing;    // what could not be produced, and why
  std::vector<std::string> stages;     // "<stage>: <seconds> s (<cells> cells, <reused> reused)"
  CompareOptions metrics;
  double seconds = 0.0;
};
// Every failed cell of a report, "<table>: <method> on <input>: <error>".
std::vector<std::string> failed_cells(const Report& report, const EvalData& data);

// Writes DIR/report.md, DIR/report.json and DIR/figures/* (each file atomically, DIR created).
// report.md's first line says whether every cell was filled. Returns the figure paths
// relative to DIR.
std::vector<std::string> write_report(const std::string& dir, const Report& report,
                                      const EvalData& data);

// The README's results block (Tables 1, 2 and 4 and two figures) from a report.json's text;
// `figure_prefix` is prepended to the figure paths (e.g. "docs/results/"). Throws InputError
// for a document that is not an eval report.
std::string readme_results_block(const std::string& report_json, const std::string& figure_prefix);
// The same from a report folder's report.json (InputError naming it when it cannot be read);
// the figure paths prefixed by `figure_prefix`, by default "REPORT_DIR/".
std::string readme_results_block_of_folder(const std::string& report_dir,
                                           const std::optional<std::string>& figure_prefix = std::nullopt);

}  // namespace baresa::eval
