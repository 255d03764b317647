// baresa register-sequence: a sequence of scans as one latent path
// (model/sequence_registration.hpp). This file reads the frames, writes the folders the library's
// results fill, and resumes: the solve and every report are the library's.
#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/model/sequence_sheet.hpp>
#include <baresa/render/image.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

// The frames of a sequence: a folder's .obj/.ply files in name order (but *_registration.*),
// or a list file, one path per line (relative to the list's folder; blank lines and lines
// starting with # skipped). A listed file that does not exist is a missing frame.
// .obj, .ply or .npy, in any case: what names a mesh, not a list.
bool is_mesh_file_name(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".obj" || ext == ".ply" || ext == ".npy";
}

std::vector<std::string> sequence_frames(const std::string& input) {
  std::vector<std::string> frames;
  if (fs::is_directory(input)) {
    for (const auto& item : batch::collect({input}, {".obj", ".ply"}, "_registration")) frames.push_back(item.input);
    std::sort(frames.begin(), frames.end());
  } else {
    std::ifstream in(input);
    if (!in) throw InputError(input + ": cannot read the frame list");
    std::string line;
    long long line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      // A list is text: a NUL or another control byte means a binary file (a mesh, an archive).
      if (std::any_of(line.begin(), line.end(), [](char c) { return (c >= 0 && c < 32 && c != '\t' && c != '\r'); }))
        throw InputError(input + ":" + std::to_string(line_no) +
                         ": not a frame list (binary bytes); a SEQUENCE is a folder of scans or a text file of "
                         "scan paths, one per line");
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      const fs::path p(line);
      frames.push_back(p.is_absolute() ? line : (fs::path(input).parent_path() / p).string());
    }
  }
  if (frames.empty()) throw InputError(input + ": no frames (.obj or .ply files, or lines of a list)");
  return frames;
}

std::string frame_dir(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d", k);
  return name;
}

struct Outcome {
  int frames = 0, registered = 0, bridged = 0, resumed = 0;
  double seconds = 0;
};

Outcome run_sequence(const LatentModel& model, const LatentContext& context, const std::string& input,
                     const std::string& out, const SequenceOptions& so, const std::string& model_path, bool png,
                     int sheet_every) {
  const std::vector<std::string> files = sequence_frames(input);
  const int T = static_cast<int>(files.size());
  batch::open_folder(out, "register-sequence", model.fingerprint(),
                     json{{"model", model_path}, {"sequence", input}, {"frames", T}}.dump());
  // Resume: the frames whose result.json exists, from the first on, are final.
  SequencePrefix prefix;
  std::vector<std::string> rows;
  for (int k = 0; k < T; ++k) {
    const fs::path d = fs::path(out) / frame_dir(k);
    if (!fs::exists(d / "result.json")) break;
    std::ifstream in(d / "result.json");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string what = (d / "result.json").string();
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::exception&) {
      break;  // a torn file is redone
    }
    prefix.codes.push_back(read_code((d / "code.npy").string(), model));
    prefix.scan_to_model.push_back(alignment_from_report(text, what));
    rows.push_back(doc.value("sequence", json::object()).dump());
  }
  Outcome o;
  o.frames = T;
  o.resumed = static_cast<int>(prefix.codes.size());
  if (o.resumed > 0) progress("register-sequence: " + out + ": resuming after " + std::to_string(o.resumed) + " frames");

  const SequenceReader read = [&](int k) {
    SequenceFrame f;
    f.name = fs::path(files[k]).stem().string();
    try {
      if (!fs::exists(files[k])) throw InputError(files[k] + ": no such file");
      f.scan = read_scan(files[k], model, so.registration.alignment);
    } catch (const InputError& e) {
      f.problem = e.what();
    }
    return f;
  };
  const SequenceFrameDone write_frame = [&](const SequenceFrameResult& fr) {
    const fs::path d = fs::path(out) / frame_dir(fr.index);
    OutputFolder folder(d.string(), true);  // a folder left by a kill (no result.json) is replaced
    const json seq = json::parse(sequence_frame_json(fr));
    if (fr.status == "registered") {
      write_registration(folder.staging(), model, fr.registration, so.registration, context, fr.scan, files[fr.index],
                         model_path, png, {{"sequence", seq}});
    } else {
      const fs::path s(folder.staging());
      write_mesh((s / "registered.obj").string(), fr.registration.registered_in_scan_frame());
      write_code((s / "code.npy").string(), fr.registration.code);
      json doc = json::parse(bridged_frame_report_json(model, fr));
      doc["scan"] = files[fr.index];
      doc["model"] = model_path;
      doc["sequence"] = seq;
      doc["files"] = {"registered.obj", "code.npy", "result.json"};
      write_file_atomically((s / "result.json").string(), doc.dump(2) + "\n");
    }
    folder.commit();
    rows.push_back(seq.dump());
    if (fr.status == "registered") ++o.registered;
    else ++o.bridged;
  };
  if (o.resumed < T) {
    const SequenceResult r = register_sequence(model, T, read, so, &context, prefix, write_frame);
    o.seconds = r.seconds;
  }

  // The whole path and its summaries, from every frame's folder (a resumed run included).
  std::vector<Eigen::VectorXd> codes;
  for (int k = 0; k < T; ++k) codes.push_back(read_code((fs::path(out) / frame_dir(k) / "code.npy").string(), model));
  write_codes((fs::path(out) / "codes.npy").string(), codes);
  Eigen::MatrixXd C(T, model.code_size());
  for (int k = 0; k < T; ++k) C.row(k) = codes[k].transpose();
  write_file_atomically((fs::path(out) / "summary.json").string(), sequence_summary_json(rows, C, so) + "\n");
  write_file_atomically((fs::path(out) / "summary.csv").string(), sequence_summary_csv(rows));
  if (png) {
    std::vector<SheetFrame> sheet;
    for (int k = 0; k < T; k += sheet_every) {
      SheetFrame f;
      f.index = k;
      f.registered = read_mesh((fs::path(out) / frame_dir(k) / "registered.obj").string());
      if (json::parse(rows[k]).value("status", "") == "registered") {
        f.scan = read_scan(files[k], model, so.registration.alignment);
        std::ifstream in(fs::path(out) / frame_dir(k) / "result.json");
        const json doc = json::parse(in);
        f.metres_per_unit = doc.value("metres_per_scan_unit", 1.0);
      }
      sheet.push_back(std::move(f));
    }
    write_png((fs::path(out) / "contact_sheet.png").string(), sequence_contact_sheet(sheet));
  }
  return o;
}

int run_register_sequence(Args& args) {
  const CommonOptions common = common_options(args);
  const auto out_dir = args.option("--out");
  const auto shard_text = args.option("--shard");
  const bool no_png = args.flag("--no-png");
  SequenceOptions so;
  so.registration = registration_options(args, common, "");
  so.fps = args.number_positive("--fps", 15.0);
  so.temporal_weight = args.number_nonnegative("--temporal-weight", so.temporal_weight);
  so.window = static_cast<int>(args.integer_in("--window", so.window, 1, 64));
  so.free_shape = args.flag("--free-shape");
  so.search_ratio = args.number_nonnegative("--search-ratio", so.search_ratio);
  so.progress = !common.quiet;
  const int sheet_every = static_cast<int>(args.integer_positive("--sheet-every", 4));
  const auto inputs = args.positionals();
  args.finish();
  if (inputs.size() < 2) throw UsageError("expected MODEL and at least one SEQUENCE (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (so.fps > 1000) throw UsageError("--fps: expected at most 1000, got " + std::to_string(so.fps));
  const std::vector<std::string> sequences(inputs.begin() + 1, inputs.end());
  const LatentModel model = LatentModel::load(inputs[0]);  // the first argument is checked first
  for (const auto& s : sequences) {
    if (!fs::exists(s)) throw InputError(s + ": no such file or folder");
    if (!fs::is_directory(s) && is_mesh_file_name(s))
      throw InputError(s + ": a mesh file, but a SEQUENCE is a folder of scans or a list file of scan paths "
                           "(one scan: baresa register)");
    sequence_frames(s);  // a sequence without frames is refused before any work
  }
  check_output_directory(*out_dir);
  const batch::Shard shard = shard_text ? batch::parse_shard(*shard_text, "--shard") : batch::shard_from_environment();
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  json results = json::array();
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    if (!shard.owns(i)) continue;
    // One sequence: DIR holds its frames; several: DIR/<name>/ each (claimed, like batches).
    const bool several = sequences.size() > 1;
    const std::string name = fs::path(sequences[i]).stem().string();
    const std::string out = several ? (fs::path(*out_dir) / name).string() : *out_dir;
    if (several) fs::create_directories(*out_dir);
    std::string holder;
    const std::optional<batch::Claim> claim =
        several ? batch::Claim::acquire((fs::path(*out_dir) / (name + ".claim")).string(), &holder) : std::nullopt;
    if (several && !claim) {
      if (!common.json) std::printf("%s: skipped (claimed by %s)\n", sequences[i].c_str(), holder.c_str());
      continue;
    }
    const Outcome o = run_sequence(model, context, sequences[i], out, so, inputs[0], !no_png, sheet_every);
    results.push_back({{"sequence", sequences[i]}, {"out", out}, {"frames", o.frames}, {"resumed", o.resumed},
                       {"registered", o.registered}, {"bridged", o.bridged}, {"seconds", o.seconds}});
    if (!common.json)
      std::printf("%s: %d frames (%d resumed, %d registered, %d bridged) in %.1f s -> %s\n", sequences[i].c_str(),
                  o.frames, o.resumed, o.registered, o.bridged, o.seconds, out.c_str());
  }
  if (common.json) std::cout << json{{"sequences", results}, {"device", context.device}}.dump(2) << "\n";
  return 0;
}

const CommandRegistration reg(
    {"register-sequence", "a sequence of scans (a 4D capture) as one latent path",
     "usage: baresa register-sequence MODEL SEQUENCE... --out DIR [--fps F] [--temporal-weight TAU]\n"
     "                       [--window W] [--free-shape] [--search-ratio R] [--sheet-every K]\n"
     "                       [--schedule NAME|FILE] [--align none|rigid|similarity] [--truncate|--dense]\n"
     "                       [--shard I/N] [--no-png] [--json]\n\n"
     "Registers the frames of each SEQUENCE (a folder: its .obj/.ply files in name order but\n"
     "*_registration.*; or a list file, one scan path per line, relative to the list) as one latent\n"
     "path alpha_0..alpha_{T-1}: every frame's code fits its scan (the data term of register's last\n"
     "stage), consecutive codes are tied by the metric's path energy, mu * E(alpha_k, alpha_{k+1})\n"
     "with mu = TAU * (fps / 15)^2, and one shape code serves the whole sequence. The first frame is\n"
     "registered like `register`; every later one starts from the previous code extrapolated by the\n"
     "last step and is searched like `register` only when its fit is worse than R times the median\n"
     "so far; the last W frames are solved jointly, and a frame leaving that window is final. A\n"
     "missing or unreadable frame is reported and bridged: its code is the path energy's choice\n"
     "between its neighbours.\n\n"
     "  --out DIR        DIR/frame_0000/.. as `register` writes one scan (a bridged frame: code.npy,\n"
     "                   registered.obj, result.json with status bridged), each result.json with a\n"
     "                   \"sequence\" entry; DIR/codes.npy (T, n + m), DIR/summary.json and summary.csv\n"
     "                   (per frame: data term, energy to the previous frame, seconds, searched),\n"
     "                   DIR/contact_sheet.png; several sequences: DIR/<name>/ each\n"
     "  --fps F          frames per second of the capture (default 15)\n"
     "  --temporal-weight TAU  weight of the path energy at 15 fps (default 10; 0: frames tied\n"
     "                   only by their warm starts)\n"
     "  --window W       frames solved jointly, 1..64 (default 4)\n"
     "  --free-shape     every frame its own shape code\n"
     "  --search-ratio R global search of a frame whose data term exceeds R x the median (default 2;\n"
     "                   0: never)\n"
     "  --sheet-every K  every K-th frame on the contact sheet (default 4)\n" +
         registration_options_help("") +
         "  --shard I/N      several sequences: only sequence i with i % N == I (default: SLURM_ARRAY_TASK_ID\n"
         "                   / SLURM_ARRAY_TASK_COUNT when set, else all)\n"
         "  --no-png         no compare.png or contact_sheet.png\n"
         "Resumes: DIR/batch.json records the model's fingerprint (another model is refused); frames\n"
         "whose result.json exists are final and are not solved again, the run goes on after them.\n"
         "--json: sequences [{sequence, out, frames, resumed, registered, bridged, seconds}], device.\n",
     run_register_sequence});

}  // namespace
}  // namespace baresa::cli
