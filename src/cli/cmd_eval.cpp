// baresa eval: the paper's Tables 1-4 reproduced on open data (report.md, report.json, figures).
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training.hpp>
#include <baresa/core/atomic_file.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "cli/command.hpp"
#include "eval/cell_store.hpp"

namespace baresa::cli {
namespace {

// The exit status of a run whose report was written but some of whose cells failed.
constexpr int kExitFailedCells = 3;

// One line per stage with its elapsed seconds, and the stage list of the report.
struct StageClock {
  std::chrono::steady_clock::time_point run_start = std::chrono::steady_clock::now(), start;
  std::vector<std::string>* lines;
  eval::CellStore* cells;
  int reused0 = 0, computed0 = 0, index = 0, total;
  std::string name;
  StageClock(std::vector<std::string>* l, eval::CellStore* c, int n) : lines(l), cells(c), total(n) {}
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

// The eval output folder: an eval's own folder (OUT/cells) is resumed; any other non-empty
// folder is refused unless --overwrite, which also discards an eval's stored cells.
void claim_eval_folder(const std::string& out, bool overwrite) {
  namespace fs = std::filesystem;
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

// DIR/<name> replaced by STAGING/<name> (a file or a folder).
void move_into(const std::string& staging, const std::string& dir, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path from = fs::path(staging) / name, to = fs::path(dir) / name;
  if (!fs::exists(from)) return;
  std::error_code ec;
  if (fs::is_directory(to, ec)) fs::remove_all(to, ec);
  fs::rename(from, to);
}

int run_eval(Args& args) {
  using namespace baresa::eval;
  namespace fs = std::filesystem;
  const CommonOptions common = common_options(args);
  const auto t0 = std::chrono::steady_clock::now();
  if (const auto readme = args.option("--readme")) {
    // The README's results block from a report folder's report.json (no evaluation).
    const auto prefix = args.option("--figure-prefix");
    args.finish();
    const std::string path = *readme + "/report.json";
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open");
    std::stringstream ss;
    ss << in.rdbuf();
    std::cout << readme_results_block(ss.str(), prefix ? *prefix : *readme + "/");
    return 0;
  }
  args.exclusive({"--quick", "--data"});
  const bool quick = args.flag("--quick");
  const bool overwrite = args.flag("--overwrite");
  const bool full_size = args.flag("--full-size");
  const auto data_dir = args.option("--data");
  const std::string out = args.required("--out");
  const auto model_dir = args.option("--model");
  const long long identities = args.integer_in("--identities", 0, 1, 10000);  // 0: the protocol's
  const long long samples = args.integer_in("--samples", 0, 1, 100000000);
  const long long unseen = args.integer_in("--unseen", -1, 0, 1000);  // -1: the protocol's
  args.finish();
  if (!quick && !data_dir) throw UsageError("give --data DIR (MakeHuman format) or --quick");
  if (quick && full_size) throw UsageError("--full-size needs --data (the MakeHuman template)");
  // Every input and the output folder are checked before any work.
  std::shared_ptr<const LatentModel> model;
  if (model_dir) model = std::make_shared<const LatentModel>(LatentModel::load(*model_dir));
  EvalProtocol protocol = quick ? quick_protocol() : full_protocol(*data_dir, full_size);
  if (identities > 0) protocol.identities = static_cast<int>(identities);
  if (unseen >= 0) protocol.unseen_poses = static_cast<int>(unseen);
  CompareOptions metrics;
  metrics.surface.samples = samples > 0 ? samples : protocol.samples;
  protocol.samples = metrics.surface.samples;
  metrics.compute.device = common.device;
  claim_eval_folder(out, overwrite);

  std::string command = "baresa eval";
  if (quick) command += " --quick";
  if (data_dir) command += " --data " + *data_dir;
  if (full_size) command += " --full-size";
  if (model_dir) command += " --model " + *model_dir;
  if (identities > 0) command += " --identities " + std::to_string(identities);
  if (samples > 0) command += " --samples " + std::to_string(samples);
  if (unseen >= 0) command += " --unseen " + std::to_string(unseen);
  if (!common.device.empty()) command += " --device '" + common.device + "'";
  command += " --out " + out;

  // What every stored cell depends on: the protocol, the metrics, the build, then the model.
  nlohmann::json inputs = {{"protocol", protocol_json(protocol, metrics)},
                           {"baresa_version", machine_version()},
                           {"device", common.device}};
  CellStore model_cells(out + "/cells", inputs);
  Report rep;
  StageClock stage(&rep.stages, &model_cells, 8);

  stage.begin("held-out data (bodies and scans)");
  const EvalData data = generate_eval_data(protocol);
  stage.end();
  rep.protocol = protocol;
  rep.command = command;
  rep.metrics = metrics;

  stage.begin("latent model");
  double train_seconds = 0.0;
  if (model_dir) {
    rep.model = *model_dir;
  } else {
    // Trained on the train split (other identities than the held-out ones), kept in OUT/model
    // and reused by a rerun with the same protocol.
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
      to.geodesic_compute.device = common.device;
      to.progress = !common.quiet;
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
    rep.model = out + "/model (trained by this run: " + std::to_string(model->pose_dims()) +
                " pose + " + std::to_string(model->shape_dims()) + " shape dimensions)";
  }
  if (model->num_vertices() != data.template_mesh.V.rows() ||
      model->faces() != data.template_mesh.F)
    throw InputError((model_dir ? *model_dir : out + "/model") +
                     ": the model's template does not have the evaluation body's connectivity (" +
                     std::to_string(data.template_mesh.V.rows()) + " vertices)");
  stage.end();

  inputs["model_fingerprint"] = model->fingerprint();
  CellStore cells(out + "/cells", inputs);
  stage.cells = &cells;

  auto context = std::make_shared<const LatentContext>(make_latent_context(
      *model, ComputeOptions{Backend::OpenCL, Precision::Float64, common.device}));
  std::vector<RegistrationMethod> registration = {
      latent_registration_method(model, context, protocol, common.device),
      vertex_match_method(data.template_mesh, protocol, common.device), floor_method(model)};
  const SequenceMethod lin = latent_linear_method(model);
  std::vector<SequenceMethod> sequences = {linear_method(),
                                           h2_geodesic_method(data.template_mesh, protocol, common.device),
                                           lin, latent_geodesic_method(model, context, protocol, common.device)};
  const std::vector<std::string> table4 = {lin.name, "BaRe-ESA"};

  stage.begin("Table 1: registration of the scans");
  rep.table1 = registration_table(data, registration, metrics, &cells);
  stage.end();

  stage.begin("registration of the window scans (Table 2 from scans)");
  const WindowRegistrations windows =
      register_window_scans(data, latent_scan_registrar(model, context, protocol, common.device), &cells);
  stage.end();

  stage.begin("Table 2: interpolation and extrapolation");
  rep.table2 = sequence_table(data, sequences, metrics, &cells, &windows);
  stage.end();
  rep.table4_methods = table4;
  rep.table4 = model_comparison_table(data, rep.table2, table4);

  stage.begin("motion transfer");
  rep.transfer = transfer_table(data, *model, metrics, &cells);
  stage.end();

  stage.begin("random generation");
  if (protocol.generation_count > 0) {
    std::vector<Eigen::VectorXd> codes;  // the codes retrieved from the window scans
    for (const auto& seq : windows.done)
      for (const auto& r : seq)
        if (r) codes.push_back(r->code);
    if (codes.empty())
      for (const auto& seq : data.sequences)
        for (const auto& m : seq.truth) codes.push_back(model->encode(m.V));
    rep.generation = generation_summary(*model, codes, protocol, common.device, &cells);
  }
  stage.end();

  stage.begin("report");
  rep.machine = machine_info(common.device);
  rep.table3 = timing_table(rep.table1, rep.table2,
                            {{"held-out data (bodies and scans)", "synth + scan", 1,
                              data.seconds, data.seconds, ""}});
  if (!model_dir)
    rep.table3.insert(rep.table3.begin() + 1, TimingRow{"training (train split)", "BaRe-ESA", 1,
                                                        train_seconds, train_seconds, "< 1 h"});
  if (rep.generation)
    rep.table3.push_back({"random generation", "BaRe-ESA", rep.generation->requested,
                          rep.generation->seconds / std::max(1, rep.generation->requested),
                          rep.generation->seconds, ""});
  const std::vector<std::string> failed = failed_cells(rep, data);
  for (const auto& e : failed) rep.missing.push_back("failed: " + e);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The report's files go to a staging folder inside OUT, then each replaces its old copy.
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
  stage.end();
  progress("eval: wrote " + out + "/report.md, report.json and " + std::to_string(figures.size()) +
           " figures in " + StageClock::seconds(t0) + " s (" + std::to_string(cells.computed()) +
           " cells computed, " + std::to_string(cells.reused()) + " reused from an earlier run)");
  if (!failed.empty())
    progress("eval: " + std::to_string(failed.size()) + " cells failed (listed first in report.md); exit status 3");

  if (common.json) {
    nlohmann::json j = {{"out", out},
                        {"report_md", out + "/report.md"},
                        {"report_json", out + "/report.json"},
                        {"figures", figures},
                        {"failed", failed},
                        {"missing", rep.missing},
                        {"stages", rep.stages},
                        {"cells_computed", cells.computed()},
                        {"cells_reused", cells.reused()},
                        {"seconds", rep.seconds},
                        {"device", rep.machine.device}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << out << "/report.md\n" << out << "/report.json\n";
    for (const auto& f : figures) std::cout << out << "/" << f << "\n";
  }
  return failed.empty() ? 0 : kExitFailedCells;
}

const CommandRegistration reg(
    {"eval", "reproduce the paper's Tables 1-4 on open data (report.md, report.json, figures)",
     "usage: baresa eval (--data DIR [--full-size] | --quick) --out DIR [--model MODEL]\n"
     "                   [--identities N] [--samples K] [--unseen N] [--overwrite]\n"
     "                   [--device SPEC] [--quiet] [--json]\n"
     "       baresa eval --readme DIR [--figure-prefix P]\n\n"
     "Generates held-out data with fixed seeds (fresh identities, the test-split motions,\n"
     "poses outside every motion, simulated scans with noise, holes and partial views) and\n"
     "writes DIR/report.md, DIR/report.json and DIR/figures/ with\n"
     "  Table 1  registration of the scans (test-motion frames and unseen poses): BaRe-ESA\n"
     "           latent fit, its refinement, vertex-space `match`, the model's floor (the\n"
     "           truth's least-squares projection); vertex error and MSE to the truth,\n"
     "           Hausdorff, Chamfer and sqrt(varifold) to the scan, seconds\n"
     "  Table 2  interpolation (from the first and last frames of each window) and\n"
     "           extrapolation (from the first two), from ground-truth frames and from raw\n"
     "           scans of them, against the ground-truth frames: the paper's protocol (every\n"
     "           frame) and the strict one (the frames not given), per motion and mean\n"
     "  Table 3  time per task and method beside the paper's GPU figures; device, CPU, OS\n"
     "  Table 4  BaRe-ESA against the linear model (means of Table 2 over the same windows)\n"
     "  transfer, generation, figures (registrations, error maps, error along the paths)\n"
     "Every cell is kept in DIR/cells as it finishes: a run that is killed, run again with\n"
     "the same command, reuses the cells whose inputs (protocol, seeds, model, version) are\n"
     "unchanged. A method that fails on an input keeps its row with the failure; means\n"
     "compare methods over the inputs all of them succeeded on.\n\n"
     "  --data DIR       MakeHuman-format directory (full protocol: template_low connectivity,\n"
     "                   3 identities, every test-split motion, 8 unseen poses, 100k samples)\n"
     "  --full-size      with --data: the full template (13,380 vertices) instead of template_low\n"
     "  --quick          built-in mannequin (1000 vertices), 1 identity, 2 motions, 2 unseen\n"
     "                   poses, 20k samples, short schedules: within two minutes on 2 cores\n"
     "  --out DIR        report directory (created; an earlier eval's DIR is resumed; any other\n"
     "                   non-empty DIR is refused unless --overwrite, which also discards the\n"
     "                   stored cells)\n"
     "  --model MODEL    a trained latent model folder (LatentModel::load) on the evaluation\n"
     "                   body's connectivity; without it a model is trained on the train\n"
     "                   split (other identities) and saved in OUT/model\n"
     "  --identities N   number of held-out identities, >= 1 (default 3, quick 1)\n"
     "  --unseen N       scans in unseen poses, >= 0 (default 8, quick 2)\n"
     "  --samples K      surface samples per mesh for Hausdorff/Chamfer, >= 1 (default 100000,\n"
     "                   quick 20000)\n"
     "  --json           print {out, report_md, report_json, figures, failed, missing, stages,\n"
     "                   cells_computed, cells_reused, seconds, device}\n"
     "  --readme DIR     print the README's results block (Tables 1, 2, 4, two figures) from\n"
     "                   DIR/report.json; figure links start with --figure-prefix (default DIR/)\n"
     "--data and --quick exclude each other.\n\n"
     "Exit status: 0 every cell filled, 3 the report is written but some cells failed (the\n"
     "report's first line and --json's \"failed\" list them), 2 bad input or usage, 1 device\n"
     "error.\n",
     run_eval});

}  // namespace
}  // namespace baresa::cli
