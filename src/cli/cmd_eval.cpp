// baresa eval: the paper's Tables 1-4 reproduced on open data (report.md, report.json, figures).
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training.hpp>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/output_folder.hpp"

namespace baresa::cli {
namespace {

int run_eval(Args& args) {
  using namespace baresa::eval;
  const CommonOptions common = common_options(args);
  const auto t0 = std::chrono::steady_clock::now();
  args.exclusive({"--quick", "--data"});
  const bool quick = args.flag("--quick");
  const bool overwrite = args.flag("--overwrite");
  const auto data_dir = args.option("--data");
  const std::string out = args.required("--out");
  const auto model_dir = args.option("--model");
  const long long identities = args.integer_in("--identities", 0, 1, 10000);  // 0: the protocol's
  const long long samples = args.integer_in("--samples", 0, 1, 100000000);
  args.finish();
  if (!quick && !data_dir) throw UsageError("give --data DIR (MakeHuman format) or --quick");
  // Every input and the output folder are checked before any work.
  std::shared_ptr<const LatentModel> model;
  if (model_dir) model = std::make_shared<const LatentModel>(LatentModel::load(*model_dir));
  OutputFolder folder(out, overwrite);

  EvalProtocol protocol = quick ? quick_protocol() : full_protocol(*data_dir);
  if (identities > 0) protocol.identities = static_cast<int>(identities);
  CompareOptions metrics;
  metrics.surface.samples = samples > 0 ? samples : protocol.samples;
  protocol.samples = metrics.surface.samples;
  metrics.compute.device = common.device;

  std::string command = "baresa eval";
  if (quick) command += " --quick";
  if (data_dir) command += " --data " + *data_dir;
  if (model_dir) command += " --model " + *model_dir;
  if (identities > 0) command += " --identities " + std::to_string(identities);
  if (samples > 0) command += " --samples " + std::to_string(samples);
  if (!common.device.empty()) command += " --device '" + common.device + "'";
  command += " --out " + out;

  progress("eval: generating held-out data (" + protocol.name + " protocol)");
  const EvalData data = generate_eval_data(protocol);

  Report rep;
  rep.protocol = protocol;
  rep.command = command;
  rep.metrics = metrics;

  std::vector<RegistrationMethod> registration = {
      vertex_match_method(data.template_mesh, protocol, common.device)};
  const SequenceMethod linear_vertex = linear_method();
  std::vector<SequenceMethod> sequences = {
      linear_vertex, h2_geodesic_method(data.template_mesh, protocol, common.device)};

  double train_seconds = 0.0;
  if (model_dir) {
    rep.model = *model_dir;
  } else {
    // Train on the train split (other identities than the held-out ones), save for reuse.
    progress("eval: training the latent model on the train split");
    const auto tt = std::chrono::steady_clock::now();
    BodyTrainingData td;
    td.identities = protocol.train_identities;
    td.seed = protocol.train_seed;
    td.shape_seed = protocol.train_shape_seed;
    td.motions = "train";
    td.frames = protocol.train_frames;
    TrainingOptions to;
    to.pose_dims = protocol.pose_dims;
    to.shape_dims = protocol.shape_dims;
    to.max_samples = protocol.train_max_samples;
    to.seed = protocol.train_seed;
    to.geodesic_compute.device = common.device;
    to.progress = !common.quiet;
    to.provenance_json = nlohmann::json({{"command", command}}).dump();
    LatentModel trained = train_latent_model(data.body, td, to);
    trained.save(folder.file("model"));
    train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tt).count();
    model = std::make_shared<const LatentModel>(std::move(trained));
    rep.model = out + "/model (trained by this run: " + std::to_string(model->pose_dims()) +
                " pose + " + std::to_string(model->shape_dims()) + " shape dimensions)";
  }
  if (model->num_vertices() != data.template_mesh.V.rows() ||
      model->faces() != data.template_mesh.F)
    throw InputError((model_dir ? *model_dir : out + "/model") +
                     ": the model's template does not have the evaluation body's connectivity (" +
                     std::to_string(data.template_mesh.V.rows()) + " vertices)");
  auto context = std::make_shared<const LatentContext>(make_latent_context(
      *model, ComputeOptions{Backend::OpenCL, Precision::Float64, common.device}));
  registration.push_back(latent_registration_method(model, context, protocol, common.device));
  const SequenceMethod lin = latent_linear_method(model);
  sequences.push_back(lin);
  sequences.push_back(latent_geodesic_method(model, context, protocol, common.device));
  std::vector<std::string> table4 = {lin.name, "BaRe-ESA"};
  rep.table1 = registration_table(data, registration, metrics);
  rep.table2 = sequence_table(data, sequences, metrics);
  for (const auto* f : {&rep.table1.failures, &rep.table2.failures})
    for (const auto& e : *f) rep.missing.push_back("failed: " + e);
  rep.table4_methods = table4;
  rep.table4 = model_comparison_table(data, rep.table2, table4);
  rep.machine = machine_info(common.device);
  rep.table3 = timing_table(rep.table1, rep.table2,
                            {{"held-out data (bodies and scans)", "synth + scan", 1,
                              data.seconds, data.seconds}});
  if (!model_dir)
    rep.table3.insert(rep.table3.begin() + 1, TimingRow{"training (train split)", "BaRe-ESA", 1,
                                                        train_seconds, train_seconds});
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto figures = write_report(folder.staging(), rep, data);
  folder.commit();
  progress("eval: wrote " + out + "/report.md, report.json and " +
           std::to_string(figures.size()) + " figures in " + std::to_string(rep.seconds) + " s");

  if (common.json) {
    nlohmann::json j = {{"out", out},
                        {"report_md", out + "/report.md"},
                        {"report_json", out + "/report.json"},
                        {"figures", figures},
                        {"missing", rep.missing},
                        {"seconds", rep.seconds},
                        {"device", rep.machine.device}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << out << "/report.md\n" << out << "/report.json\n";
    for (const auto& f : figures) std::cout << out << "/" << f << "\n";
  }
  return 0;
}

const CommandRegistration reg(
    {"eval", "reproduce the paper's Tables 1-4 on open data (report.md, report.json, figures)",
     "usage: baresa eval (--data DIR | --quick) --out DIR [--model MODEL] [--identities N]\n"
     "                   [--samples K] [--overwrite] [--device SPEC] [--quiet] [--json]\n\n"
     "Generates held-out data with fixed seeds (fresh identities, the test-split motions,\n"
     "simulated scans with noise, holes and partial views) and writes DIR/report.md,\n"
     "DIR/report.json and DIR/figures/ with\n"
     "  Table 1  registration of the scans: MSE to the ground truth, Hausdorff, Chamfer and\n"
     "           sqrt(varifold) to the scan (BaRe-ESA latent retrieval, vertex-space `match`)\n"
     "  Table 2  interpolation (from the first and last frames of each window) and\n"
     "           extrapolation (from the first two) against the ground-truth frames, per\n"
     "           motion and mean: linear models (vertex and latent), vertex-space H2 geodesic,\n"
     "           BaRe-ESA (latent geodesic)\n"
     "  Table 3  time per task and method, OpenCL device, CPU, OS, compiler, version\n"
     "  Table 4  BaRe-ESA against the linear model (means of Table 2)\n"
     "  figures  registrations beside scans, error maps, error along the paths (SVG)\n"
     "Tables that need a missing piece are listed under 'Missing' in the report.\n\n"
     "  --data DIR       MakeHuman-format directory (full protocol: template_low connectivity,\n"
     "                   3 identities, every test-split motion, 100k samples)\n"
     "  --quick          built-in mannequin (1000 vertices), 1 identity, 2 motions, 20k\n"
     "                   samples, short schedules: within two minutes on 2 cores\n"
     "  --out DIR        report directory (created; a non-empty DIR is refused unless --overwrite;\n"
     "                   a failed run leaves nothing)\n"
     "  --model MODEL    a trained latent model folder (LatentModel::load) on the evaluation\n"
     "                   body's connectivity; without it a model is trained on the train\n"
     "                   split (other identities) and saved in OUT/model\n"
     "  --identities N   number of held-out identities, >= 1 (default 3, quick 1)\n"
     "  --samples K      surface samples per mesh for Hausdorff/Chamfer, >= 1 (default 100000,\n"
     "                   quick 20000)\n"
     "  --json           print {out, report_md, report_json, figures, missing, seconds, device}\n"
     "--data and --quick exclude each other.\n\n"
     "Exit status: 0 success, 2 bad input or usage, 1 device error.\n",
     run_eval});

}  // namespace
}  // namespace baresa::cli
