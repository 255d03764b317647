#include <baresa/eval/evaluation_run.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "eval/cell_store.hpp"

namespace baresa::eval {

namespace fs = std::filesystem;

namespace {

// One line per stage with its elapsed seconds, and the stage list of the report.
struct StageClock {
  std::chrono::steady_clock::time_point run_start = std::chrono::steady_clock::now(), start;
  std::vector<std::string>* lines;
  CellStore* cells;
  int reused0 = 0, computed0 = 0, index = 0, total;
  std::string name;
  StageClock(std::vector<std::string>* l, CellStore* c, int n) : lines(l), cells(c), total(n) {}
  void begin(const std::string& stage) {
    name = stage;
    ++index;
    start = std::chrono::steady_clock::now();
    reused0 = cells->reused();
    computed0 = cells->computed();
    progress("eval: stage " + std::to_string(index) + "/" + std::to_string(total) + " " + name +
             " [" + seconds(run_start) + " s into the run]");
  }
  static std::string seconds(std::chrono::steady_clock::time_point t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count());
    return buf;
  }
  void end() {
    const int computed = cells->computed() - computed0, reused = cells->reused() - reused0;
    const std::string line = name + ": " + seconds(start) + " s (" + std::to_string(computed) +
                             " cells computed, " + std::to_string(reused) + " reused)";
    lines->push_back(line);
    progress("eval: stage " + std::to_string(index) + "/" + std::to_string(total) + " done, " + line +
             " [" + seconds(run_start) + " s into the run]");
  }
};

}  // namespace

void claim_evaluation_folder(const std::string& out, bool overwrite) {
  check_output_directory(out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw InputError(out + ": not a directory");
  if (fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
    const bool eval_folder = fs::is_directory(fs::path(out) / "cells", ec);
    if (overwrite) {
      for (const auto& e : fs::directory_iterator(out)) fs::remove_all(e.path());
    } else if (!eval_folder) {
      throw InputError(out + ": exists and is not empty (and holds no evaluation cells to resume); "
                       "give --overwrite to replace it");
    }
  }
  fs::create_directories(out, ec);
  if (ec) throw InputError(out + ": cannot create: " + ec.message());
}

namespace {

// DIR/<name> replaced by STAGING/<name> (a file or a folder).
void move_into(const std::string& staging, const std::string& dir, const std::string& name) {
  const fs::path from = fs::path(staging) / name, to = fs::path(dir) / name;
  if (!fs::exists(from)) return;
  std::error_code ec;
  if (fs::is_directory(to, ec)) fs::remove_all(to, ec);
  fs::rename(from, to);
}

// The protocol of --quick or --data with the options' overrides, and the metrics it is
// measured with (--samples, --device).
void protocol_and_metrics(const EvaluationRunOptions& o, EvalProtocol& protocol, CompareOptions& metrics) {
  protocol = o.quick ? quick_protocol() : full_protocol(*o.data, o.full_size);
  if (o.identities > 0) protocol.identities = o.identities;
  if (o.unseen >= 0) protocol.unseen_poses = o.unseen;
  metrics.surface.samples = o.samples > 0 ? o.samples : protocol.samples;
  protocol.samples = metrics.surface.samples;
  metrics.compute.device = o.device;
}

// The model (named model_name in the message) must have the evaluation body's template.
void check_model_template(const LatentModel& model, const EvalData& data, const std::string& model_name) {
  if (model.num_vertices() != data.template_mesh.V.rows() || model.faces() != data.template_mesh.F)
    throw InputError(model_name +
                     ": the model's template does not have the evaluation body's connectivity (" +
                     std::to_string(data.template_mesh.V.rows()) + " vertices)");
}

// The closing progress lines: what was written, and how many cells failed.
void report_written(const std::string& out, const std::vector<std::string>& figures,
                    const std::vector<std::string>& failed, std::chrono::steady_clock::time_point t0,
                    const CellStore& cells) {
  progress("eval: wrote " + out + "/report.md, report.json and " + std::to_string(figures.size()) +
           " figures in " + StageClock::seconds(t0) + " s (" + std::to_string(cells.computed()) +
           " cells computed, " + std::to_string(cells.reused()) + " reused from an earlier run)");
  if (!failed.empty())
    progress("eval: " + std::to_string(failed.size()) + " cells failed (listed first in report.md); exit status 3");
}

// The latent model an evaluation without --model runs: the one an earlier run with the same
// inputs kept in OUT/model, else one trained on the train split (other identities than the
// held-out ones), kept in OUT/model and reused by a rerun with the same protocol. Sets
// train_seconds to its training time.
std::shared_ptr<const LatentModel> stored_or_trained_model(const std::string& out, const EvalProtocol& protocol,
                                                           const EvalData& data, const EvaluationRunOptions& o,
                                                           const std::string& command, CellStore& model_cells,
                                                           double& train_seconds) {
  std::shared_ptr<const LatentModel> model;
  const std::string model_path = out + "/model";
  if (const auto stored = model_cells.find("model"); stored && fs::exists(model_path + "/model.json")) {
    auto loaded = std::make_shared<const LatentModel>(LatentModel::load(model_path));
    if (loaded->fingerprint() == (*stored)["fingerprint"].get<std::string>()) {
      model = loaded;
      train_seconds = (*stored)["seconds"].get<double>();
      progress("eval: the latent model of an earlier run with the same inputs: " + model_path);
    }
  }
  if (!model) {
    progress("eval: training the latent model on the train split");
    const auto tt = std::chrono::steady_clock::now();
    BodyTrainingData td;
    td.identities = protocol.train_identities;
    td.seed = protocol.train_seed;
    td.shape_seed = protocol.train_shape_seed;
    td.motions = "train";
    td.frames = protocol.train_frames;
    td.random_motions = protocol.train_random_motions;
    td.motion_seed = protocol.train_motion_seed;
    TrainingOptions to;
    to.pose_dims = protocol.pose_dims;
    to.shape_dims = protocol.shape_dims;
    to.max_samples = protocol.train_max_samples;
    to.seed = protocol.train_seed;
    to.geodesic_compute.device = o.device;
    to.progress = o.progress;
    to.provenance_json = nlohmann::json({{"command", command}}).dump();
    LatentModel trained = train_latent_model(data.body, td, to);
    train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tt).count();
    const std::string partial = out + "/.model.partial";
    std::error_code ec;
    fs::remove_all(partial, ec);
    trained.save(partial);
    fs::remove_all(model_path, ec);
    fs::rename(partial, model_path);
    model_cells.store("model", {{"fingerprint", trained.fingerprint()}, {"seconds", train_seconds}});
    model = std::make_shared<const LatentModel>(std::move(trained));
  }
  return model;
}

// The metric every latent method runs under, and how it was decided (the model's provenance).
std::string metric_description(const LatentModel& model) {
  const H2Parameters& mp = model.metric();
  char weights[160];
  std::snprintf(weights, sizeof weights, "; split H2 metric (a0, a1, b1, c1, d1, a2) = (%.4g, %.4g, %.4g, %.4g, %.4g, %.4g)",
                mp.a0, mp.a1, mp.b1, mp.c1, mp.d1, mp.a2);
  std::string description = weights;
  const auto prov = nlohmann::json::parse(model.provenance_json.empty() ? "{}" : model.provenance_json, nullptr, false);
  if (prov.is_object() && prov.contains("metric_choice") && prov["metric_choice"].contains("chosen"))
    description += ", chosen on the training data: " + prov["metric_choice"]["chosen"].value("label", std::string());
  return description;
}

// The codes random generation fits its mixtures to: those retrieved from the window scans, else
// the encoded ground truth of every window.
std::vector<Eigen::VectorXd> generation_codes(const WindowRegistrations& windows, const EvalData& data,
                                              const LatentModel& model) {
  std::vector<Eigen::VectorXd> codes;
  for (const auto& seq : windows.done)
    for (const auto& r : seq)
      if (r) codes.push_back(r->code);
  if (codes.empty())
    for (const auto& seq : data.sequences)
      for (const auto& m : seq.truth) codes.push_back(model.encode(m.V));
  return codes;
}

// What the report says of the model: --model's path, or OUT/model with its dimensions.
std::string model_description(const EvaluationRunOptions& o, const LatentModel& model) {
  if (o.model) return *o.model;
  return o.out + "/model (trained by this run: " + std::to_string(model.pose_dims()) + " pose + " +
         std::to_string(model.shape_dims()) + " shape dimensions)";
}

// Table 3: the tasks' times, with the data generation, the training (when this run trained the
// model) and the random generation.
std::vector<TimingRow> run_timing_table(const Report& rep, const EvalData& data, bool trained,
                                        double train_seconds) {
  std::vector<TimingRow> table3 = timing_table(rep.table1, rep.table2,
                                               {{"held-out data (bodies and scans)", "synth + scan", 1,
                                                 data.seconds, data.seconds, ""}});
  if (trained)
    table3.insert(table3.begin() + 1, TimingRow{"training (train split)", "BaRe-ESA", 1,
                                                train_seconds, train_seconds, "< 1 h"});
  if (rep.generation)
    table3.push_back({"random generation", "BaRe-ESA", rep.generation->requested,
                      rep.generation->seconds / std::max(1, rep.generation->requested),
                      rep.generation->seconds, ""});
  return table3;
}

// The report's last entries (machine, Table 3, failed cells, seconds since t0); returns the
// failed cells.
std::vector<std::string> complete_report(Report& rep, const EvalData& data, const EvaluationRunOptions& o,
                                         double train_seconds, std::chrono::steady_clock::time_point t0) {
  rep.machine = machine_info(o.device);
  rep.table3 = run_timing_table(rep, data, !o.model, train_seconds);
  const std::vector<std::string> failed = failed_cells(rep, data);
  for (const auto& e : failed) rep.missing.push_back("failed: " + e);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return failed;
}

// The report's files go to a staging folder inside OUT, then each replaces its old copy.
// Returns the figures written.
std::vector<std::string> write_report_through_staging(const std::string& out, const Report& rep,
                                                      const EvalData& data) {
  const std::string staging = out + "/.report.partial-" + std::to_string(::getpid());
  std::vector<std::string> figures;
  try {
    figures = write_report(staging, rep, data);
    for (const char* name : {"figures", "report.json", "report.md"}) move_into(staging, out, name);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(staging, ec);
  return figures;
}

EvaluationRunResult run_result(const Report& rep, const std::vector<std::string>& figures,
                               const std::vector<std::string>& failed, const CellStore& cells) {
  EvaluationRunResult result;
  result.figures = figures;
  result.failed = failed;
  result.missing = rep.missing;
  result.stages = rep.stages;
  result.cells_computed = cells.computed();
  result.cells_reused = cells.reused();
  result.seconds = rep.seconds;
  result.device = rep.machine.device;
  return result;
}

}  // namespace

std::string evaluation_command(const EvaluationRunOptions& o) {
  std::string c = "baresa eval";
  if (o.quick) c += " --quick";
  if (o.data) c += " --data " + *o.data;
  if (o.full_size) c += " --full-size";
  if (o.model) c += " --model " + *o.model;
  if (o.identities > 0) c += " --identities " + std::to_string(o.identities);
  if (o.samples > 0) c += " --samples " + std::to_string(o.samples);
  if (o.unseen >= 0) c += " --unseen " + std::to_string(o.unseen);
  if (!o.device.empty()) c += " --device '" + o.device + "'";
  return c + " --out " + o.out;
}

void check_evaluation_run_options(const EvaluationRunOptions& o) {
  check_integer_range("eval", "identities", o.identities, 0, 10000);
  check_integer_range("eval", "samples", o.samples, 0, 100000000);
  check_integer_range("eval", "unseen", o.unseen, -1, 1000);
}

EvaluationRunResult run_evaluation(const EvaluationRunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_evaluation_run_options(o);  // the options, every input and the output folder before any work
  const std::string& out = o.out;
  std::shared_ptr<const LatentModel> model;
  if (o.model) model = std::make_shared<const LatentModel>(LatentModel::load(*o.model));
  EvalProtocol protocol;
  CompareOptions metrics;
  protocol_and_metrics(o, protocol, metrics);
  claim_evaluation_folder(out, o.overwrite);

  // What every stored cell depends on: the protocol, the metrics, the build, then the model.
  nlohmann::json inputs = {{"protocol", protocol_json(protocol, metrics)},
                           {"baresa_version", machine_version()},
                           {"device", o.device}};
  CellStore model_cells(out + "/cells", inputs);
  Report rep;
  StageClock stage(&rep.stages, &model_cells, 8);

  stage.begin("held-out data (bodies and scans)");
  const EvalData data = generate_eval_data(protocol);
  stage.end();
  rep.protocol = protocol;
  rep.command = o.command.empty() ? evaluation_command(o) : o.command;
  rep.metrics = metrics;

  stage.begin("latent model");
  double train_seconds = 0.0;
  if (!o.model) model = stored_or_trained_model(out, protocol, data, o, rep.command, model_cells, train_seconds);
  rep.model = model_description(o, *model) + metric_description(*model);
  check_model_template(*model, data, o.model ? *o.model : out + "/model");
  stage.end();

  inputs["model_fingerprint"] = model->fingerprint();
  CellStore cells(out + "/cells", inputs);
  stage.cells = &cells;

  auto context = std::make_shared<const LatentContext>(make_latent_context(
      *model, ComputeOptions{Backend::OpenCL, Precision::Float64, o.device}));
  const std::vector<RegistrationMethod> registration = {
      latent_registration_method(model, context, protocol, o.device),
      vertex_match_method(data.template_mesh, protocol, o.device), floor_method(model)};
  const SequenceMethod lin = latent_linear_method(model);
  const std::vector<SequenceMethod> sequences = {linear_method(),
                                                 h2_geodesic_method(data.template_mesh, protocol, o.device),
                                                 lin, latent_geodesic_method(model, context, protocol, o.device)};

  stage.begin("Table 1: registration of the scans");
  rep.table1 = registration_table(data, registration, metrics, &cells);
  stage.end();

  stage.begin("registration of the window scans (Table 2 from scans)");
  const WindowRegistrations windows =
      register_window_scans(data, latent_scan_registrar(model, context, protocol, o.device), &cells);
  stage.end();

  stage.begin("Table 2: interpolation and extrapolation");
  rep.table2 = sequence_table(data, sequences, metrics, &cells, &windows);
  stage.end();
  rep.table4_methods = {lin.name, "BaRe-ESA"};
  rep.table4 = model_comparison_table(data, rep.table2, rep.table4_methods);

  stage.begin("motion transfer");
  rep.transfer = transfer_table(data, *model, metrics, &cells);
  stage.end();

  stage.begin("random generation");
  if (protocol.generation_count > 0)
    rep.generation =
        generation_summary(*model, generation_codes(windows, data, *model), protocol, o.device, &cells);
  stage.end();

  stage.begin("report");
  const std::vector<std::string> failed = complete_report(rep, data, o, train_seconds, t0);
  const std::vector<std::string> figures = write_report_through_staging(out, rep, data);
  stage.end();
  report_written(out, figures, failed, t0, cells);

  return run_result(rep, figures, failed, cells);
}

}  // namespace baresa::eval
