#include <baresa/eval/demo.hpp>

#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/direct_bases.hpp>
#include <baresa/model/train_split_recipe.hpp>
#include <baresa/model/training.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/render/render.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/mannequin.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace baresa::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double mean_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }
void say(const DemoOptions& o, const std::string& s) {
  if (o.progress) progress("demo: " + s);
}

// Scan a is caught at frame 8 of 16 of a held-out motion, whose remaining frames are the
// motion transferred onto it; scan b at frame 12 of another held-out motion.
constexpr int kMotionFrames = 16, kTransferStart = 8, kTransferFrames = 8, kInterpolationPoints = 8;

synth::Motion sampled(const synth::BodyModel& body, const std::string& name) {
  return synth::mannequin_motion(body, name, kMotionFrames / synth::mannequin_motion_duration(name), kMotionFrames);
}

std::string frame_name(int i, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%03d.%s", i, ext);
  return name;
}

// Step 1: the model (trained, or direct bases) on the train motions.
void make_model(const synth::BodySource& source, const DemoOptions& o, DemoResult& r) {
  const synth::BodyModel& body = source.model;
  const std::string size = "mannequin (" + std::to_string(o.resolution) + " vertices): ";
  if (o.direct_bases) {
    say(o, size + "direct bases from the train motions");
    std::vector<synth::Motion> train;
    for (const auto& n : r.train_motions) train.push_back(sampled(body, n));
    DirectBasisOptions bo;
    bo.pose_dims = 20;
    bo.shape_dims = 12;
    r.model = direct_latent_model(body, train, bo);
    r.bases = "direct: Euclidean SVD of frame differences (pose), the mannequin's shape modes (shape)";
    return;
  }
  say(o, size + "training a latent model (train motions of 3 identities at 8 fps; shape from H2 geodesics "
               "to 8 identities)");
  const TrainSplitRecipe recipe{};  // 3 identities at 8 fps, 8 shape identities, 24 + 8 dimensions
  TrainingOptions to = recipe.options();
  to.geodesic.lbfgs.max_iterations = 12;  // the initial velocity settles early (demo budget)
  to.progress = o.progress;
  to.geodesic_compute.device = o.device;
  r.model = train_latent_model(source, recipe.data(), to);
  // The code prior's weight for this small model (24 + 8 directions, the mannequin at 2.8 cm
  // edges, where the template rule gives 0.1), measured on the demo's scan a: μ/ε 0.1 -> 20.7 mm,
  // 0.03 -> 19.2, 0.01 -> 17.3, 0 -> 18.7 (the model's best 13.3 mm); 0.03 keeps a prior.
  r.model.code_prior_weight = 0.03;
  r.bases = "trained (train_latent_model): tangent PCA of frame differences (pose), of H2 geodesic velocities "
            "(shape)";
}

// Step 2: two held-out identities in held-out poses, scanned.
void make_subjects(const synth::BodyModel& body, DemoResult& r) {
  DeterministicRandom rng(2026);
  const std::pair<std::string, int> poses[2] = {
      {r.held_out_motions.at(0), kTransferStart}, {r.held_out_motions.at(2 % r.held_out_motions.size()), 12}};
  for (int i = 0; i < 2; ++i) {
    DemoSubject s;
    s.name = i == 0 ? "a" : "b";
    s.motion = poses[i].first;
    s.frame = poses[i].second;
    s.shape = Eigen::VectorXd(body.num_shapes());
    for (int k = 0; k < s.shape.size(); ++k) s.shape[k] = 0.8 * rng.normal();
    s.truth = synth::pose_body(body, s.shape, sampled(body, s.motion).frames[s.frame]).mesh;
    ScanOptions so;
    so.voxel = 0.025;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 11 + i;
    s.scan = simulate_scan(s.truth, so);
    r.subjects.push_back(std::move(s));
  }
}

// Step 3: retrieval, each error beside the model's best.
void register_subjects(const DemoOptions& o, DemoResult& r) {
  for (const DemoSubject& s : r.subjects) {
    say(o, "register scan " + s.name + " (" + std::to_string(s.scan.V.rows()) +
               " vertices; held-out identity, pose '" + s.motion + "')");
    const auto t = Clock::now();
    r.registration_options.label = "register " + s.name;
    DemoRegistration d;
    d.result = register_scan(r.model, s.scan, r.registration_options, &r.context);
    const Mesh registered = d.result.registered_in_scan_frame();
    d.scan_fit = fit_metrics(registered, s.scan);
    d.truth_fit = fit_metrics(s.truth, s.scan);
    d.error = mean_error(registered.V, s.truth.V);
    d.template_error = mean_error(r.model.template_mesh().V, s.truth.V);
    d.best = r.model.decode(r.model.encode(s.truth.V));
    d.best_error = mean_error(d.best, s.truth.V);
    d.seconds = since(t);
    r.seconds["register_" + s.name] = d.seconds;
    r.registrations.push_back(std::move(d));
  }
}

// Step 4: interpolation between the two scans (free ends with data terms), and the linear
// model's straight line.
void interpolate_scans(const DemoOptions& o, DemoResult& r) {
  say(o, "interpolate scan a -> scan b (" + std::to_string(kInterpolationPoints) + " points)");
  const auto t = Clock::now();
  const RegistrationResult& a = r.registrations[0].result;
  const RegistrationResult& b = r.registrations[1].result;
  InterpolationOptions io;
  io.points = kInterpolationPoints;
  io.iterations = 25;
  io.progress = o.progress;
  io.varifold_compute.device = o.device;
  // Free ends with data terms, placed so that frame 0 lies on scan a as given, the last on b.
  r.interpolation = interpolate(r.model, interpolation_end(a), interpolation_end(b), io, &r.context);
  InterpolationOptions lin = io;
  lin.linear = true;
  InterpolationEnd la, lb;
  la.code = a.code;
  lb.code = b.code;
  r.linear_energy = interpolate(r.model, la, lb, lin, &r.context).energy;
  r.start_error = mean_error(r.interpolation.frames.front(), r.subjects[0].truth.V);
  r.end_error = mean_error(r.interpolation.frames.back(), r.subjects[1].truth.V);
  r.seconds["interpolate"] = since(t);
}

// Step 5: the rest of scan a's motion as the mean body performs it (its meshes encoded by
// least squares) onto a's retrieved code; the truth is a's body in each pose.
void transfer_onto_a(const synth::BodyModel& body, const DemoOptions& o, DemoResult& r) {
  DemoTransfer& tr = r.transfer;
  tr.motion = r.subjects[0].motion;
  tr.first_frame = r.subjects[0].frame;
  say(o, "transfer the rest of the held-out motion '" + tr.motion + "' (" + std::to_string(kTransferFrames) +
             " frames, as the mean body performs it) onto scan a's body");
  const auto t = Clock::now();
  const synth::Motion whole = sampled(body, tr.motion);
  PathCodes motion_codes;
  std::vector<synth::Pose> poses;
  for (int k = 0; k < kTransferFrames; ++k) {
    poses.push_back(whole.frames[tr.first_frame + k]);
    motion_codes.push_back(
        r.model.encode(synth::pose_body(body, Eigen::VectorXd::Zero(body.num_shapes()), poses.back()).mesh.V));
  }
  const RegistrationResult& a = r.registrations[0].result;
  tr.codes = transfer_motion(r.model, motion_codes, a.code);
  for (std::size_t k = 0; k < tr.codes.size(); ++k) {
    // In scan a's frame, where its truth is (the code lives in the model's frame).
    tr.frames.push_back(Mesh{a.scan_to_model.inverse().apply(r.model.decode(tr.codes[k])), r.model.faces()});
    tr.truth.push_back(synth::pose_body(body, r.subjects[0].shape, poses[k]).mesh.V);
    tr.errors.push_back(mean_error(tr.frames.back().V, tr.truth.back()));
    tr.best_errors.push_back(mean_error(r.model.decode(r.model.encode(tr.truth.back())), tr.truth.back()));
  }
  r.seconds["transfer"] = since(t);
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

double DemoTransfer::mean_error() const { return mean_of(errors); }
double DemoTransfer::mean_best_error() const { return mean_of(best_errors); }

void check_demo_options(const DemoOptions& o) {
  if (o.resolution < 800 || o.resolution > 20000) throw UsageError("demo: resolution (mannequin vertices) must be in 800..20000, got " + std::to_string(o.resolution));
}

DemoResult run_demo(const DemoOptions& o) {
  check_demo_options(o);
  DemoResult r;
  const auto t_all = Clock::now();
  auto t = t_all;
  const synth::BodySource source = synth::open_body("mannequin", false, static_cast<int>(o.resolution));
  r.train_motions = source.motion_selection("train");
  r.held_out_motions = source.motion_selection("test");
  make_model(source, o, r);
  r.seconds["model"] = since(t);
  say(o, "model: " + std::to_string(r.model.pose_dims()) + " pose + " + std::to_string(r.model.shape_dims()) +
             " shape dims");
  make_subjects(source.model, r);
  r.registration_options.schedule = o.schedule;
  // The scans are simulated where the training bodies stand (the model's frame), so none is
  // pre-aligned: a rigid alignment onto the template moves a body of other proportions (scan
  // a: 6.8 cm up at σ = 0.2 m, D/<T,T> 0.0995 -> 0.0951) and the code absorbs the shift
  // (scan a at 1,500 vertices: 25.4 mm with it, 20.6 mm without; docs/registration.md).
  r.registration_options.alignment = o.alignment;
  r.registration_options.progress = o.progress;
  r.registration_options.varifold_compute.device = o.device;
  r.registration_options.h2_compute.device = o.device;
  r.context = make_latent_context(r.model, r.registration_options.h2_compute);
  register_subjects(o, r);
  interpolate_scans(o, r);
  transfer_onto_a(source.model, o, r);
  r.seconds["computation"] = since(t_all);
  return r;
}

Image demo_contact_sheet(const DemoResult& r) {
  constexpr int kColumns = 8;
  std::vector<Mesh> sheet(3 * kColumns);
  std::vector<VertexColors> colors(3 * kColumns);
  std::vector<std::string> cells(3 * kColumns);
  auto error_colours = [](const Vertices& v, const Vertices& truth) {
    return colormap(1e3 * (v - truth).rowwise().norm(), 0.0, kDemoColourRangeMm);
  };
  char text[96];
  for (int i = 0; i < 2; ++i) {
    const DemoSubject& sub = r.subjects[i];
    const DemoRegistration& reg = r.registrations[i];
    const Mesh registered = reg.result.registered_in_scan_frame();
    sheet[3 * i] = sub.scan;
    cells[3 * i] = "scan " + sub.name;
    sheet[3 * i + 1] = registered;
    colors[3 * i + 1] = error_colours(registered.V, sub.truth.V);
    std::snprintf(text, sizeof text, "registered %s: %.1f mm", sub.name.c_str(), 1e3 * reg.error);
    cells[3 * i + 1] = text;
    sheet[3 * i + 2] = sub.truth;
    cells[3 * i + 2] = "truth " + sub.name;
    sheet[6 + i] = Mesh{reg.best, r.model.faces()};
    colors[6 + i] = error_colours(reg.best, sub.truth.V);
    std::snprintf(text, sizeof text, "model's best %s: %.1f mm", sub.name.c_str(), 1e3 * reg.best_error);
    cells[6 + i] = text;
  }
  const auto& frames = r.interpolation.frames;
  for (int k = 0; k < static_cast<int>(frames.size()) && k < kColumns; ++k) {
    sheet[kColumns + k] = Mesh{frames[k], r.model.faces()};
    cells[kColumns + k] =
        "point " + std::to_string(k) + (k == 0 ? " (a)" : k + 1 == static_cast<int>(frames.size()) ? " (b)" : "");
  }
  const DemoTransfer& tr = r.transfer;
  for (int k = 0; k < static_cast<int>(tr.frames.size()) && k < kColumns; ++k) {
    sheet[2 * kColumns + k] = tr.frames[k];
    colors[2 * kColumns + k] = error_colours(tr.frames[k].V, tr.truth[k]);
    std::snprintf(text, sizeof text, "frame %d: %.1f | best %.1f", tr.first_frame + k, 1e3 * tr.errors[k],
                  1e3 * tr.best_errors[k]);
    cells[2 * kColumns + k] = text;
  }
  RenderOptions rend;
  rend.columns = kColumns;
  rend.width = 1800;
  rend.height = 3 * 400 + 80;
  rend.text_size = 22;
  rend.title = "baresa demo: a latent model of the mannequin, used on new bodies in poses it was not trained on";
  rend.row_labels = {"registration of noisy scans with holes", "interpolation a \u2192 b",
                     "transfer: rest of '" + tr.motion + "' onto a"};
  rend.cell_labels = cells;
  rend.colorbar = true;
  rend.colorbar_range = {0.0, kDemoColourRangeMm};
  char bar[128];
  std::snprintf(bar, sizeof bar, "error to the truth, mm (clipped at %g; registrations, model's best, transfer)",
                kDemoColourRangeMm);
  rend.colorbar_label = bar;
  return render(sheet, rend, colors);
}

json demo_summary_json(const DemoResult& r, const std::string& shown_dir) {
  json regs = json::array();
  for (std::size_t i = 0; i < r.registrations.size(); ++i) {
    const DemoRegistration& d = r.registrations[i];
    regs.push_back({{"scan", r.subjects[i].name},
                    {"motion", r.subjects[i].motion},
                    {"frame", r.subjects[i].frame},
                    {"scan_vertices", r.subjects[i].scan.V.rows()},
                    {"mean_vertex_error_mm", 1e3 * d.error},
                    {"template_vertex_error_mm", 1e3 * d.template_error},
                    {"model_projection_error_mm", 1e3 * d.best_error},
                    {"chamfer_mm", 1e3 * d.scan_fit.chamfer},
                    {"sqrt_varifold", d.scan_fit.sqrt_varifold},
                    {"truth_chamfer_mm", 1e3 * d.truth_fit.chamfer},
                    {"truth_sqrt_varifold", d.truth_fit.sqrt_varifold},
                    {"start", d.result.start_label},
                    {"seconds", d.seconds}});
  }
  const InterpolationResult& ip = r.interpolation;
  const json interpolation = {{"points", ip.frames.size()},        {"energy", ip.energy},
                              {"linear_energy", r.linear_energy},  {"start_error_mm", 1e3 * r.start_error},
                              {"end_error_mm", 1e3 * r.end_error}, {"iterations", ip.iterations},
                              {"seconds", ip.seconds}};
  const json transfer = {{"motion", r.transfer.motion},
                         {"first_frame", r.transfer.first_frame},
                         {"frames", r.transfer.frames.size()},
                         {"mean_vertex_error_mm", 1e3 * r.transfer.mean_error()},
                         {"model_projection_error_mm", 1e3 * r.transfer.mean_best_error()}};
  const json model = {{"vertices", r.model.num_vertices()}, {"pose_dims", r.model.pose_dims()},
                      {"shape_dims", r.model.shape_dims()}, {"training_motions", r.train_motions},
                      {"held_out_motions", r.held_out_motions}, {"bases", r.bases}};
  return {
      {"model", model},
      {"transfer_motion", r.transfer.motion},
      {"registration", regs},
      {"interpolation", interpolation},
      {"transfer", transfer},
      {"device", r.context.device},
      {"backend", backend_key(r.context.compute)},
      {"precision", precision_key(r.context.compute)},
      {"seconds", r.seconds},
      {"contact_sheet", (fs::path(shown_dir) / "contact_sheet.png").string()},
      {"contact_sheet_rows",
       "row 1: scan a | registration a (colour: error to the truth, 0-20 mm, clipped) | truth a | scan b | "
       "registration b | truth b | the model's best a, b (least-squares projection of the truth, same colours); "
       "row 2: interpolation a -> b; row 3: motion transfer onto a (colour: error to the true motion re-shaped)"}};
}

void write_demo(const std::string& dir, const std::string& shown_dir, DemoResult& r) {
  const fs::path d(dir);
  const auto t = Clock::now();
  r.model.save((d / "model").string());
  for (const DemoSubject& s : r.subjects) {
    write_mesh((d / ("scan_" + s.name + ".ply")).string(), s.scan);
    write_mesh((d / ("truth_" + s.name + ".obj")).string(), s.truth);
  }
  fs::create_directories(d / "interpolation");
  for (std::size_t k = 0; k < r.interpolation.frames.size(); ++k)
    write_mesh((d / "interpolation" / frame_name(static_cast<int>(k), "obj")).string(),
               Mesh{r.interpolation.frames[k], r.model.faces()});
  write_codes((d / "interpolation" / "codes.npy").string(), r.interpolation.codes);
  fs::create_directories(d / "transfer");
  for (std::size_t k = 0; k < r.transfer.frames.size(); ++k)
    write_mesh((d / "transfer" / frame_name(static_cast<int>(k), "obj")).string(), r.transfer.frames[k]);
  write_codes((d / "transfer" / "codes.npy").string(), r.transfer.codes);
  write_png((d / "contact_sheet.png").string(), demo_contact_sheet(r));
  r.seconds["files and pictures"] = since(t);
  r.seconds["total"] = r.seconds["computation"] + r.seconds["files and pictures"];
  write_file_atomically((d / "summary.json").string(), demo_summary_json(r, shown_dir).dump(2) + "\n");
}

}  // namespace baresa::eval
