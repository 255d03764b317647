#pragma once
// What a registration writes for one scan, and batches of them in one folder (the CLI's
// register, transfer, demo; the Python module).
//
// One registration folder: registered.obj (template connectivity, scan frame), code.npy,
// refined.obj (with a refinement), path_00.obj.. (scan frame), compare.png (scan |
// registration coloured by its distance to the scan, mm), result.json (the registration
// report, model/latent_reports.hpp, plus scan, model, files; written last, so a folder with a
// result.json is complete).
#include <baresa/batch/batch.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

// Writes the files above into the existing folder `dir` and returns result.json's object (the
// file holds its dump(2) and a line break). `extra` (a JSON object) adds keys to result.json
// (e.g. a sequence frame's figures).
nlohmann::json write_registration_folder(const std::string& dir, const LatentModel& model,
                                         const RegistrationResult& result, const RegistrationOptions& options,
                                         const LatentContext& context, const Mesh& scan,
                                         const std::string& scan_path, const std::string& model_path, bool png,
                                         const nlohmann::json& extra = nlohmann::json::object());

// Scans of a batch: files, or every .obj/.ply in folders but *_registration.* (ground truth).
std::vector<batch::Item> collect_scans(const std::vector<std::string>& inputs);

struct BatchOutcome {
  std::string name;
  std::string status;  // "done", "skipped (finished)", "skipped (claimed by ...)", "failed"
  std::string reason;  // why it failed (the library's message, which names the file)
  std::optional<nlohmann::json> result;  // result.json's object when done
};

// One job of a batch in out_dir (batch/batch.hpp): claimed, registered, written to
// out_dir/<name>/ through a staging folder; a failure is recorded in out_dir/<name>.failed.
BatchOutcome register_batch_item(const LatentModel& model, const LatentContext& context, const batch::Item& item,
                                 const std::string& out_dir, const RegistrationOptions& options,
                                 const std::string& model_path, bool png);

// Reads every scan of `items` that `shard` owns and that has no result yet (read_scan), before
// any registration, so an unreadable scan is told at once rather than when the batch reaches
// it: each is recorded as failed in out_dir (as register_batch_item would) and returned.
std::vector<BatchOutcome> check_batch_scans(const LatentModel& model, const std::vector<batch::Item>& items,
                                            const batch::Shard& shard, const std::string& out_dir,
                                            PreAlignment alignment);

// out_dir/summary.csv and summary.json over every item (atomic), and summary.json's object:
// {scans, done, failed, rows}. A row's status is done, failed, running, pending, or
// unreadable (a result.json that does not parse; its reason says why); "failed" counts the
// rows that did not finish for a reason (failed and unreadable), so done + failed + the
// running and pending rows = scans. Each done row carries the scan's figures.
nlohmann::json write_batch_summary(const std::string& out_dir, const std::vector<batch::Item>& items);

struct BatchRun {
  int done = 0, skipped = 0, failed = 0;  // this run's scans (of its shard)
  double seconds = 0.0;       // the registrations' (after the context was made)
  std::string device;         // the registrations' device
  nlohmann::json summary;    // write_batch_summary's, over every item
};

// A batch in out_dir: opens the folder (batch::open_folder, kind "register", the model's
// fingerprint; another model's batch is refused), checks every scan of the shard
// (check_batch_scans), registers the rest one by one (register_batch_item) and writes the
// summary. `on_outcome` hears each scan's outcome as it is known (the unreadable ones first).
BatchRun register_batch(const LatentModel& model, const std::vector<batch::Item>& items, const batch::Shard& shard,
                        const std::string& out_dir, const RegistrationOptions& options,
                        const std::string& model_path, bool png,
                        const std::function<void(const BatchOutcome&)>& on_outcome = {});

// "prefix_000.ext": the numbered files of a folder (frame_000.obj, body_007.obj).
std::string numbered_file_name(int i, const char* prefix, const char* ext);

}  // namespace baresa
