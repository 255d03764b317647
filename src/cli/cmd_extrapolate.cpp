// baresa extrapolate: discrete geodesic shooting in a latent model (match/shooting.hpp,
// model/latent_shooting.hpp) from two consecutive frames, or the linear model.
#include <baresa/cl/context.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_cli.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The H2 metric a latent command shoots with: fp64 on the OpenCL device when it has fp64,
// otherwise the double-precision reference.
std::shared_ptr<const H2Metric> shooting_metric(const LatentModel& model, const std::string& device) {
  ComputeOptions c{Backend::OpenCL, Precision::Float64, device};
  if (!cl::Context::get(device).device().fp64) c.backend = Backend::Reference;
  return latent_metric(model, c);
}

struct Input {
  Eigen::VectorXd code;
  std::string kind;  // "code", "registered mesh (encoded)", "scan (registered)", "scan (reused registration)"
  double seconds = 0.0;
};

// A code (.npy / registration folder), a mesh in the template's connectivity (least-squares
// encoded), or a scan: a registration folder <dir>/<stem>/ with code.npy and result.json next
// to it is reused, otherwise the scan is registered (register_scan).
Input read_input(const std::string& path, const LatentModel& model, RegistrationOptions ro,
                 const char* label) {
  Input in;
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  if (is_code_path(path)) {
    in.code = code_from_path(path, model);
    in.kind = "code";
    return in;
  }
  const Mesh m = read_mesh(path);
  validate(m, path);
  if (m.V.rows() == model.num_vertices() && m.F.rows() == model.faces().rows() && m.F == model.faces()) {
    in.code = model.encode(m.V);
    in.kind = "registered mesh (encoded)";
    return in;
  }
  if (m.F.rows() == 0) throw InputError(path + ": no faces (a scan needs faces)");
  const fs::path reuse = fs::path(path).parent_path() / fs::path(path).stem();
  if (fs::exists(reuse / "code.npy") && fs::exists(reuse / "result.json")) {
    in.code = read_code((reuse / "code.npy").string(), model);
    in.kind = "scan (reused registration " + reuse.string() + ")";
    return in;
  }
  ro.label = label;
  const RegistrationResult r = register_scan(model, m, ro);
  in.code = r.code;
  in.kind = "scan (registered)";
  in.seconds = r.seconds;
  return in;
}

int run_extrapolate(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const long long K = args.integer("--steps", 10);
  const bool linear = args.flag("--linear");
  const bool no_png = args.flag("--no-png");
  ShootingOptions so;
  so.tolerance = args.number("--tolerance", so.tolerance);
  so.max_iterations = static_cast<int>(args.integer("--max-iterations", so.max_iterations));
  const long long substeps = args.integer("--substeps", 0);
  RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 3) throw UsageError("expected MODEL A B (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (K < 1 || K > 10000) throw UsageError("--steps must be in 1..10000");
  if (!(so.tolerance > 0) || so.max_iterations < 1)
    throw UsageError("--tolerance must be > 0 and --max-iterations >= 1");
  if (substeps < 0 || substeps > 4096) throw UsageError("--substeps must be in 0..4096 (0: automatic)");
  so.substeps = static_cast<int>(substeps);
  so.progress = !common.quiet;
  so.label = "extrapolate";

  const LatentModel model = LatentModel::load(files[0]);
  const Input a = read_input(files[1], model, ro, "register A");
  const Input b = read_input(files[2], model, ro, "register B");

  json doc;
  doc["model"] = files[0];
  doc["inputs"] = json::array({{{"input", files[1]}, {"kind", a.kind}, {"seconds", a.seconds}},
                               {{"input", files[2]}, {"kind", b.kind}, {"seconds", b.seconds}}});
  doc["method"] = linear ? "linear" : "bare-esa";
  doc["steps"] = K;
  doc["frames"] = K + 1;
  PathCodes codes;
  if (linear) {
    codes = linear_extrapolation(a.code, b.code, static_cast<int>(K));
  } else {
    const auto metric = shooting_metric(model, common.device);
    progress("extrapolate: " + std::to_string(K) + " steps in a " + std::to_string(model.code_size()) +
             "-dimensional latent space on " + metric->device_description());
    ShootingResult r;
    try {
      r = shoot(model, a.code, b.code, static_cast<int>(K), so, metric);
    } catch (const ShootingError& e) {
      // Frames too far apart or a degenerate path: the input's (exit 2). A numerical failure
      // is named as such (exit 1); both messages end in a hint.
      if (e.input_fault()) throw InputError(e.what());
      std::cerr << "baresa extrapolate: numerical failure: " << e.what() << "\n";
      return 1;
    }
    codes = r.codes;
    doc["substeps"] = so.substeps > 0 ? json(so.substeps) : json("automatic");
    doc["start_substeps"] = r.start_substeps;
    doc["jacobian"] = r.jacobian;
    doc["tolerance"] = so.tolerance;
    doc["device"] = metric->device_description();
    json steps = json::array();
    double total = 0;
    for (const auto& s : r.steps) {
      total += s.seconds;
      steps.push_back({{"index", s.index},
                       {"residual", s.residual},
                       {"initial_residual", s.initial_residual},
                       {"momentum", s.scale},
                       {"relative_residual", s.relative_residual},
                       {"substeps", s.substeps},
                       {"refinements", s.refinements},
                       {"iterations", s.iterations},
                       {"gradient_evaluations", s.evaluations},
                       {"jacobians", s.jacobians},
                       {"step_length", s.step_length},
                       {"seconds", s.seconds}});
    }
    doc["shooting"] = steps;
    doc["seconds_per_step"] = r.steps.empty() ? 0.0 : total / r.steps.size();
  }

  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec || !fs::is_directory(*out_dir)) throw InputError(*out_dir + ": cannot create output directory");
  const fs::path d(*out_dir);
  json written = json::array();
  std::vector<Mesh> frames;
  for (std::size_t k = 0; k < codes.size(); ++k) {
    frames.push_back(model.decode_mesh(codes[k]));
    const std::string name = strip_name(static_cast<int>(k), "frame", "obj");
    write_mesh((d / name).string(), frames.back());
    written.push_back(name);
  }
  write_codes((d / "codes.npy").string(), codes);
  written.push_back("codes.npy");
  if (!no_png) {
    RenderOptions rend;
    rend.height = 400;
    rend.width = static_cast<int>(std::min<std::size_t>(200 * frames.size(), 4000));
    rend.shared_frame = true;
    write_png((d / "strip.png").string(), render(frames, rend));
    written.push_back("strip.png");
  }
  written.push_back("result.json");
  doc["files"] = written;
  doc["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  if (common.json) std::cout << doc.dump(2) << "\n";
  else if (!common.quiet)
    std::cout << "extrapolate: " << codes.size() << " frames (" << (linear ? "linear" : "BaRe-ESA shooting")
              << ") from " << files[1] << " [" << a.kind << "] and " << files[2] << " [" << b.kind << "] in "
              << *out_dir << "\n";
  return 0;
}

const CommandRegistration reg({
    "extrapolate",
    "extrapolate a motion from two frames by discrete geodesic shooting in a latent model",
    "usage: baresa extrapolate MODEL A B --steps K --out DIR [--linear] [--tolerance T]\n"
    "                          [--max-iterations I] [--substeps N] [--no-png] [registration options]\n"
    "                          [--json]\n"
    "\n"
    "A and B are two consecutive frames: codes (.npy of n+m entries, or a registration folder\n"
    "with code.npy), meshes in the model's template connectivity (least-squares encoded), or\n"
    "scans (a registration folder named after the scan next to it is reused; otherwise the scan\n"
    "is registered with --schedule/--points/--align as in `baresa register`). From alpha_0 = A and\n"
    "alpha_1 = B, each alpha_{k+1} solves the discrete geodesic equation dE/dalpha_k = 0 of the\n"
    "three-point midpoint energy (Newton with a finite-difference Jacobian), each step split into\n"
    "sub-steps (a finer discrete geodesic) as far as it needs to converge.\n"
    "  --steps K          steps (default 10): frames alpha_0 .. alpha_K\n"
    "  --linear           the linear model alpha_k = alpha_0 + k (alpha_1 - alpha_0)\n"
    "  --tolerance T      per step |Phi| <= T * |momentum| (default 1e-10)\n"
    "  --max-iterations I Newton iterations per sub-step (default 25)\n"
    "  --substeps N       sub-steps per step: 0 (default) chooses them (1, doubled while a step does\n"
    "                     not converge, at most 64); N forces N. A step that still does not converge\n"
    "                     is an error naming the step: exit 2 when the frames are too far apart for\n"
    "                     the model (give closer frames or more --substeps), exit 1 for a numerical\n"
    "                     failure (with a hint)\n"
    "Writes DIR/frame_000.obj .. frame_K.obj (K+1 frames; frame_000 = A's decoding), codes.npy\n"
    "(K+1, n+m), strip.png and result.json (last: inputs and their kind, method, per-step\n"
    "residuals and sub-steps).\n",
    run_extrapolate,
});

}  // namespace
}  // namespace baresa::cli
