#pragma once
// What `register` writes for one scan, and its batches (shared by register, transfer, demo).
//
// One registration folder: registered.obj (template connectivity, scan frame), code.npy,
// path_00.obj.. (scan frame), compare.png (scan | registration coloured by its distance to
// the scan, mm), result.json (the library's registration report plus scan, model, files;
// written last, so a folder with a result.json is complete).
#include <baresa/batch/batch.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_input.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa::cli {

// `extra` keys are added to result.json (e.g. a sequence frame's figures).
nlohmann::json write_registration(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                                  const RegistrationOptions& options, const LatentContext& context,
                                  const Mesh& scan, const std::string& scan_path, const std::string& model_path,
                                  bool png, const nlohmann::json& extra = nlohmann::json::object());

// Scans of a batch: files, or every .obj/.ply in folders but *_registration.* (ground truth).
std::vector<batch::Item> collect_scans(const std::vector<std::string>& inputs);

struct BatchOutcome {
  std::string name;
  std::string status;  // "done", "skipped (finished)", "skipped (claimed by ...)", "failed"
  std::string reason;  // why it failed (the library's message, which names the file)
  std::optional<nlohmann::json> result;
};
// One job of a batch in out_dir (batch/batch.hpp): claimed, registered, written to
// out_dir/<name>/ through a staging folder; a failure is recorded in out_dir/<name>.failed.
BatchOutcome register_one(const LatentModel& model, const LatentContext& context, const batch::Item& item,
                          const std::string& out_dir, const RegistrationOptions& options,
                          const std::string& model_path, bool png);

// Reads every scan of `items` that `shard` owns and that has no result yet (read_scan), before
// any registration, so an unreadable scan is told at once rather than when the batch reaches
// it: each is recorded as failed in out_dir (as register_one would) and returned.
std::vector<BatchOutcome> check_scans(const LatentModel& model, const std::vector<batch::Item>& items,
                                      const batch::Shard& shard, const std::string& out_dir,
                                      PreAlignment alignment);

// summary.csv and summary.json over every item (atomic): status done/failed/running/pending
// with the reason of failures and each done scan's figures.
nlohmann::json write_summary(const std::string& out_dir, const std::vector<batch::Item>& items);

std::string strip_name(int i, const char* prefix, const char* ext);  // prefix_000.ext

}  // namespace baresa::cli
