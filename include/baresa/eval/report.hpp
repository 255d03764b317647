#pragma once
// The evaluation report of `baresa eval` (paper Tables 1-4 on open data). Each table is a
// function of the pieces it needs, so a method that is not available simply is not passed:
//   Table 1  registration_table: registration of held-out scans, MSE to the ground-truth
//            registration and Hausdorff / Chamfer / varifold to the scan, per method;
//   Table 2  sequence_table: interpolation (from the first and last frames of a window) and
//            extrapolation (from the first two frames) against the ground-truth frames;
//   Table 3  timing_table + machine_info: time per task and method, device, machine;
//   Table 4  model_comparison_table: means of Table 2 for chosen methods side by side;
//   write_report: DIR/report.md, DIR/report.json and the figures (PNG renders, SVG charts).
// Inputs of Table 2 are the ground-truth (registered) end frames; every predicted frame is
// compared with its ground-truth frame (same connectivity, so MSE too).
#include <baresa/eval/metrics.hpp>
#include <baresa/eval/protocol.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace baresa::eval {

struct MetricValues {
  std::optional<double> mse;  // when the meshes share the connectivity
  double hausdorff = 0.0, chamfer = 0.0, chamfer_squared = 0.0, varifold = 0.0,
         sqrt_varifold = 0.0;
};
MetricValues measure(const Mesh& result, const Mesh& reference, const CompareOptions& options);
// Mean of each metric over a list (mse only when every entry has it).
MetricValues mean_metrics(const std::vector<MetricValues>& values);

// ---- methods -------------------------------------------------------------------------------
// A registration method maps a scan to a mesh of template connectivity.
struct RegistrationMethod {
  std::string name;
  std::function<Mesh(const Mesh& scan)> run;
};
// A sequence method predicts the N frames of a window from two meshes: the first and last
// frame (interpolate) or the first two frames (extrapolate); either may be unset.
using SequencePredictor = std::function<std::vector<Mesh>(const Mesh& a, const Mesh& b, int n)>;
struct SequenceMethod {
  std::string name;
  SequencePredictor interpolate, extrapolate;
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
  MetricValues metrics;  // mse against the scan's ground truth; the rest against the scan
  double seconds = 0.0;
  Mesh registration;
};
struct RegistrationTable {
  std::vector<std::string> methods;
  std::vector<RegistrationResult> results;  // scan-major
  std::vector<std::string> failures;        // "<method> on <scan>: <error>" (no result row)
};
RegistrationTable registration_table(const EvalData& data,
                                     const std::vector<RegistrationMethod>& methods,
                                     const CompareOptions& options);

// ---- Table 2 -------------------------------------------------------------------------------
struct SequenceResult {
  int sequence = 0;  // index into EvalData::sequences
  std::string task;  // "interpolation" or "extrapolation"
  std::string method;
  std::vector<int> compared;             // window positions k compared with the truth
  std::vector<MetricValues> per_frame;   // one per compared position
  MetricValues mean;
  double seconds = 0.0;
  std::vector<Mesh> path;
};
struct SequenceTable {
  std::vector<std::string> methods;
  std::vector<SequenceResult> results;
  std::vector<std::string> failures;  // "<method> <task> of <motion>: <error>" (no result row)
};
SequenceTable sequence_table(const EvalData& data, const std::vector<SequenceMethod>& methods,
                             const CompareOptions& options);
// Mean over sequences of one motion (empty motion: all) for a task and method; nullopt when
// there is no such result.
std::optional<MetricValues> sequence_mean(const EvalData& data, const SequenceTable& table,
                                          const std::string& task, const std::string& method,
                                          const std::string& motion = {});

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
};
std::vector<TimingRow> timing_table(const RegistrationTable& registration,
                                    const SequenceTable& sequences,
                                    const std::vector<TimingRow>& extra = {});

// ---- Table 4 -------------------------------------------------------------------------------
struct ComparisonRow {
  std::string task, method;
  MetricValues mean;
  int sequences = 0;  // how many sequences the mean is over (a failed case is left out)
};
std::vector<ComparisonRow> model_comparison_table(const EvalData& data, const SequenceTable& table,
                                                  const std::vector<std::string>& methods);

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
  std::vector<std::string> missing;    // what could not be produced, and why
  CompareOptions metrics;
  double seconds = 0.0;
};

// Writes DIR/report.md, DIR/report.json and DIR/figures/* (atomically, DIR created).
// Returns the figure paths relative to DIR.
std::vector<std::string> write_report(const std::string& dir, const Report& report,
                                      const EvalData& data);

}  // namespace baresa::eval
