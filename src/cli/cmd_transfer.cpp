// baresa transfer: motion transfer in the latent space (model/transfer.hpp).
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"
#include "cli/output_folder.hpp"
#include "cli/registration_folder.hpp"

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
  const bool overwrite = args.flag("--overwrite");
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
  std::vector<batch::Item> frames_to_register;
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
  else
    target_scan = read_scan(*target, model, ro.alignment);
  // Motion frames that are scans are read (and checked) now, before any work.
  std::vector<Mesh> motion_scans;
  for (const auto& item : frames_to_register) motion_scans.push_back(read_scan(item.input, model, ro.alignment));

  OutputFolder folder(*out_dir, overwrite);
  const fs::path d(folder.staging());
  std::optional<LatentContext> context;
  auto ctx = [&]() -> const LatentContext& {
    if (!context) context = make_latent_context(model, ro.h2_compute);
    return *context;
  };
  // Registrations go into DIR/target and DIR/motion/<frame> (to reuse them, pass those
  // folders as --target and --motion next time, or register a motion folder with `register`).
  if (target_scan) {
    const fs::path tdir = d / "target";
    ro.label = "register target";
    const RegistrationResult r = register_scan(model, *target_scan, ro, &ctx());
    fs::create_directories(tdir);
    write_registration(tdir.string(), model, r, ro, ctx(), *target_scan, *target, files[0], !no_png);
    target_code = r.code;
  }
  for (std::size_t i = 0; i < frames_to_register.size(); ++i) {
    const fs::path fdir = d / "motion" / frames_to_register[i].name;
    ro.label = "register " + frames_to_register[i].name;
    const RegistrationResult r = register_scan(model, motion_scans[i], ro, &ctx());
    fs::create_directories(fdir);
    write_registration(fdir.string(), model, r, ro, ctx(), motion_scans[i], frames_to_register[i].input, files[0],
                       !no_png);
    codes.push_back(r.code);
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
  json doc = {{"model", files[0]}, {"motion", *motion}, {"motion_kind", motion_kind}, {"target", *target}};
  doc.update(json::parse(transfer_report_json(model, out, *target_code)));
  // The device that registered scans (null when every input was a code).
  doc["device"] = context ? json(context->device) : json(nullptr);
  doc["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  doc["files"] = written;
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("transferred %zu frames of %s onto %s; wrote %zu files to %s\n", out.size(), motion->c_str(),
                target->c_str(), written.size(), out_dir->c_str());
  return 0;
}

const CommandRegistration reg(
    {"transfer", "motion transfer: a motion's pose codes with a target's shape code",
     "usage: baresa transfer MODEL --motion M --target T --out DIR [retrieval options]\n"
     "                       [--overwrite] [--no-png] [--json]\n\n"
     "M is a codes .npy (K, n + m), a `register` batch folder (its sub-folders' code.npy, sorted), or\n"
     "a folder of frames (.obj/.ply scans or meshes, sorted by name; registered into\n"
     "DIR/motion/<frame>/). T is a scan or mesh (registered into DIR/target/), a code .npy or a\n"
     "`register` output folder. Every frame keeps its pose code and takes T's shape code.\n"
     "To reuse registrations, pass DIR/motion and DIR/target of an earlier run (or a `register`\n"
     "batch folder) as M and T.\n"
     "Retrieval options (scan inputs, as `register`):\n" +
         registration_options_help() + std::string(overwrite_help()) +
         "Writes DIR/frame_000.obj .., codes.npy, strip.png and result.json (last; the keys are in\n"
         "docs/commands.md). A non-empty DIR is refused unless --overwrite; a failed run leaves nothing.\n",
     run_transfer});

}  // namespace
}  // namespace baresa::cli
