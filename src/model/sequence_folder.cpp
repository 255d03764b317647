#include <baresa/model/sequence_folder.hpp>

#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/registration_folder.hpp>
#include <baresa/model/sequence_sheet.hpp>
#include <baresa/render/image.hpp>
#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

namespace baresa {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One frame's folder, written in "DIR/.frame_0007.partial-<pid>" and renamed onto
// DIR/frame_0007 by commit() (a folder there without result.json, left by a killed run, is
// replaced); destroyed without commit() it removes the staging folder.
class FrameStaging {
 public:
  FrameStaging(const fs::path& target, const SequenceFolderOptions& options)
      : target_(target),
        staging_(target.parent_path() / ("." + target.filename().string() + ".partial-" + std::to_string(::getpid()))),
        options_(options) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    fs::create_directories(staging_, ec);
    if (ec) throw InputError(staging_.string() + ": cannot create (" + ec.message() + ")");
    if (options_.staging_begins) options_.staging_begins(staging_.string());
  }
  ~FrameStaging() {
    if (!committed_) {
      std::error_code ec;
      fs::remove_all(staging_, ec);
    }
    if (options_.staging_ends) options_.staging_ends(staging_.string());
  }
  FrameStaging(const FrameStaging&) = delete;
  FrameStaging& operator=(const FrameStaging&) = delete;
  std::string staging() const { return staging_.string(); }
  void commit() {
    std::error_code ec;
    const auto renames = [&] {
      fs::remove_all(target_, ec);
      fs::rename(staging_, target_, ec);
    };
    if (options_.uninterrupted) options_.uninterrupted(renames);
    else renames();
    if (ec) throw InputError(target_.string() + ": cannot put the frame in place (" + ec.message() + ")");
    committed_ = true;
  }

 private:
  fs::path target_, staging_;
  const SequenceFolderOptions& options_;
  bool committed_ = false;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

bool is_mesh_file_name(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".obj" || ext == ".ply" || ext == ".npy";
}

std::vector<std::string> sequence_frame_files(const std::string& input) {
  if (!fs::exists(input)) throw InputError(input + ": no such file or folder");
  if (!fs::is_directory(input) && is_mesh_file_name(input))
    throw InputError(input + ": a mesh file, but a SEQUENCE is a folder of scans or a list file of scan paths "
                             "(one scan: baresa register)");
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

std::string sequence_frame_folder(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d", k);
  return name;
}

namespace {

// Resume: the frames whose result.json exists, from the first on, are final; their codes,
// alignments and summary rows.
void read_final_frames(const LatentModel& model, const std::string& out, int T, SequencePrefix& prefix,
                       std::vector<json>& rows) {
  for (int k = 0; k < T; ++k) {
    const fs::path d = fs::path(out) / sequence_frame_folder(k);
    if (!fs::exists(d / "result.json")) break;
    const std::string text = read_text(d / "result.json");
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::exception&) {
      break;  // a torn file is redone
    }
    prefix.codes.push_back(read_code((d / "code.npy").string(), model));
    prefix.scan_to_model.push_back(alignment_from_report(doc, (d / "result.json").string()));
    rows.push_back(doc.value("sequence", json::object()));
  }
}

// A bridged frame's folder (staging): its body, code and report.
void write_bridged_frame(const std::string& staging, const LatentModel& model, const SequenceFrameResult& fr,
                         const std::string& file, const std::string& model_path, const json& seq) {
  const fs::path s(staging);
  write_mesh((s / "registered.obj").string(), fr.registration.registered_in_scan_frame());
  write_code((s / "code.npy").string(), fr.registration.code);
  json doc = bridged_frame_report_json(model, fr);
  doc["scan"] = file;
  doc["model"] = model_path;
  doc["sequence"] = seq;
  doc["files"] = {"registered.obj", "code.npy", "result.json"};
  write_file_atomically((s / "result.json").string(), doc.dump(2) + "\n");
}

// The whole path and its summaries (codes.npy, summary.json, summary.csv), from every frame's
// folder (a resumed run included).
void write_sequence_summaries(const LatentModel& model, const std::string& out, int T,
                              const std::vector<json>& rows, const SequenceOptions& so) {
  std::vector<Eigen::VectorXd> codes;
  for (int k = 0; k < T; ++k)
    codes.push_back(read_code((fs::path(out) / sequence_frame_folder(k) / "code.npy").string(), model));
  write_codes((fs::path(out) / "codes.npy").string(), codes);
  Eigen::MatrixXd C(T, model.code_size());
  for (int k = 0; k < T; ++k) C.row(k) = codes[k].transpose();
  write_file_atomically((fs::path(out) / "summary.json").string(), sequence_summary_json(rows, C, so).dump(2) + "\n");
  write_file_atomically((fs::path(out) / "summary.csv").string(), sequence_summary_csv(rows));
}

// contact_sheet.png: every sheet_every-th frame's body beside its scan.
void write_contact_sheet(const LatentModel& model, const std::string& out, const std::vector<std::string>& files,
                         const std::vector<json>& rows, const SequenceOptions& so, int sheet_every) {
  const int T = static_cast<int>(files.size());
  std::vector<SheetFrame> sheet;
  for (int k = 0; k < T; k += sheet_every) {
    SheetFrame f;
    f.index = k;
    const fs::path d = fs::path(out) / sequence_frame_folder(k);
    f.registered = read_mesh((d / "registered.obj").string());
    if (rows[k].value("status", "") == "registered") {
      f.scan = read_scan(files[k], model, so.registration.alignment);
      f.metres_per_unit = json::parse(read_text(d / "result.json")).value("metres_per_scan_unit", 1.0);
    }
    sheet.push_back(std::move(f));
  }
  write_png((fs::path(out) / "contact_sheet.png").string(), sequence_contact_sheet(sheet));
}

}  // namespace

void check_sequence_folder_options(const SequenceFolderOptions& folder) {
  check_integer_at_least("sequence folder", "sheet_every", folder.sheet_every, 1);
}

SequenceFolderOutcome register_sequence_folder(const LatentModel& model, const LatentContext& context,
                                               const std::string& input, const std::string& out,
                                               const SequenceOptions& so, const SequenceFolderOptions& fo) {
  check_sequence_options(so);
  check_sequence_folder_options(fo);
  const std::vector<std::string> files = sequence_frame_files(input);
  const int T = static_cast<int>(files.size());
  batch::open_folder(out, "register-sequence", model.fingerprint(),
                     json{{"model", fo.model_path}, {"sequence", input}, {"frames", T}});
  // Resume: the frames whose result.json exists, from the first on, are final.
  SequencePrefix prefix;
  std::vector<json> rows;
  read_final_frames(model, out, T, prefix, rows);
  SequenceFolderOutcome o;
  o.frames = T;
  o.resumed = static_cast<int>(prefix.codes.size());
  if (o.resumed > 0 && so.progress)
    progress(so.label + ": " + out + ": resuming after " + std::to_string(o.resumed) + " frames");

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
    FrameStaging folder(fs::path(out) / sequence_frame_folder(fr.index), fo);
    const json seq = sequence_frame_json(fr);
    if (fr.status == "registered") {
      write_registration_folder(folder.staging(), model, fr.registration, so.registration, context, fr.scan,
                                files[fr.index], fo.model_path, fo.png, json::object({{"sequence", seq}}));
    } else {
      write_bridged_frame(folder.staging(), model, fr, files[fr.index], fo.model_path, seq);
    }
    folder.commit();
    rows.push_back(seq);
    if (fr.status == "registered") ++o.registered;
    else ++o.bridged;
  };
  if (o.resumed < T) {
    const SequenceResult r = register_sequence(model, T, read, so, &context, prefix, write_frame);
    o.seconds = r.seconds;
  }

  // The whole path and its summaries, from every frame's folder (a resumed run included).
  write_sequence_summaries(model, out, T, rows, so);
  if (fo.png) write_contact_sheet(model, out, files, rows, so, fo.sheet_every);
  return o;
}

std::vector<SequenceRun> register_sequence_folders(const LatentModel& model, const LatentContext& context,
                                                   const std::vector<std::string>& inputs, const std::string& out_dir,
                                                   const batch::Shard& shard, const SequenceOptions& options,
                                                   const SequenceFolderOptions& folder,
                                                   const std::function<void(const SequenceRun&)>& on_run) {
  namespace fs = std::filesystem;
  check_sequence_options(options);  // before any folder is made or claimed
  check_sequence_folder_options(folder);
  const bool several = inputs.size() > 1;
  std::vector<SequenceRun> runs;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (!shard.owns(i)) continue;
    SequenceRun run;
    run.sequence = inputs[i];
    const std::string name = fs::path(inputs[i]).stem().string();
    run.out = several ? (fs::path(out_dir) / name).string() : out_dir;
    if (several) fs::create_directories(out_dir);
    std::string holder;
    const std::optional<batch::Claim> claim =
        several ? batch::Claim::acquire((fs::path(out_dir) / (name + ".claim")).string(), &holder) : std::nullopt;
    if (several && !claim) run.claimed_by = holder;
    else run.outcome = register_sequence_folder(model, context, inputs[i], run.out, options, folder);
    if (on_run) on_run(run);
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace baresa
