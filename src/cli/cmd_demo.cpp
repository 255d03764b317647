// baresa demo: the BaRe-ESA problems end to end on built-in data only (the procedural
// mannequin): training data, a small latent model, retrieval of a noisy holed scan of a
// held-out identity in a held-out pose, interpolation between two scans, motion transfer,
// and a summary with the errors measured against the ground truth.
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/direct_bases.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/render/render.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/mannequin.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/command.hpp"
#include "cli/output_folder.hpp"
#include "cli/registration_folder.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double mean_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }


synth::Motion sampled(const synth::BodyModel& body, const std::string& name, int frames) {
  return synth::mannequin_motion(body, name, frames / synth::mannequin_motion_duration(name), frames);
}

int run_demo(Args& args) {
  const auto t_all = Clock::now();
  const CommonOptions common = common_options(args);
  const std::string out = args.option("--out", "build/demo");
  const long long resolution = args.integer("--resolution", 1500);
  const auto schedule = args.option("--schedule");  // default: the trained model's own
  const bool direct = args.flag("--direct-bases");
  const bool overwrite = args.flag("--overwrite");
  const auto files = args.positionals();
  args.finish();
  if (!files.empty()) throw UsageError("demo takes no positional arguments");
  if (resolution < 800 || resolution > 20000) throw UsageError("--resolution must be in 800..20000");
  // Everything that can be checked is checked before the training: the schedule, the folder.
  const Schedule retrieval_schedule = schedule ? load_latent_schedule(*schedule) : Schedule{};
  OutputFolder folder(out, overwrite);
  const fs::path d(folder.staging());
  json timing;
  auto say = [&](const std::string& s) {
    progress("demo: " + s);  // progress, on stderr (--quiet silences it; stdout keeps the summary)
  };

  // 1. Training data and model: the mannequin's train motions (synth split), the test
  // motions are held out.
  auto t = Clock::now();
  const synth::BodySource source = synth::open_body("mannequin", false, static_cast<int>(resolution));
  const synth::BodyModel& body = source.model;
  const std::vector<std::string> kTrain = source.motion_selection("train");
  const std::vector<std::string> kHeldOut = source.motion_selection("test");
  std::string bases;
  LatentModel model;
  if (direct) {
    say("mannequin (" + std::to_string(resolution) + " vertices): direct bases from the train motions");
    std::vector<synth::Motion> train;
    for (const auto& n : kTrain) train.push_back(sampled(body, n, 16));
    DirectBasisOptions bo;
    bo.pose_dims = 20;
    bo.shape_dims = 12;
    model = direct_latent_model(body, train, bo);
    bases = "direct: Euclidean SVD of frame differences (pose), the mannequin's shape modes (shape)";
  } else {
    say("mannequin (" + std::to_string(resolution) + " vertices): training a latent model (train motions of 3 " +
        "identities at 8 fps; shape from H2 geodesics to 8 identities)");
    BodyTrainingData data;
    data.identities = 3;
    data.motions = "train";
    data.fps = 8.0;
    data.shape_identities = 8;
    TrainingOptions to;
    to.pose_dims = 24;
    to.shape_dims = 8;
    to.geodesic.lbfgs.max_iterations = 12;  // the initial velocity settles early (demo budget)
    to.progress = !common.quiet;
    to.geodesic_compute.device = common.device;
    model = train_latent_model(source, data, to);
    bases = "trained (train_latent_model): tangent PCA of frame differences (pose), of H2 geodesic velocities (shape)";
  }
  model.save((d / "model").string());
  timing["model"] = since(t);
  say("model: " + std::to_string(model.pose_dims()) + " pose + " + std::to_string(model.shape_dims()) +
      " shape dims -> " + (fs::path(out) / "model").string());

  // 2. Two held-out identities in held-out poses, scanned (2.5 cm re-meshing, 2 mm noise, 3 holes).
  DeterministicRandom rng(2026);
  struct Subject {
    std::string name;
    Eigen::VectorXd shape;
    synth::Pose pose;
    Mesh truth, scan;
  };
  std::vector<Subject> subjects;
  // Scan a is caught at frame 8 of 16 of a held-out motion, whose remaining frames are the
  // motion transferred onto it (step 5); scan b in another held-out motion.
  constexpr int kTransferStart = 8, kTransferFrames = 8;
  const std::pair<std::string, int> poses[2] = {{kHeldOut.at(0), kTransferStart},
                                                {kHeldOut.at(2 % kHeldOut.size()), 12}};
  for (int i = 0; i < 2; ++i) {
    Subject s;
    s.name = i == 0 ? "a" : "b";
    s.shape = Eigen::VectorXd(body.num_shapes());
    for (int k = 0; k < s.shape.size(); ++k) s.shape[k] = 0.8 * rng.normal();
    s.pose = sampled(body, poses[i].first, 16).frames[poses[i].second];
    s.truth = synth::pose_body(body, s.shape, s.pose).mesh;
    ScanOptions so;
    so.voxel = 0.025;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 11 + i;
    s.scan = simulate_scan(s.truth, so);
    write_mesh((d / ("scan_" + s.name + ".ply")).string(), s.scan);
    write_mesh((d / ("truth_" + s.name + ".obj")).string(), s.truth);
    subjects.push_back(std::move(s));
  }

  // 3. Retrieval.
  RegistrationOptions ro;
  ro.schedule = retrieval_schedule;
  ro.progress = !common.quiet;
  ro.varifold_compute.device = common.device;
  ro.h2_compute.device = common.device;
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  json reg_json = json::array();
  std::vector<RegistrationResult> regs;
  for (auto& s : subjects) {
    say("register scan " + s.name + " (" + std::to_string(s.scan.V.rows()) + " vertices; held-out identity, pose '" +
        (s.name == "a" ? poses[0].first : poses[1].first) + "')");
    t = Clock::now();
    ro.label = "register " + s.name;
    RegistrationResult r = register_scan(model, s.scan, ro, &context);
    const fs::path rd = d / ("register_" + s.name);
    fs::create_directories(rd);
    json doc = write_registration(rd.string(), model, r, ro, context, s.scan,
                                  (fs::path(out) / ("scan_" + s.name + ".ply")).string(),
                                  (fs::path(out) / "model").string(), true);
    const double err = mean_error(r.registered_in_scan_frame().V, s.truth.V);
    const double best = mean_error(model.decode(model.encode(s.truth.V)), s.truth.V);
    const FitMetrics gt_fit = fit_metrics(s.truth, s.scan);
    reg_json.push_back({{"scan", s.name},
                        {"scan_vertices", s.scan.V.rows()},
                        {"mean_vertex_error_mm", 1e3 * err},
                        {"template_vertex_error_mm", 1e3 * mean_error(model.template_mesh().V, s.truth.V)},
                        {"model_projection_error_mm", 1e3 * best},
                        {"chamfer_mm", 1e3 * doc["chamfer"].get<double>()},
                        {"sqrt_varifold", doc["sqrt_varifold"]},
                        {"truth_chamfer_mm", 1e3 * gt_fit.chamfer},
                        {"truth_sqrt_varifold", gt_fit.sqrt_varifold},
                        {"seconds", r.seconds}});
    timing["register_" + s.name] = since(t);
    regs.push_back(std::move(r));
  }

  // 4. Interpolation between the two scans (free ends with data terms).
  say("interpolate scan a -> scan b (8 points)");
  t = Clock::now();
  InterpolationOptions io;
  io.points = 8;
  io.iterations = 25;
  io.progress = !common.quiet;
  io.varifold_compute.device = common.device;
  const InterpolationResult ip = interpolate(model, {regs[0].code, regs[0].scan}, {regs[1].code, regs[1].scan}, io,
                                             &context);
  InterpolationOptions lin = io;
  lin.linear = true;
  const InterpolationResult lp = interpolate(model, {regs[0].code, {}}, {regs[1].code, {}}, lin, &context);
  const fs::path idir = d / "interpolation";
  fs::create_directories(idir);
  std::vector<Mesh> ip_meshes;
  for (int k = 0; k < io.points; ++k) {
    ip_meshes.push_back(Mesh{ip.frames[k], model.faces()});
    write_mesh((idir / strip_name(k, "frame", "obj")).string(), ip_meshes.back());
  }
  write_codes((idir / "codes.npy").string(), ip.codes);
  timing["interpolate"] = since(t);
  json ip_json = {{"points", io.points},
                  {"energy", ip.energy},
                  {"linear_energy", lp.energy},
                  {"start_error_mm", 1e3 * mean_error(regs[0].scan_to_model.inverse().apply(ip.frames.front()),
                                                      subjects[0].truth.V)},
                  {"end_error_mm", 1e3 * mean_error(regs[1].scan_to_model.inverse().apply(ip.frames.back()),
                                                    subjects[1].truth.V)},
                  {"iterations", ip.iterations},
                  {"seconds", ip.seconds}};

  // 5. Motion transfer, β + (α_t − α_0): the held-out motion scan a was caught in, from that
  // pose on (frames 8..15 of 16), as the mean body performs it (its meshes encoded by least
  // squares), onto scan a's retrieved code β. The motion starts in the pose β was scanned in,
  // so every transferred frame has a truth: a's body in that frame of the motion.
  const std::string moved_name = poses[0].first;
  say("transfer the rest of the held-out motion '" + moved_name + "' (" + std::to_string(kTransferFrames) +
      " frames, as the mean body performs it) onto scan a's body");
  t = Clock::now();
  const synth::Motion whole = sampled(body, moved_name, 16);
  std::vector<synth::Pose> punch_frames(whole.frames.begin() + kTransferStart,
                                        whole.frames.begin() + kTransferStart + kTransferFrames);
  PathCodes motion_codes;
  for (const auto& p : punch_frames)
    motion_codes.push_back(model.encode(synth::pose_body(body, Eigen::VectorXd::Zero(body.num_shapes()), p).mesh.V));
  const PathCodes moved = transfer_motion(model, motion_codes, regs[0].code);
  const fs::path tdir = d / "transfer";
  fs::create_directories(tdir);
  std::vector<Mesh> tr_meshes;
  double tr_err = 0.0, tr_best = 0.0;
  std::vector<Vertices> tr_truth;
  std::vector<double> tr_errors;
  for (std::size_t k = 0; k < moved.size(); ++k) {
    // In scan a's frame, where its truth is (the code lives in the model's frame).
    tr_meshes.push_back(Mesh{regs[0].scan_to_model.inverse().apply(model.decode(moved[k])), model.faces()});
    write_mesh((tdir / strip_name(static_cast<int>(k), "frame", "obj")).string(), tr_meshes.back());
    tr_truth.push_back(synth::pose_body(body, subjects[0].shape, punch_frames[k]).mesh.V);
    tr_errors.push_back(mean_error(tr_meshes.back().V, tr_truth.back()));
    tr_err += tr_errors.back();
    tr_best += mean_error(model.decode(model.encode(tr_truth.back())), tr_truth.back());  // the model's best
  }
  write_codes((tdir / "codes.npy").string(), moved);
  timing["transfer"] = since(t);
  json tr_json = {{"frames", moved.size()}, {"mean_vertex_error_mm", 1e3 * tr_err / moved.size()},
                  {"model_projection_error_mm", 1e3 * tr_best / moved.size()}};

  // 6. Contact sheet, every cell labelled. Row 1: scan | registration coloured by its error
  // to the truth | truth, for a and b, then the model's best for a and b (the least-squares
  // projection of the truth, same colours); row 2: the interpolation a -> b; row 3: the
  // transfer, coloured by its error to the true motion re-shaped.
  t = Clock::now();
  std::vector<Mesh> sheet(3 * 8);
  std::vector<VertexColors> colors(3 * 8);
  std::vector<std::string> cells(3 * 8);
  auto error_colours = [](const Vertices& v, const Vertices& truth) {
    return colormap(1e3 * (v - truth).rowwise().norm(), 0.0, 20.0);
  };
  for (int i = 0; i < 2; ++i) {
    const Subject& sub = subjects[i];
    const Mesh reg = regs[i].registered_in_scan_frame();
    const Mesh best{model.decode(model.encode(sub.truth.V)), model.faces()};
    char text[96];
    sheet[3 * i] = sub.scan;
    cells[3 * i] = "scan " + sub.name;
    sheet[3 * i + 1] = reg;
    colors[3 * i + 1] = error_colours(reg.V, sub.truth.V);
    std::snprintf(text, sizeof text, "registered %s: %.1f mm", sub.name.c_str(),
                  reg_json[i]["mean_vertex_error_mm"].get<double>());
    cells[3 * i + 1] = text;
    sheet[3 * i + 2] = sub.truth;
    cells[3 * i + 2] = "truth " + sub.name;
    sheet[6 + i] = best;
    colors[6 + i] = error_colours(best.V, sub.truth.V);
    std::snprintf(text, sizeof text, "model's best %s: %.1f mm", sub.name.c_str(),
                  reg_json[i]["model_projection_error_mm"].get<double>());
    cells[6 + i] = text;
  }
  for (int k = 0; k < io.points; ++k) {
    sheet[8 + k] = ip_meshes[k];
    cells[8 + k] = "frame " + std::to_string(k) + (k == 0 ? " (a)" : k + 1 == io.points ? " (b)" : "");
  }
  for (std::size_t k = 0; k < tr_meshes.size() && k < 8; ++k) {
    sheet[16 + k] = tr_meshes[k];
    colors[16 + k] = error_colours(tr_meshes[k].V, tr_truth[k]);
    char text[64];
    std::snprintf(text, sizeof text, "frame %zu: %.1f mm", kTransferStart + k, 1e3 * tr_errors[k]);
    cells[16 + k] = text;
  }
  RenderOptions rend;
  rend.columns = 8;
  rend.width = 1800;
  rend.height = 3 * 400 + 80;
  rend.text_size = 22;
  rend.title = "baresa demo: a latent model of the mannequin, used on new bodies in poses it was not trained on";
  rend.row_labels = {"registration of noisy scans with holes", "interpolation a \u2192 b",
                     "transfer: rest of '" + moved_name + "' onto a"};
  rend.cell_labels = cells;
  rend.colorbar = true;
  rend.colorbar_range = {0.0, 20.0};
  rend.colorbar_label = "error to the truth, mm (registrations, model's best, transfer)";
  write_png((d / "contact_sheet.png").string(), render(sheet, rend, colors));
  timing["pictures"] = since(t);
  timing["total"] = since(t_all);

  json summary = {{"model", {{"vertices", model.num_vertices()}, {"pose_dims", model.pose_dims()},
                             {"shape_dims", model.shape_dims()}, {"training_motions", kTrain},
                             {"held_out_motions", kHeldOut}, {"bases", bases}}},
                  {"transfer_motion", moved_name},
                  {"registration", reg_json},
                  {"interpolation", ip_json},
                  {"transfer", tr_json},
                  {"device", context.device},
                  {"backend", backend_key(context.compute)},
                  {"precision", precision_key(context.compute)},
                  {"seconds", timing},
                  {"contact_sheet", (fs::path(out) / "contact_sheet.png").string()},
                  {"contact_sheet_rows", "row 1: scan a | registration a (colour: error to the truth, 0-20 mm) | "
                                         "truth a | scan b | registration b | truth b | the model's best a, b "
                                         "(least-squares projection of the truth, same colours); row 2: "
                                         "interpolation a -> b; row 3: motion transfer onto a (colour: error "
                                         "to the true motion re-shaped)"}};
  write_file_atomically((d / "summary.json").string(), summary.dump(2) + "\n");
  folder.commit();
  if (common.json) {
    std::cout << summary.dump(2) << "\n";
    return 0;
  }
  std::printf("\nretrieval (noisy holed scans of held-out identities in held-out poses):\n");
  std::printf("  %-4s %-9s %-14s %-14s %-14s %-12s %-10s\n", "scan", "vertices", "vertex err mm", "template mm",
              "model best mm", "Chamfer mm", "sqrt(D)");
  for (const auto& r : reg_json)
    std::printf("  %-4s %-9lld %-14.2f %-14.2f %-14.2f %-12.2f %-10.4g\n", r["scan"].get<std::string>().c_str(),
                r["scan_vertices"].get<long long>(), r["mean_vertex_error_mm"].get<double>(),
                r["template_vertex_error_mm"].get<double>(), r["model_projection_error_mm"].get<double>(),
                r["chamfer_mm"].get<double>(), r["sqrt_varifold"].get<double>());
  std::printf("interpolation: E = %.4g (linear model's straight line: %.4g), end errors %.2f / %.2f mm\n",
              ip.energy, lp.energy, ip_json["start_error_mm"].get<double>(), ip_json["end_error_mm"].get<double>());
  std::printf("transfer: %zu frames, mean vertex error to the true re-shaped motion %.2f mm (model's best %.2f mm)\n",
              moved.size(), tr_json["mean_vertex_error_mm"].get<double>(),
              tr_json["model_projection_error_mm"].get<double>());
  std::printf("total %.1f s; outputs in %s (contact_sheet.png, summary.json)\n", timing["total"].get<double>(),
              out.c_str());
  return 0;
}

const CommandRegistration reg(
    {"demo", "BaRe-ESA on built-in data: model, scan retrieval, interpolation, transfer",
     "usage: baresa demo [--out DIR] [--resolution V] [--schedule NAME|FILE] [--direct-bases]\n"
     "                   [--overwrite] [--json]\n\n"
     "Builds the mannequin (V vertices, default 1500), trains a small latent model on its train\n"
     "motions (--direct-bases: Euclidean SVD and the mannequin's shape modes instead, faster),\n"
     "simulates noisy holed scans (2.5 cm re-meshing, 2 mm noise, 3 holes) of two fresh identities in\n"
     "poses of the test motions, retrieves their codes, interpolates between them, transfers a test\n"
     "motion onto the first body, and writes DIR (default\n"
     "build/demo): model/, scan_*.ply, truth_*.obj, register_*/, interpolation/, transfer/,\n"
     "contact_sheet.png and summary.json (vertex errors to the ground truth, Chamfer, varifold).\n"
     "A non-empty DIR is refused unless --overwrite; a failed run leaves nothing.\n",
     run_demo});

}  // namespace
}  // namespace baresa::cli
