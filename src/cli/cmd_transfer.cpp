// baresa transfer: motion transfer in the latent space (model/transfer.hpp).
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/path_folder.hpp>
#include <baresa/model/path_pictures.hpp>
#include <baresa/model/registration_folder.hpp>
#include <baresa/model/transfer.hpp>
#include <baresa/model/transfer_inputs.hpp>
#include <baresa/core/output_folder.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int run_transfer(Args& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto motion = args.option("--motion");
  const auto target = args.option("--target");
  const bool no_png = args.flag("--no-png");
  const bool overwrite = args.flag("--overwrite");
  const RegistrationOptions ro = registration_options(args, common);
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) throw UsageError("expected MODEL (see --help)");
  if (!out_dir || !motion || !target) throw UsageError("--motion M, --target T and --out DIR are required");
  if (!fs::exists(*motion)) throw InputError(*motion + ": no such file");
  if (!fs::exists(*target)) throw InputError(*target + ": no such file");
  const LatentModel model = LatentModel::load(files[0]);

  // Inputs first, every one read and checked now: codes, template-connectivity meshes
  // (encoded exactly) and scans (registered below).
  MotionInput frames = read_motion_input(*motion, model, ro.alignment);
  LatentInput target_in = read_latent_input(*target, model, ro.alignment);

  OutputFolder folder(*out_dir, overwrite, "--overwrite");
  const fs::path d(folder.staging());
  // Registrations go into DIR/target and DIR/motion/<frame> (to reuse them, pass those
  // folders as --target and --motion next time, or register a motion folder with `register`).
  const TransferCodes codes = transfer_codes(model, frames, target_in, *target, ro, d.string(), files[0], !no_png);
  const std::optional<LatentContext>& context = codes.context;
  const PathCodes out = transfer_motion(model, codes.motion, codes.target);
  PathFolderContents contents;
  for (const Eigen::VectorXd& code : out) contents.meshes.push_back(model.decode_mesh(code));
  contents.code_files = {{"codes.npy", out}};
  if (!no_png) contents.picture = transfer_picture(*target, static_cast<int>(out.size()));
  contents.start = t0;
  json doc = {{"model", files[0]},
              {"motion", *motion},
              {"motion_kind", frames.kind},
              {"motion_frames_registered", codes.registered},
              {"motion_frames_encoded", codes.encoded},
              {"target", *target},
              {"target_kind", input_kind_label(target_in)}};
  doc.update(transfer_report_json(model, out, codes.target));
  // What registered scans (null when no input was a scan).
  doc["device"] = context ? json(context->device) : json(nullptr);
  doc["backend"] = context ? json(backend_key(context->compute)) : json(nullptr);
  doc["precision"] = context ? json(precision_key(context->compute)) : json(nullptr);
  doc = write_path_folder(d.string(), contents, doc);
  folder.commit();
  if (common.json) std::cout << doc.dump(2) << "\n";
  else
    std::printf("transferred %zu frames of %s onto %s; wrote %zu files to %s\n", out.size(), motion->c_str(),
                target->c_str(), doc["files"].size(), out_dir->c_str());
  return 0;
}

// --help: the "### baresa transfer" section of docs/commands.md.
const CommandRegistration reg({"transfer", "motion transfer: a motion's code displacements added to a target's code", "", run_transfer});

}  // namespace
}  // namespace baresa::cli
