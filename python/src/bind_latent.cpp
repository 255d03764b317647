// The latent problems of a LatentModel (docs/theory.md §5): register (latent code retrieval of a
// scan) and of a sequence of scans, interpolate, transfer, extrapolate, and training a model from registered sequences.
// Results are NumPy arrays and dicts: the dicts are the library's reports
// (model/latent_reports.hpp), the same keys and values as the CLI's result files, plus arrays.
#include <baresa/core/error.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/registration_folder.hpp>
#include <baresa/model/sequence_folder.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/transfer.hpp>
#include <cstring>
#include <nlohmann/json.hpp>

#include "arrays.hpp"
#include "json_value.hpp"

namespace baresa::python {
namespace {

Schedule latent_schedule(const py::handle& schedule) {
  if (schedule.is_none()) return Schedule{};  // the model's own (registration.hpp)
  if (py::isinstance<py::str>(schedule)) return load_latent_schedule(schedule.cast<std::string>());
  if (py::isinstance<py::dict>(schedule))
    return parse_schedule(py::module_::import("json").attr("dumps")(schedule).cast<std::string>(), "schedule");
  throw InputError("schedule: expected a built-in name, a JSON file path or a dict");
}

// backend: "opencl" (the device; the fp64 decision of cl/compute_choice.hpp) or "reference"
// (C++ double), as the CLI's --backend.
void set_backend(const std::string& backend, ComputeOptions& varifold, ComputeOptions& h2,
                 const py::handle& device) {
  varifold.device = h2.device = device_spec(device);
  varifold.backend = h2.backend = backend_from_string(backend, "backend");
}

Eigen::VectorXd code_arg(const LatentModel& model, const py::handle& h, const std::string& name) {
  Eigen::VectorXd c = to_vector(h, name);
  if (c.size() != model.code_size())
    throw InputError(name + ": expected a code of " + std::to_string(model.code_size()) + " entries, got " +
                     std::to_string(c.size()));
  if (!c.allFinite()) throw InputError(name + ": non-finite code entry");
  return c;
}

PathCodes codes_arg(const LatentModel& model, const py::handle& h, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 2 || a.shape(1) != model.code_size() || a.shape(0) < 1)
    throw InputError(name + ": expected codes of shape (K, " + std::to_string(model.code_size()) + ")");
  PathCodes out;
  for (py::ssize_t k = 0; k < a.shape(0); ++k) out.push_back(Eigen::Map<const Eigen::VectorXd>(a.data(k, 0), a.shape(1)));
  return out;
}

py::array_t<double> codes_to_numpy(const PathCodes& codes) {
  const py::ssize_t K = codes.size(), k = codes.empty() ? 0 : codes[0].size();
  py::array_t<double> a({K, k});
  for (py::ssize_t i = 0; i < K; ++i) std::memcpy(a.mutable_data(i), codes[i].data(), sizeof(double) * k);
  return a;
}

// The options of register and register_batch (as the CLI's retrieval options).
RegistrationOptions registration_options(const py::handle& schedule, int points, const std::string& align,
                                         const std::string& view, bool truncate, bool refine,
                                         const std::string& backend, const py::handle& device, bool quiet) {
  RegistrationOptions ro;
  ro.view = scan_view_mode_from_string(view);
  ro.refine = refine;
  ro.schedule = latent_schedule(schedule);
  ro.points = points;
  ro.alignment = pre_alignment_from_string(align);
  ro.truncate = truncate;
  ro.progress = !quiet;
  ro.alignment_options.progress = !quiet;
  set_backend(backend, ro.varifold_compute, ro.h2_compute, device);
  check_registration_options(ro);  // the library's ranges, as the CLI's
  return ro;
}

py::tuple register_scan_py(const LatentModel& model, const py::handle& VT, const py::handle& FT,
                           const py::handle& schedule, int points, const std::string& align,
                           const std::string& view, bool truncate, bool refine, const std::string& backend,
                           const py::handle& device, bool quiet) {
  RegistrationOptions ro = registration_options(schedule, points, align, view, truncate, refine, backend, device, quiet);
  const Mesh scan = to_mesh(VT, FT, "scan");
  if (scan.F.rows() == 0) throw InputError("scan: no faces (a scan needs faces)");
  check_scan_units(scan, model, ro.alignment, "scan");
  RegistrationResult r;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, ro.h2_compute);
    r = register_scan(model, scan, ro, &context);
    report = registration_report_json(model, r, ro, context, scan);
  }
  py::dict info = to_dict(report);
  info["codes"] = codes_to_numpy(r.path);
  info["vertices"] = path_to_numpy(r.vertices);
  info["registered"] = to_numpy(r.registered_in_scan_frame().V);
  if (r.refinement) info["refined"] = to_numpy(r.refined_in_scan_frame().V);
  Eigen::VectorXd code = r.code;
  return py::make_tuple(to_numpy(std::move(code)), info);
}

// As `baresa register-sequence` without its folders (model/sequence_registration.hpp).
SequenceOptions sequence_options(double fps, double temporal_weight, int window, bool free_shape,
                                 double search_ratio, bool refine, const py::handle& schedule,
                                 const std::string& align, const std::string& backend, const py::handle& device,
                                 bool quiet) {
  SequenceOptions so;
  so.refine = refine;
  so.registration.schedule = latent_schedule(schedule);
  so.fps = fps;
  so.temporal_weight = temporal_weight;
  so.window = window;
  so.free_shape = free_shape;
  so.search_ratio = search_ratio;
  so.progress = !quiet;
  so.registration.alignment = pre_alignment_from_string(align);
  so.registration.progress = !quiet;
  so.registration.alignment_options.progress = !quiet;
  set_backend(backend, so.registration.varifold_compute, so.registration.h2_compute, device);
  check_sequence_options(so);  // the library's ranges, as the CLI's, before any scan is read
  return so;
}

py::tuple register_sequence_py(const LatentModel& model, const py::sequence& scans, double fps,
                               double temporal_weight, int window, bool free_shape, double search_ratio, bool refine,
                               const py::handle& schedule, const std::string& align, const std::string& backend,
                               const py::handle& device, bool quiet) {
  const SequenceOptions so = sequence_options(fps, temporal_weight, window, free_shape, search_ratio, refine, schedule,
                                              align, backend, device, quiet);
  // Every scan converted (and checked) while the GIL is held; None is a missing frame.
  std::vector<SequenceFrame> frames;
  for (py::ssize_t k = 0; k < static_cast<py::ssize_t>(scans.size()); ++k) {
    SequenceFrame f;
    f.name = "frame " + std::to_string(k);
    const py::handle item = scans[k];
    if (item.is_none()) {
      f.problem = "frame " + std::to_string(k) + ": missing (None)";
    } else {
      const py::tuple t = py::reinterpret_borrow<py::object>(item).cast<py::tuple>();
      if (t.size() != 2) throw InputError("scans[" + std::to_string(k) + "]: expected (V, F) or None");
      Mesh scan = to_mesh(t[0], t[1], "scans[" + std::to_string(k) + "]");
      if (scan.F.rows() == 0) throw InputError("scans[" + std::to_string(k) + "]: no faces (a scan needs faces)");
      check_scan_units(scan, model, so.registration.alignment, "scans[" + std::to_string(k) + "]");
      f.scan = std::move(scan);
    }
    frames.push_back(std::move(f));
  }
  SequenceResult r;
  std::vector<nlohmann::json> reports;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, so.registration.h2_compute);
    r = register_sequence(
        model, static_cast<int>(frames.size()), [&](int k) { return frames[k]; }, so, &context);
    for (const auto& f : r.frames) {
      reports.push_back(f.status == "registered"
                            ? registration_report_json(model, f.registration, so.registration, context, f.scan)
                            : bridged_frame_report_json(model, f));
    }
  }
  py::list infos;
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    py::dict info = to_dict(reports[i]);
    info["sequence"] = to_dict(sequence_frame_json(r.frames[i]));
    info["registered"] = to_numpy(r.frames[i].registration.registered_in_scan_frame().V);
    if (r.frames[i].registration.refinement) info["refined"] = to_numpy(r.frames[i].registration.refined_in_scan_frame().V);
    infos.append(info);
  }
  py::array_t<double> codes({static_cast<py::ssize_t>(r.codes.rows()), static_cast<py::ssize_t>(r.codes.cols())});
  for (Eigen::Index i = 0; i < r.codes.rows(); ++i)
    for (Eigen::Index j = 0; j < r.codes.cols(); ++j) codes.mutable_at(i, j) = r.codes(i, j);
  return py::make_tuple(codes, infos);
}

// As `baresa register-sequence MODEL SEQUENCE --out OUT`: the same folder (model/sequence_folder.hpp).
py::dict register_sequence_folder_py(const LatentModel& model, const std::string& sequence, const std::string& out,
                                     double fps, double temporal_weight, int window, bool free_shape,
                                     double search_ratio, bool refine, bool png, int sheet_every,
                                     const std::string& model_path, const py::handle& schedule,
                                     const std::string& align, const std::string& backend, const py::handle& device,
                                     bool quiet) {
  const SequenceOptions so = sequence_options(fps, temporal_weight, window, free_shape, search_ratio, refine, schedule,
                                              align, backend, device, quiet);
  SequenceFolderOptions fo;
  fo.model_path = model_path;
  fo.png = png;
  fo.sheet_every = sheet_every;
  sequence_frame_files(sequence);  // refused before any work
  SequenceFolderOutcome o;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, so.registration.h2_compute);
    o = register_sequence_folder(model, context, sequence, out, so, fo);
  }
  py::dict d;
  d["sequence"] = sequence;
  d["out"] = out;
  d["frames"] = o.frames;
  d["resumed"] = o.resumed;
  d["registered"] = o.registered;
  d["bridged"] = o.bridged;
  d["seconds"] = o.seconds;
  return d;
}

// As `baresa interpolate`: a scan end is a raw scan (V, F) in its own frame, registered as the
// CLI registers it (its code retrieved, the scan as fitted the end's data term, its alignment
// placing the frames back on it); a code end is fixed.
py::tuple interpolate_py(const LatentModel& model, const py::handle& a, const py::handle& b,
                         const py::handle& scan_a, const py::handle& scan_b, int points, bool linear,
                         double sigma, double lambda, int max_iterations, bool truncate, const std::string& align,
                         int retrieval_points, const py::handle& schedule, const std::string& backend,
                         const py::handle& device, bool quiet) {
  InterpolationOptions io;
  io.points = points, io.linear = linear, io.sigma = sigma, io.lambda = lambda;
  io.iterations = max_iterations, io.truncate = truncate, io.progress = !quiet;
  check_interpolation_options(io);  // the library's ranges, before the ends are registered
  set_backend(backend, io.varifold_compute, io.h2_compute, device);
  // The CLI's retrieval options (latent_options.cpp): its defaults, with align and points.
  RegistrationOptions ro;
  ro.schedule = latent_schedule(schedule);
  ro.points = retrieval_points;
  ro.alignment = pre_alignment_from_string(align);
  ro.truncate = truncate;
  ro.progress = !quiet;
  ro.alignment_options.progress = !quiet;
  ro.varifold_compute = io.varifold_compute;
  ro.h2_compute = io.h2_compute;
  struct End {
    const char* name;
    std::optional<Mesh> scan;  // raw, its own frame
    InterpolationEnd end;
    double seconds = 0.0;
  };
  End ends[2] = {{"a", {}, {}}, {"b", {}, {}}};
  const py::handle codes[2] = {a, b}, scans[2] = {scan_a, scan_b};
  for (int i = 0; i < 2; ++i) {
    const std::string name = ends[i].name, scan_name = "scan_" + name;
    if (!scans[i].is_none()) {
      if (!codes[i].is_none())
        throw InputError(name + " and " + scan_name + ": give one (" + scan_name +
                         " is registered as `baresa interpolate` registers a scan; its code is retrieved)");
      const py::tuple t = py::reinterpret_borrow<py::object>(scans[i]).cast<py::tuple>();
      if (t.size() != 2) throw InputError(scan_name + ": expected a (V, F) pair");
      Mesh scan = to_mesh(t[0], t[1], scan_name);
      if (scan.F.rows() == 0) throw InputError(scan_name + ": no faces (a scan needs faces)");
      check_scan_units(scan, model, ro.alignment, scan_name);
      ends[i].scan = std::move(scan);
    } else {
      if (codes[i].is_none()) throw InputError(name + ": expected a code (or " + scan_name + ")");
      ends[i].end.code = code_arg(model, codes[i], name);
    }
  }
  InterpolationResult r;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, io.h2_compute);
    for (int i = 0; i < 2; ++i) {
      if (!ends[i].scan) continue;
      ro.label = i == 0 ? "register A" : "register B";
      const RegistrationResult reg = register_scan(model, *ends[i].scan, ro, &context);
      ends[i].end = interpolation_end(reg);
      if (io.linear) ends[i].end.scan.reset();
      ends[i].seconds = reg.seconds;
    }
    r = interpolate(model, ends[0].end, ends[1].end, io, &context);
    report = interpolation_report_json(model, r, io, context);
  }
  py::dict info = to_dict(report);
  info["codes"] = codes_to_numpy(r.codes);
  info["model_frames"] = path_to_numpy(r.model_frames);
  // The CLI's "model" (where the model came from: None for an object in memory) and "ends"
  // (each end's input, kind in the CLI's words, and a scan end's retrieval).
  info["model"] = py::none();
  py::list ends_list;
  for (const auto& e : ends) {
    py::dict d;
    d["input"] = std::string(e.scan ? "scan_" : "") + e.name;
    if (e.scan) {
      LatentInput scan_input;
      scan_input.kind = LatentInputKind::Scan;
      d["kind"] = input_kind_label(scan_input, true);
      d["retrieval_seconds"] = e.seconds;
      Eigen::VectorXd c = e.end.code;
      d["retrieved_code"] = to_numpy(std::move(c));
    } else {
      d["kind"] = input_kind_label(LatentInput{}, true);
    }
    ends_list.append(d);
  }
  info["ends"] = ends_list;
  return py::make_tuple(path_to_numpy(r.frames), info);
}

py::tuple train_py(const py::handle& V, const py::handle& F, const py::list& sequences,
                   const py::handle& identities, int pose_dims, int shape_dims, int frame_pairs,
                   std::uint64_t seed, const py::handle& params, const std::string& backend,
                   const py::handle& device, bool quiet) {
  const Mesh tmpl = to_mesh(V, F, "template");
  std::vector<std::vector<Vertices>> seqs;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const std::string name = "sequences[" + std::to_string(i) + "]";
    seqs.push_back(to_path(sequences[i], name));
    for (const auto& q : seqs.back())
      if (q.rows() != tmpl.V.rows())
        throw InputError(name + ": frames must have the template's " + std::to_string(tmpl.V.rows()) + " vertices");
  }
  std::vector<Vertices> ids;
  if (!identities.is_none()) {
    ids = to_path(identities, "identities");
    for (const auto& q : ids)
      if (q.rows() != tmpl.V.rows())
        throw InputError("identities: expected (M, " + std::to_string(tmpl.V.rows()) + ", 3)");
  }
  TrainingOptions to;
  to.pose_dims = pose_dims, to.shape_dims = shape_dims, to.max_samples = frame_pairs, to.seed = seed;
  to.metric = to_h2_parameters(params);
  to.choose_metric = params.is_none();  // as `baresa train` without --params
  to.progress = !quiet;
  ComputeOptions unused;
  set_backend(backend, unused, to.geodesic_compute, device);
  TrainingReport rep;
  LatentModel model;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    model = train_latent_model(tmpl, seqs, ids, to, &rep);
  }
  py::dict report = to_dict(training_report_json(model, rep, to));
  report["total_seconds"] = rep.total_seconds;
  report["geodesic_energies"] = rep.geodesic_energies;
  report["straight_energies"] = rep.straight_energies;
  return py::make_tuple(model, report);
}

py::tuple extrapolate_py(const LatentModel& model, const py::handle& a0, const py::handle& a1, int K,
                         bool velocity, double tolerance, int max_iterations, const std::string& jacobian,
                         const std::string& backend, const py::handle& device, bool quiet) {
  const Eigen::VectorXd x0 = code_arg(model, a0, "alpha0");
  const Eigen::VectorXd x1 = code_arg(model, a1, velocity ? "velocity" : "alpha1");
  ShootingOptions so;
  so.tolerance = tolerance;
  so.max_iterations = max_iterations;
  so.progress = !quiet;
  so.substeps_option = "";             // automatic sub-steps only here
  so.tolerance_option = "tolerance";  // the keyword this call takes
  if (jacobian == "dense") so.jacobian = ShootingJacobian::Dense;
  else if (jacobian == "matrix-free") so.jacobian = ShootingJacobian::MatrixFree;
  else if (jacobian != "auto") throw InputError("jacobian: expected 'auto', 'dense' or 'matrix-free'");
  check_shooting_options(so, K);  // the library's ranges, as the CLI's
  const bool reference = backend_from_string(backend, "backend") == Backend::Reference;  // before any work
  ShootingResult r;
  std::vector<Vertices> frames;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    // As `baresa extrapolate`: fp64 on the device, else the C++ double reference.
    const ComputeOptions compute = reference ? ComputeOptions{Backend::Reference, Precision::Float64, ""}
                                             : shooting_compute(device_spec(device));
    const auto metric = latent_metric(model, compute);
    r = velocity ? shoot_velocity(model, x0, x1, K, so, metric) : shoot(model, x0, x1, K, so, metric);
    // Codes are in the model's frame: identity placements (frame "model"), as the CLI reports codes.
    PlacedFrames placed = placed_shot_frames(model, r.codes, SimilarityTransform{}, SimilarityTransform{});
    frames = std::move(placed.frames);
    report = shooting_report_json(model, K, &r, so, metric.get(), compute, &placed.placements);
  }
  py::dict info = to_dict(report);
  info["seconds"] = r.seconds;
  info["codes"] = codes_to_numpy(r.codes);
  return py::make_tuple(path_to_numpy(frames), info);
}

// fit: a path (as `baresa generate --fit`) or a (k, n+m) array of codes.
py::tuple generate_py(const LatentModel& model, const py::handle& fit, int count, std::uint64_t seed, int steps,
                      int pose_components, int shape_components, const std::string& backend,
                      const py::handle& device, bool quiet) {
  GenerationCodes vel;
  if (py::isinstance<py::str>(fit)) {
    vel = read_generation_codes(fit.cast<std::string>(), model);
  } else {
    vel.codes = codes_arg(model, fit, "fit");
    vel.from_codes = static_cast<int>(vel.codes.size());
  }
  const bool reference = backend_from_string(backend, "backend") == Backend::Reference;  // before any work
  GenerationOptions go;
  go.count = count, go.seed = seed, go.steps = steps;
  go.pose_components = pose_components, go.shape_components = shape_components;
  go.progress = !quiet;
  go.steps_option = "steps=";
  go.seed_option = "seed=";
  check_generation_options(go);  // the library's ranges, as the CLI's
  GenerationResult r;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    go.compute = reference ? ComputeOptions{Backend::Reference, Precision::Float64, ""}
                           : shooting_compute(device_spec(device));
    r = generate_bodies(model, vel.codes, go);  // a body too far to shoot: InputError
    report = generation_report_json(model, r, vel, go);
  }
  py::dict info = to_dict(report);
  std::vector<Eigen::VectorXd> codes, velocities;
  for (const auto& b : r.bodies) {
    codes.push_back(b.code);
    velocities.push_back(b.velocity);
  }
  info["velocities"] = codes_to_numpy(velocities);
  return py::make_tuple(codes_to_numpy(codes), info);
}

// As `baresa register SCAN... --out DIR` in batch layout (model/registration_folder.hpp): one
// registration folder per scan, summary.csv/summary.json, resumable; returns the summary.
py::dict register_batch_py(const LatentModel& model, const std::vector<std::string>& scans, const std::string& out,
                           const py::handle& schedule, int points, const std::string& align,
                           const std::string& view, bool truncate, bool refine, bool png, const std::string& shard,
                           const std::string& backend, const py::handle& device, bool quiet) {
  RegistrationOptions ro = registration_options(schedule, points, align, view, truncate, refine, backend, device, quiet);
  const std::vector<batch::Item> items = collect_scans(scans);
  if (items.empty()) throw InputError((scans.empty() ? std::string("scans") : scans[0]) + ": no .obj or .ply scans found");
  const batch::Shard part = batch::parse_shard(shard, "shard");
  BatchRun run;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    run = register_batch(model, items, part, out, ro, "", png);
  }
  using namespace pybind11::literals;
  return py::dict("done"_a = run.done, "skipped"_a = run.skipped, "failed"_a = run.failed, "device"_a = run.device,
                  "seconds"_a = run.seconds, "summary"_a = to_dict(run.summary));
}

}  // namespace

void bind_latent(py::module_& m) {
  py::class_<LatentModel> cls = py::reinterpret_borrow<py::class_<LatentModel>>(m.attr("LatentModel"));
  cls.def("register", &register_scan_py, py::arg("VT"), py::arg("FT"), py::arg("schedule") = py::none(),
          py::arg("points") = 5, py::arg("align") = "rigid", py::arg("view") = "auto", py::arg("truncate") = true,
          py::arg("refine") = true, py::arg("backend") = "opencl", py::arg("device") = py::none(),
          py::arg("quiet") = false,
          "Latent code retrieval of a scan (VT, FT) of any connectivity, as `baresa register`:\n"
          "rigid pre-alignment (align: 'rigid', 'similarity' or 'none'), a latent path from the\n"
          "template through the stages of a schedule (None: the model's own, calibrated by training; a name,\n"
          "a JSON file or a dict) started from the best bodies and headings of a global search, then\n"
          "re-alignment and the last stage again; view: 'whole', 'single' (one camera's scan: compared\n"
          "with the faces of the body that camera sees, no refinement) or 'auto' (as `register --view`);\n"
          "refine=True: a vertex-space match from the latent body\n"
          "(info['refined'], info['refinement']; the code stays the latent fit).\n"
          "The scan must be in metres like the model (a scan ~1000x larger raises ValueError:\n"
          "millimetres?) unless align='similarity'.\n"
          "Returns (code, info): info has result.json's keys and values (all but scan, model and\n"
          "files: docs/commands.md) and the arrays codes (N, k), vertices (N, V, 3) in the model's\n"
          "frame, registered (V, 3) and refined (V, 3, with refine) in the scan's frame.");
  cls.def("register_batch", &register_batch_py, py::arg("scans"), py::arg("out"), py::arg("schedule") = py::none(),
          py::arg("points") = 5, py::arg("align") = "rigid", py::arg("view") = "auto", py::arg("truncate") = true,
          py::arg("refine") = true, py::arg("png") = true, py::arg("shard") = "0/1", py::arg("backend") = "opencl",
          py::arg("device") = py::none(), py::arg("quiet") = false,
          "Registers scan files (or every .obj/.ply of folders but *_registration.*) into the batch\n"
          "folder out, as `baresa register SCAN... --out DIR`: out/<scan name>/ per scan (the\n"
          "registration folder: registered.obj, code.npy, path_NN.obj, refined.obj, compare.png\n"
          "with png, result.json), out/summary.csv and summary.json; a rerun resumes (finished scans\n"
          "are skipped, failed ones retried); shard 'I/N' takes scans i with i % N == I.\n"
          "Returns {done, skipped, failed, device, seconds, summary} (summary: summary.json).");
  cls.def("register_sequence", &register_sequence_py, py::arg("scans"), py::arg("fps") = 15.0,
          py::arg("temporal_weight") = SequenceOptions{}.temporal_weight, py::arg("window") = SequenceOptions{}.window,
          py::arg("free_shape") = false, py::arg("search_ratio") = SequenceOptions{}.search_ratio,
          py::arg("refine") = false, py::arg("schedule") = py::none(), py::arg("align") = "rigid",
          py::arg("backend") = "opencl", py::arg("device") = py::none(), py::arg("quiet") = false,
          "A sequence of scans as one latent path, as `baresa register-sequence`: scans is a list of\n"
          "(V, F) pairs in metres, None for a missing frame (bridged: its code interpolated by the\n"
          "path energy). Returns (codes (T, k), infos): one dict per frame with the keys of\n"
          "register's result.json (a bridged frame: status, reason, code, alignment), 'sequence'\n"
          "(data, energy_to_previous, seconds, searched, status, ...), registered (V, 3) and\n"
          "refined (V, 3, with refine) in the scan's frame.");
  cls.def("register_sequence_folder", &register_sequence_folder_py, py::arg("sequence"), py::arg("out"),
          py::arg("fps") = 15.0, py::arg("temporal_weight") = SequenceOptions{}.temporal_weight,
          py::arg("window") = SequenceOptions{}.window, py::arg("free_shape") = false,
          py::arg("search_ratio") = SequenceOptions{}.search_ratio, py::arg("refine") = true, py::arg("png") = true,
          py::arg("sheet_every") = 4, py::arg("model_path") = "", py::arg("schedule") = py::none(),
          py::arg("align") = "rigid", py::arg("backend") = "opencl", py::arg("device") = py::none(),
          py::arg("quiet") = false,
          "The folder `baresa register-sequence MODEL SEQUENCE --out OUT` writes, from Python: sequence\n"
          "a folder of scans or a list file, out the folder (resumed after its finished frames).\n"
          "Returns {sequence, out, frames, resumed, registered, bridged, seconds}.");
  cls.def("interpolate", &interpolate_py, py::arg("a") = py::none(), py::arg("b") = py::none(),
          py::arg("scan_a") = py::none(), py::arg("scan_b") = py::none(), py::arg("points") = 10,
          py::arg("linear") = false, py::arg("sigma") = InterpolationOptions{}.sigma,
          py::arg("lambda_") = InterpolationOptions{}.lambda,
          py::arg("max_iterations") = InterpolationOptions{}.iterations, py::arg("truncate") = true,
          py::arg("align") = "rigid", py::arg("retrieval_points") = 5, py::arg("schedule") = py::none(),
          py::arg("backend") = "opencl",
          py::arg("device") = py::none(), py::arg("quiet") = false,
          "Latent geodesic between two ends, as `baresa interpolate`: an end is a code (a, b: fixed)\n"
          "or a raw scan (scan_a, scan_b = (V, F) in the scan's own frame, metres, as the CLI takes a\n"
          "scan file; give a or scan_a, not both): the scan is registered as the CLI does (align,\n"
          "retrieval_points, schedule), and the end is free with a data term. sigma and lambda_ 0: the model's\n"
          "calibrated data term. linear=True: the straight line between the codes. Returns\n"
          "(frames (K, V, 3), info): frames as the CLI writes them, in the scans' frame (frame 0 on\n"
          "scan_a, the frames between moved by the screw motion between the two alignments; code\n"
          "ends are in the model's frame); info has interpolate's result.json keys (all but seconds\n"
          "and files; model is None; ends[] names each end 'a', 'b', 'scan_a' or 'scan_b' with its\n"
          "kind: points, linear, sigma, lambda, energy, frame, placements, data_start, data_end, ...),\n"
          "codes (K, k) and model_frames (K, V, 3), the frames in the model's frame.");
  cls.def(
      "transfer",
      [](const LatentModel& model, const py::handle& motion, const py::handle& target) {
        return codes_to_numpy(transfer_motion(model, codes_arg(model, motion, "motion"), code_arg(model, target, "target")));
      },
      py::arg("motion"), py::arg("target"),
      "Motion transfer by code displacements: frame t of motion (T, k) becomes\n"
      "target + (motion[t] - motion[0]), the motion's latent displacements from its first frame\n"
      "added to the target's code; returns the codes (T, k) (decode them with decode()).");
  cls.def("extrapolate", &extrapolate_py, py::arg("alpha0"), py::arg("alpha1"), py::arg("K"),
          py::arg("velocity") = false, py::arg("tolerance") = ShootingOptions{}.tolerance,
          py::arg("max_iterations") = ShootingOptions{}.max_iterations, py::arg("jacobian") = "auto",
          py::arg("backend") = "opencl", py::arg("device") = py::none(), py::arg("quiet") = false,
          "Discrete geodesic shooting in code space: alpha_0 .. alpha_K from alpha0 and alpha1 (with\n"
          "velocity=True, alpha1 is an initial velocity v: alpha_1 = alpha0 + v / K), each step a\n"
          "Newton solve of the discrete geodesic equation (match/shooting.hpp), fp64 on the device\n"
          "or the C++ double reference (as `baresa extrapolate`). Returns (frames (K+1, V, 3),\n"
          "info): info has extrapolate's result.json keys (method, steps = K, frames, jacobian,\n"
          "tolerance, max_iterations, device, backend, precision, shooting [...], seconds_per_step,\n"
          "...), seconds and codes (K+1, k). A step that does not converge raises RuntimeError\n"
          "naming the step.");
  cls.def("generate", &generate_py, py::arg("fit"), py::arg("count") = GenerationOptions{}.count,
          py::arg("seed") = 1, py::arg("steps") = GenerationOptions{}.steps,
          py::arg("pose_components") = GenerationOptions{}.pose_components,
          py::arg("shape_components") = GenerationOptions{}.shape_components, py::arg("backend") = "opencl",
          py::arg("device") = py::none(), py::arg("quiet") = false,
          "Random bodies, as `baresa generate`: Gaussian mixtures fitted to initial latent velocities\n"
          "(fit: a folder of retrieval results or one, or a .npy path, as --fit; or a (k, k_code)\n"
          "array of codes), one pose and one shape draw per body, each shot from the template for\n"
          "one unit of time in `steps` steps (model/generation.hpp). Returns (codes (count, k), info):\n"
          "info has generate's result.json keys (all but model, files and seconds: fit, seed, count,\n"
          "steps, samples [...], device, backend, precision, generation_seconds) and velocities\n"
          "(count, k). A body too far to shoot raises InputError (a ValueError) naming it.");
  m.def("train_model", &train_py, py::arg("V"), py::arg("F"), py::arg("sequences"),
        py::arg("identities") = py::none(), py::arg("pose_dims") = 130, py::arg("shape_dims") = 40,
        py::arg("frame_pairs") = 0, py::arg("seed") = 0, py::arg("params") = py::none(),
        py::arg("backend") = "opencl", py::arg("device") = py::none(), py::arg("quiet") = false,
        "Trains a LatentModel by tangent PCA at the template (V, F), as `baresa train`: the pose\n"
        "basis from frame differences of `sequences` (a list of (T_i, V, 3) arrays), the shape\n"
        "basis from H2 geodesics to `identities` (M, V, 3). params=None: the metric is chosen on the\n"
        "data as `baresa train` chooses it (each sequence counts as its own motion; fewer than 3 keep\n"
        "the paper's weights); (a0, a1, b1, c1, d1, a2) fixes it. Returns (model, report): the report\n"
        "has the keys of `baresa train --json` (docs/commands.md) plus total_seconds,\n"
        "geodesic_energies and straight_energies.");
}

}  // namespace baresa::python
