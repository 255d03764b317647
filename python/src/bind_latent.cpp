// The latent problems of a LatentModel (docs/theory.md §5): register (latent code retrieval of a
// scan), interpolate, transfer, and training a model from registered sequences. Results are
// NumPy arrays and dicts with the keys of the CLI's result files (register's result.json,
// interpolate's and train's JSON).
#include <baresa/core/error.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/model/transfer.hpp>
#include <cstring>

#include "arrays.hpp"

namespace baresa::python {
namespace {

Schedule latent_schedule(const py::handle& schedule) {
  if (schedule.is_none()) return load_latent_schedule(latent_schedule_names().front());
  if (py::isinstance<py::str>(schedule)) return load_latent_schedule(schedule.cast<std::string>());
  if (py::isinstance<py::dict>(schedule))
    return parse_schedule(py::module_::import("json").attr("dumps")(schedule).cast<std::string>(), "schedule");
  throw InputError("schedule: expected a built-in name, a JSON file path or a dict");
}

void set_method(const std::string& method, ComputeOptions& varifold, ComputeOptions& h2,
                const py::handle& device) {
  varifold.device = h2.device = device_spec(device);
  if (method == "reference") {
    varifold.backend = h2.backend = Backend::Reference;
  } else if (method != "auto" && method != "opencl") {
    throw InputError("method: expected 'auto', 'opencl' or 'reference', got '" + method + "'");
  }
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

py::list rotation_rows(const Eigen::Matrix3d& R) {
  py::list rows;
  for (int i = 0; i < 3; ++i) rows.append(py::make_tuple(R(i, 0), R(i, 1), R(i, 2)));
  return rows;
}

py::tuple register_scan_py(const LatentModel& model, const py::handle& VT, const py::handle& FT,
                           const py::handle& schedule, int points, const std::string& align,
                           bool truncate, bool metrics, const std::string& method,
                           const py::handle& device, bool quiet) {
  RegistrationOptions ro;
  ro.schedule = latent_schedule(schedule);
  if (points < 2 || points > 100) throw InputError("points: must be in 2..100");
  ro.steps = points;
  ro.alignment = pre_alignment_from_string(align);
  ro.truncate = truncate;
  ro.progress = !quiet;
  ro.alignment_options.progress = !quiet;
  set_method(method, ro.varifold_compute, ro.h2_compute, device);
  const Mesh scan = to_mesh(VT, FT, "scan");
  RegistrationResult r;
  FitMetrics fm;
  Eigen::VectorXd dist;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, ro.h2_compute);
    r = register_scan(model, scan, ro, &context);
    if (metrics) {
      const Mesh registered = r.registered_in_scan_frame();
      fm = fit_metrics(registered, scan);
      dist = distances_to_surface(registered.V, scan);
    }
  }
  py::dict info;
  info["pose_dims"] = model.pose_dims();
  info["shape_dims"] = model.shape_dims();
  info["N"] = r.path.size();
  info["energy"] = r.energy;
  info["terms"] = h2_terms_dict(r.terms);
  py::list stages;
  for (const auto& s : r.stages) {
    py::dict d;
    d["index"] = s.index, d["sigma"] = s.sigma, d["lambda"] = s.stage.lambda;
    d["kernel"] = to_string(s.stage.kernel), d["N"] = s.num_points, d["energy"] = s.energy;
    d["data"] = s.data, d["objective"] = s.objective, d["gradient_norm"] = s.gradient_norm;
    d["iterations"] = s.iterations, d["evaluations"] = s.evaluations, d["stop"] = s.stop_reason;
    d["seconds"] = s.seconds;
    stages.append(d);
  }
  info["stages"] = stages;
  info["alignment"] = py::none();
  if (r.alignment) {
    const auto& g = r.scan_to_model;
    py::dict a;
    a["scan_to_model_rotation"] = rotation_rows(g.rotation);
    a["translation"] = py::make_tuple(g.translation.x(), g.translation.y(), g.translation.z());
    a["scale"] = g.scale, a["sigma"] = r.alignment->sigma;
    a["data_before"] = r.alignment->distance_before, a["data_after"] = r.alignment->distance_after;
    a["seconds"] = r.alignment_seconds;
    info["alignment"] = a;
  }
  if (metrics) {
    info["varifold"] = fm.varifold, info["sqrt_varifold"] = fm.sqrt_varifold;
    info["varifold_sigma"] = 0.025, info["chamfer"] = fm.chamfer;
    info["chamfer_squared"] = fm.chamfer_squared, info["chamfer_samples"] = fm.samples;
    info["mean_distance_to_scan"] = dist.mean();
  }
  info["seconds"] = r.seconds;
  info["device"] = r.device;
  info["codes"] = codes_to_numpy(r.path);
  info["vertices"] = path_to_numpy(r.vertices);
  info["registered"] = to_numpy(r.registered_in_scan_frame().V);
  Eigen::VectorXd code = r.code;
  return py::make_tuple(to_numpy(std::move(code)), info);
}

py::tuple interpolate_py(const LatentModel& model, const py::handle& a, const py::handle& b,
                         const py::handle& scan_a, const py::handle& scan_b, int points, bool linear,
                         double sigma, double lambda, int iterations, bool truncate,
                         const std::string& method, const py::handle& device, bool quiet) {
  InterpolationOptions io;
  if (points < 2 || points > 1000) throw InputError("points: must be in 2..1000");
  if (!(sigma > 0) || !(lambda > 0) || iterations < 0)
    throw InputError("lambda and sigma must be > 0, iterations >= 0");
  io.points = points, io.linear = linear, io.sigma = sigma, io.lambda = lambda;
  io.iterations = iterations, io.truncate = truncate, io.progress = !quiet;
  set_method(method, io.varifold_compute, io.h2_compute, device);
  InterpolationEnd ea{code_arg(model, a, "a"), std::nullopt}, eb{code_arg(model, b, "b"), std::nullopt};
  auto scan_end = [](const py::handle& s, const std::string& name) -> std::optional<Mesh> {
    if (s.is_none()) return std::nullopt;
    const py::tuple t = py::reinterpret_borrow<py::object>(s).cast<py::tuple>();
    if (t.size() != 2) throw InputError(name + ": expected a (V, F) pair");
    return to_mesh(t[0], t[1], name);
  };
  ea.scan = scan_end(scan_a, "scan_a");
  eb.scan = scan_end(scan_b, "scan_b");
  InterpolationResult r;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const LatentContext context = make_latent_context(model, io.h2_compute);
    r = interpolate(model, ea, eb, io, &context);
  }
  py::dict info;
  info["points"] = r.codes.size();
  info["linear"] = linear;
  info["energy"] = r.energy;
  info["terms"] = h2_terms_dict(r.terms);
  info["straight_energy"] = r.straight_energy;
  info["start_data"] = r.start_data;
  info["end_data"] = r.end_data;
  info["iterations"] = r.iterations;
  info["stop"] = r.stop_reason;
  info["seconds"] = r.seconds;
  info["codes"] = codes_to_numpy(r.codes);
  return py::make_tuple(path_to_numpy(r.frames), info);
}

py::tuple train_py(const py::handle& V, const py::handle& F, const py::list& sequences,
                   const py::handle& identities, int pose_dims, int shape_dims, int max_samples,
                   std::uint64_t seed, const py::handle& params, const std::string& method,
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
  if (pose_dims < 0 || shape_dims < 0 || max_samples < 0)
    throw InputError("pose_dims, shape_dims and max_samples must be >= 0");
  TrainingOptions to;
  to.pose_dims = pose_dims, to.shape_dims = shape_dims, to.max_samples = max_samples, to.seed = seed;
  to.metric = to_h2_parameters(params);
  to.progress = !quiet;
  ComputeOptions unused;
  set_method(method, unused, to.geodesic_compute, device);
  TrainingReport rep;
  LatentModel model;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    model = train_latent_model(tmpl, seqs, ids, to, &rep);
  }
  py::dict report;
  report["pose_pairs"] = rep.pose_pairs, report["pose_samples"] = rep.pose_samples;
  report["pose_rank"] = rep.pose_rank, report["shape_rank"] = rep.shape_rank;
  report["identities"] = rep.identities;
  report["pose_seconds"] = rep.pose_seconds, report["shape_seconds"] = rep.shape_seconds;
  report["geodesic_seconds"] = rep.geodesic_seconds, report["total_seconds"] = rep.total_seconds;
  report["shape_variance_in_pose_span"] = rep.shape_variance_in_pose_span;
  report["geodesic_energies"] = rep.geodesic_energies;
  report["straight_energies"] = rep.straight_energies;
  return py::make_tuple(model, report);
}

py::tuple extrapolate_py(const LatentModel& model, const py::handle& a0, const py::handle& a1, int K,
                         bool velocity, double tolerance, const std::string& jacobian,
                         const std::string& method, const py::handle& device, bool quiet) {
  const Eigen::VectorXd x0 = code_arg(model, a0, "alpha0");
  const Eigen::VectorXd x1 = code_arg(model, a1, velocity ? "velocity" : "alpha1");
  if (K < 1 || K > 100000) throw InputError("K: must be in 1..100000");
  if (!(tolerance > 0)) throw InputError("tolerance: must be > 0");
  ShootingOptions so;
  so.tolerance = tolerance;
  so.progress = !quiet;
  if (jacobian == "dense") so.jacobian = ShootingJacobian::Dense;
  else if (jacobian == "matrix-free") so.jacobian = ShootingJacobian::MatrixFree;
  else if (jacobian != "auto") throw InputError("jacobian: expected 'auto', 'dense' or 'matrix-free'");
  ComputeOptions unused, h2;
  set_method(method, unused, h2, device);
  ShootingResult r;
  std::vector<Vertices> frames;
  {
    py::gil_scoped_release release;
    QuietScope silence(quiet);
    const auto metric = latent_metric(model, h2);
    r = velocity ? shoot_velocity(model, x0, x1, K, so, metric) : shoot(model, x0, x1, K, so, metric);
    for (const auto& c : r.codes) frames.push_back(model.decode(c));
  }
  py::dict info;
  info["K"] = K;
  info["jacobian"] = r.jacobian;
  info["seconds"] = r.seconds;
  py::list steps;
  for (const auto& s : r.steps) {
    py::dict d;
    d["index"] = s.index, d["iterations"] = s.iterations, d["evaluations"] = s.evaluations;
    d["jacobians"] = s.jacobians, d["linear_iterations"] = s.linear_iterations;
    d["initial_residual"] = s.initial_residual, d["residual"] = s.residual, d["scale"] = s.scale;
    d["step_length"] = s.step_length, d["seconds"] = s.seconds;
    steps.append(d);
  }
  info["steps"] = steps;
  info["codes"] = codes_to_numpy(r.codes);
  return py::make_tuple(path_to_numpy(frames), info);
}

}  // namespace

void bind_latent(py::module_& m) {
  py::class_<LatentModel> cls = py::reinterpret_borrow<py::class_<LatentModel>>(m.attr("LatentModel"));
  cls.def("register", &register_scan_py, py::arg("VT"), py::arg("FT"), py::arg("schedule") = py::none(),
          py::arg("points") = 5, py::arg("align") = "rigid", py::arg("truncate") = true,
          py::arg("metrics") = false, py::arg("method") = "auto", py::arg("device") = py::none(),
          py::arg("quiet") = false,
          "Latent code retrieval of a scan (VT, FT) of any connectivity, as `baresa register`:\n"
          "rigid pre-alignment (align: 'rigid', 'similarity' or 'none'), a latent path from the\n"
          "template through the stages of a schedule (None: the default latent schedule; a name,\n"
          "a JSON file or a dict), then re-alignment and the last stage again.\n"
          "Returns (code, info): info has result.json's keys (pose_dims, shape_dims, N, energy,\n"
          "terms, stages, alignment; with metrics=True also varifold, sqrt_varifold, chamfer,\n"
          "chamfer_squared, chamfer_samples, mean_distance_to_scan) and the arrays codes (N, k),\n"
          "vertices (N, V, 3) in the model's frame and registered (V, 3) in the scan's frame.");
  cls.def("interpolate", &interpolate_py, py::arg("a"), py::arg("b"), py::arg("scan_a") = py::none(),
          py::arg("scan_b") = py::none(), py::arg("points") = 10, py::arg("linear") = false,
          py::arg("sigma") = 0.025, py::arg("lambda_") = 1e4, py::arg("iterations") = 100,
          py::arg("truncate") = true, py::arg("method") = "auto", py::arg("device") = py::none(),
          py::arg("quiet") = false,
          "Latent geodesic between codes a and b (the ends are fixed; with scan_a / scan_b = (V, F)\n"
          "in the model's frame an end is free with a data term), as `baresa interpolate`.\n"
          "linear=True: the straight line between the codes. Returns (frames (K, V, 3), info:\n"
          "points, linear, energy, terms, straight_energy, start_data, end_data, iterations,\n"
          "stop, seconds, codes (K, k)).");
  cls.def(
      "transfer",
      [](const LatentModel& model, const py::handle& motion, const py::handle& target) {
        return codes_to_numpy(transfer_motion(model, codes_arg(model, motion, "motion"), code_arg(model, target, "target")));
      },
      py::arg("motion"), py::arg("target"),
      "Motion transfer: every code of motion (T, k) keeps its pose part and takes target's shape\n"
      "part; returns the codes (T, k) (decode them with decode()).");
  cls.def("extrapolate", &extrapolate_py, py::arg("alpha0"), py::arg("alpha1"), py::arg("K"),
          py::arg("velocity") = false, py::arg("tolerance") = 1e-10, py::arg("jacobian") = "auto",
          py::arg("method") = "auto", py::arg("device") = py::none(), py::arg("quiet") = false,
          "Discrete geodesic shooting in code space: alpha_0 .. alpha_K from alpha0 and alpha1 (with\n"
          "velocity=True, alpha1 is an initial velocity v: alpha_1 = alpha0 + v / K), each step a\n"
          "Newton solve of the discrete geodesic equation (match/shooting.hpp). Returns (frames\n"
          "(K+1, V, 3), info: K, jacobian, seconds, steps [...], codes (K+1, k)). A step that does\n"
          "not converge raises RuntimeError naming the step.");
  m.def("train_model", &train_py, py::arg("V"), py::arg("F"), py::arg("sequences"),
        py::arg("identities") = py::none(), py::arg("pose_dims") = 130, py::arg("shape_dims") = 40,
        py::arg("max_samples") = 0, py::arg("seed") = 0, py::arg("params") = py::none(),
        py::arg("method") = "auto", py::arg("device") = py::none(), py::arg("quiet") = false,
        "Trains a LatentModel by tangent PCA at the template (V, F), as `baresa train`: the pose\n"
        "basis from frame differences of `sequences` (a list of (T_i, V, 3) arrays), the shape\n"
        "basis from H2 geodesics to `identities` (M, V, 3). Returns (model, report dict).");
}

}  // namespace baresa::python
