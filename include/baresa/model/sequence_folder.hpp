#pragma once
// A registered sequence's folder (what `baresa register-sequence` writes, and Python the same):
//
//   DIR/batch.json           the model's fingerprint (baresa/batch/batch.hpp): another model is refused
//   DIR/frame_0000/..        every frame as `register` writes one scan (registration_folder.hpp),
//                            its result.json with a "sequence" entry (sequence_frame_json); a
//                            bridged frame: registered.obj, code.npy, result.json (status bridged)
//   DIR/codes.npy            (T, n + m), the whole path
//   DIR/summary.json, summary.csv  per frame figures (sequence_summary_json / _csv)
//   DIR/contact_sheet.png    every sheet_every-th frame (sequence_sheet.hpp), with png
//
// Each frame folder is written in a staging folder beside it and renamed into place when
// complete (result.json last); a run that is killed leaves the frames before it done, and the
// next run resumes after them: frames whose result.json exists are final and not solved again.
#include <baresa/batch/batch.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

// .obj, .ply or .npy, in any case: what names a mesh, not a frame list.
bool is_mesh_file_name(const std::string& path);

// The frames of a sequence: a folder's .obj/.ply files in name order (but *_registration.*),
// or a list file, one path per line (relative to the list's folder; blank lines and lines
// starting with # skipped). A listed file that does not exist is a missing frame. Throws
// InputError for a mesh file (a SEQUENCE is a folder or a list), a binary list, no frames.
std::vector<std::string> sequence_frame_files(const std::string& input);

// "frame_0007": the folder of frame k.
std::string sequence_frame_folder(int k);

struct SequenceFolderOptions {
  std::string model_path;  // as result.json names the model
  bool png = true;         // compare.png per frame and the contact sheet
  int sheet_every = 4;     // every K-th frame on the contact sheet
  // Told of each frame's staging folder while it is written (e.g. to remove it when the process
  // is interrupted): staging_begins(path) after it is created, staging_ends(path) once it is
  // renamed into place or removed. Either may be empty.
  std::function<void(const std::string&)> staging_begins, staging_ends;
  // Runs the renames that put a finished frame in place (e.g. with interrupts held off, so they
  // are never cut in half); empty: runs them directly.
  std::function<void(const std::function<void()>&)> uninterrupted;
};

struct SequenceFolderOutcome {
  int frames = 0, registered = 0, bridged = 0, resumed = 0;
  double seconds = 0;  // the registration (register_sequence's seconds; 0 when every frame was done)
};

// The folder options' ranges, as an InputError "sequence folder: NAME must be ..., got V":
// sheet_every >= 1 (register_sequence_folder and register_sequence_folders check it first).
void check_sequence_folder_options(const SequenceFolderOptions& folder);

// Registers the frames of `input` (sequence_frame_files) into `out` as above, resuming after
// the frames already there. Frames are read with read_scan (units checked against the model).
SequenceFolderOutcome register_sequence_folder(const LatentModel& model, const LatentContext& context,
                                               const std::string& input, const std::string& out,
                                               const SequenceOptions& options,
                                               const SequenceFolderOptions& folder = {});

struct SequenceRun {
  std::string sequence;          // the input
  std::string out;               // its folder
  std::optional<std::string> claimed_by;  // skipped: the holder of its claim ("host pid N")
  SequenceFolderOutcome outcome;
};

// Sequences into one folder: one sequence into `out_dir` itself; several into out_dir/<name>/
// each (<name>: the input's file name without extension), each claimed like a batch's jobs
// (out_dir/<name>.claim, batch::Claim; a sequence another live process holds is skipped). Only
// the sequences `shard` owns (by index) are run; `on_run` hears each as it ends.
std::vector<SequenceRun> register_sequence_folders(const LatentModel& model, const LatentContext& context,
                                                   const std::vector<std::string>& inputs, const std::string& out_dir,
                                                   const batch::Shard& shard, const SequenceOptions& options,
                                                   const SequenceFolderOptions& folder = {},
                                                   const std::function<void(const SequenceRun&)>& on_run = {});

}  // namespace baresa
