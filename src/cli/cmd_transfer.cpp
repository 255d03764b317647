// baresa transfer: motion transfer in the latent space (model/transfer.hpp).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/latent_input.hpp>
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
#include "cli/strip_labels.hpp"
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

  // Inputs first, every one read and checked now: codes, template-connectivity meshes
  // (encoded exactly) and scans (registered below).
  std::vector<LatentInput> frames;
  std::string motion_kind;
  if (fs::is_directory(*motion)) {
    const auto regs = registration_folders(*motion);
    if (!regs.empty()) {
      for (const auto& r : regs) frames.push_back(read_latent_input(r.string(), model, ro.alignment));
      motion_kind = "registrations";
    } else {
      const std::vector<batch::Item> items = collect_scans({*motion});
      if (items.empty()) throw InputError(*motion + ": no frames (.obj/.ply or registrations)");
      for (const auto& item : items) frames.push_back(read_latent_input(item.input, model, ro.alignment));
      motion_kind = "meshes";
    }
  } else {
    for (Eigen::VectorXd& c : read_codes(*motion, model)) {
      LatentInput in;
      in.path = *motion;
      in.code = std::move(c);
      frames.push_back(std::move(in));
    }
    motion_kind = "codes";
  }
  LatentInput target_in = read_latent_input(*target, model, ro.alignment);

  OutputFolder folder(*out_dir, overwrite);
  const fs::path d(folder.staging());
  std::optional<LatentContext> context;
  auto ctx = [&]() -> const LatentContext& {
    if (!context) context = make_latent_context(model, ro.h2_compute);
    return *context;
  };
  // Registrations go into DIR/target and DIR/motion/<frame> (to reuse them, pass those
  // folders as --target and --motion next time, or register a motion folder with `register`).
  if (target_in.scan) {
    const fs::path tdir = d / "target";
    ro.label = "register target";
    const RegistrationResult r = register_scan(model, *target_in.scan, ro, &ctx());
    fs::create_directories(tdir);
    write_registration(tdir.string(), model, r, ro, ctx(), *target_in.scan, *target, files[0], !no_png);
    target_in.code = r.code;
  }
  std::vector<Eigen::VectorXd> codes;
  int registered = 0, encoded = 0;
  for (LatentInput& f : frames) {
    if (f.scan) {
      const std::string name = fs::path(f.path).stem().string();
      const fs::path fdir = d / "motion" / name;
      ro.label = "register " + name;
      const RegistrationResult r = register_scan(model, *f.scan, ro, &ctx());
      fs::create_directories(fdir);
      write_registration(fdir.string(), model, r, ro, ctx(), *f.scan, f.path, files[0], !no_png);
      f.code = r.code;
      ++registered;
    } else if (f.kind == LatentInputKind::EncodedMesh) {
      ++encoded;
    }
    codes.push_back(f.code);
  }

  const PathCodes out = transfer_motion(model, codes, target_in.code);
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
    std::vector<int> numbers;
    const std::size_t step = std::max<std::size_t>(1, meshes.size() / 8);
    for (std::size_t k = 0; k < meshes.size(); k += step) shown.push_back(meshes[k]), numbers.push_back(static_cast<int>(k));
    RenderOptions rend;
    rend.height = 400;
    rend.width = std::max(480, 200 * static_cast<int>(shown.size()));
    rend.shared_frame = true;
    rend.title = "motion transfer onto " + fs::path(*target).filename().string() + ": " + std::to_string(meshes.size()) +
                 " frames" + (step > 1 ? ", one in " + std::to_string(step) + " shown" : std::string());
    rend.column_labels = frame_labels(numbers);
    write_png((d / "strip.png").string(), render(shown, rend));
    written.push_back("strip.png");
  }
  written.push_back("result.json");
  json doc = {{"model", files[0]},
              {"motion", *motion},
              {"motion_kind", motion_kind},
              {"motion_frames_registered", registered},
              {"motion_frames_encoded", encoded},
              {"target", *target},
              {"target_kind", input_kind_label(target_in)}};
  doc.update(json::parse(transfer_report_json(model, out, target_in.code)));
  // What registered scans (null when no input was a scan).
  doc["device"] = context ? json(context->device) : json(nullptr);
  doc["backend"] = context ? json(backend_key(context->compute)) : json(nullptr);
  doc["precision"] = context ? json(precision_key(context->compute)) : json(nullptr);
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
    {"transfer", "motion transfer: a motion's code displacements added to a target's code",
     "usage: baresa transfer MODEL --motion M --target T --out DIR [retrieval options]\n"
     "                       [--overwrite] [--no-png] [--json]\n\n"
     "M is a codes .npy (K, n + m), a `register` batch folder (its sub-folders' code.npy, sorted), or\n"
     "a folder of frames (.obj/.ply, sorted by name: meshes in the model's template connectivity\n"
     "are encoded exactly by least squares, scans are registered into DIR/motion/<frame>/). T is a\n"
     "scan (registered into DIR/target/), a template-connectivity mesh (encoded), a code .npy or a\n"
     "`register` output folder. Frame t becomes T's code plus the motion's displacement from its\n"
     "first frame, beta + (alpha_t - alpha_0): T plays the part of the motion's first frame.\n"
     "To reuse registrations, pass DIR/motion and DIR/target of an earlier run (or a `register`\n"
     "batch folder) as M and T.\n"
     "Retrieval options (scan inputs, as `register`):\n" +
         registration_options_help() + std::string(overwrite_help()) +
         "Writes DIR/frame_000.obj .., codes.npy, strip.png and result.json (last; the keys are in\n"
         "docs/commands.md). A non-empty DIR is refused unless --overwrite; a failed run leaves nothing.\n",
     run_transfer});

}  // namespace
}  // namespace baresa::cli
