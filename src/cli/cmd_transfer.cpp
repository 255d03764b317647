// baresa transfer: motion transfer in the latent space (model/transfer.hpp).
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_cli.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Sub-folders of dir holding a code.npy (a `register` batch output), sorted.
std::vector<fs::path> registration_folders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "code.npy") && fs::exists(e.path() / "result.json"))
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

int run_transfer(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto motion = args.option("--motion");
  const auto target = args.option("--target");
  const bool no_png = args.flag("--no-png");
  RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) throw UsageError("expected MODEL (see --help)");
  if (!out_dir || !motion || !target) throw UsageError("--motion M, --target T and --out DIR are required");
  if (!fs::exists(*motion)) throw InputError(*motion + ": no such file");
  if (!fs::exists(*target)) throw InputError(*target + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);

  // Inputs first: codes that exist are read now, meshes are listed (and read when registered).
  std::vector<Eigen::VectorXd> codes;
  std::vector<BatchItem> frames_to_register;
  std::string motion_kind;
  if (fs::is_directory(*motion)) {
    const auto regs = registration_folders(*motion);
    if (!regs.empty()) {
      for (const auto& r : regs) codes.push_back(read_code((r / "code.npy").string(), model));
      motion_kind = "registrations";
    } else {
      frames_to_register = collect_scans({*motion});
      if (frames_to_register.empty()) throw InputError(*motion + ": no frames (.obj/.ply or registrations)");
      motion_kind = "meshes";
    }
  } else {
    codes = read_codes(*motion, model);
    motion_kind = "codes";
  }
  std::optional<Eigen::VectorXd> target_code;
  std::optional<Mesh> target_scan;
  if (is_code_path(*target)) target_code = code_from_path(*target, model);
  else {
    target_scan = read_mesh(*target);
    validate(*target_scan, *target);
    if (target_scan->F.rows() == 0) throw InputError(*target + ": no faces");
  }

  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec || !fs::is_directory(*out_dir)) throw InputError(*out_dir + ": cannot create output directory");
  const fs::path d(*out_dir);
  std::optional<LatentContext> context;
  auto ctx = [&]() -> const LatentContext& {
    if (!context) context = make_latent_context(model, ro.h2_compute);
    return *context;
  };
  // Registrations go into DIR/target and DIR/motion/<frame> and are reused when run again.
  if (target_scan) {
    const fs::path tdir = d / "target";
    if (!fs::exists(tdir / "result.json")) {
      ro.label = "register target";
      const RegistrationResult r = register_scan(model, *target_scan, ro, &ctx());
      fs::create_directories(tdir);
      write_registration(tdir.string(), model, r, *target_scan, *target, files[0], !no_png);
    }
    target_code = read_code((tdir / "code.npy").string(), model);
  }
  if (!frames_to_register.empty()) {
    const fs::path mdir = d / "motion";
    fs::create_directories(mdir);
    for (const auto& item : frames_to_register) {
      const BatchOutcome o = register_one(model, ctx(), item, mdir.string(), ro, files[0], !no_png);
      if (o.status.rfind("failed", 0) == 0) throw InputError(item.scan + ": " + o.status.substr(8));
      if (!fs::exists(mdir / item.name / "code.npy"))
        throw InputError(item.scan + ": " + o.status + " (run again once the other process is done)");
      codes.push_back(read_code((mdir / item.name / "code.npy").string(), model));
    }
    write_summary(mdir.string(), frames_to_register);
  }

  const PathCodes out = transfer_motion(model, codes, *target_code);
  json written = json::array();
  std::vector<Mesh> meshes;
  for (std::size_t k = 0; k < out.size(); ++k) {
    meshes.push_back(model.decode_mesh(out[k]));
    const std::string name = strip_name(static_cast<int>(k), "frame", "obj");
    write_mesh((d / name).string(), meshes.back());
    written.push_back(name);
  }
  write_codes((d / "codes.npy").string(), out);
  written.push_back("codes.npy");
  if (!no_png) {
    std::vector<Mesh> shown;
    const std::size_t step = std::max<std::size_t>(1, meshes.size() / 8);
    for (std::size_t k = 0; k < meshes.size(); k += step) shown.push_back(meshes[k]);
    RenderOptions rend;
    rend.height = 400;
    rend.width = 200 * static_cast<int>(shown.size());
    rend.shared_frame = true;
    write_png((d / "strip.png").string(), render(shown, rend));
    written.push_back("strip.png");
  }
  written.push_back("result.json");
  const Eigen::VectorXd shape = model.shape_part(*target_code);
  json doc = {{"model", files[0]},
              {"motion", *motion},
              {"motion_kind", motion_kind},
              {"target", *target},
              {"frames", out.size()},
              {"target_shape_code", std::vector<double>(shape.data(), shape.data() + shape.size())},
              {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
              {"files", written}};
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("transferred %zu frames of %s onto %s; wrote %zu files to %s\n", out.size(), motion->c_str(),
                target->c_str(), written.size(), out_dir->c_str());
  return 0;
}

const CommandRegistration reg(
    {"transfer", "motion transfer: a motion's pose codes with a target's shape code",
     "usage: baresa transfer MODEL --motion M --target T --out DIR [retrieval options of `register`]\n"
     "                       [--no-png] [--json]\n\n"
     "M is a codes .npy (K, n + m), a `register` batch folder (its sub-folders' code.npy, sorted), or\n"
     "a folder of frames (.obj/.ply scans or meshes, sorted by name; registered into DIR/motion/ and\n"
     "reused when run again). T is a scan or mesh (registered into DIR/target/), a code .npy or a\n"
     "`register` output folder. Every frame keeps its pose code and takes T's shape code.\n"
     "Writes DIR/frame_000.obj .., codes.npy, strip.png and result.json (last).\n",
     run_transfer});

}  // namespace
}  // namespace baresa::cli
