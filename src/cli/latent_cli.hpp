#pragma once
// Pieces shared by the latent-model subcommands (register, interpolate, transfer, demo):
// parsing the retrieval options, reading codes, writing a registration folder (result.json
// last, so a folder with a result.json is complete), and batches of scans with claims.
#include <baresa/core/mesh.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.hpp"

namespace baresa::cli {

// --schedule, --points, --align, --truncate (and the device from common options).
RegistrationOptions registration_options(Args& args, const CommonOptions& common);

// A code file: (n+m,) or (1, n+m) .npy; throws InputError naming the file otherwise.
Eigen::VectorXd read_code(const std::string& path, const LatentModel& model);
// (K, n+m) .npy of codes.
std::vector<Eigen::VectorXd> read_codes(const std::string& path, const LatentModel& model);
void write_code(const std::string& path, const Eigen::VectorXd& code);
void write_codes(const std::string& path, const std::vector<Eigen::VectorXd>& codes);

// What a path argument holds: a code (.npy or a folder with code.npy) or a mesh file.
bool is_code_path(const std::string& path);
Eigen::VectorXd code_from_path(const std::string& path, const LatentModel& model);

// Writes registered.obj, code.npy, path_XX.obj, compare.png (unless !png) and result.json
// (last) into dir; returns result.json's content.
nlohmann::json write_registration(const std::string& dir, const LatentModel& model,
                                  const RegistrationResult& r, const Mesh& scan, const std::string& scan_path,
                                  const std::string& model_path, bool png);

// A batch: every scan gets DIR/<stem>/ (claimed by exclusive create of DIR/<stem>.claim,
// skipped when its result.json exists or another live process holds the claim).
struct BatchItem {
  std::string scan;  // input path
  std::string name;  // stem, the sub-folder name
};
struct BatchOutcome {
  std::string name;
  std::string status;  // "done", "skipped (finished)", "skipped (claimed by ...)", "failed: ..."
  std::optional<nlohmann::json> result;
};
// Scans from arguments: files, or every .obj/.ply in folders (not *_registration.*), sorted.
std::vector<BatchItem> collect_scans(const std::vector<std::string>& inputs);
// --shard I/N, else SLURM_ARRAY_TASK_ID (- SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_COUNT,
// else 0/1. Throws UsageError for a malformed shard.
std::pair<int, int> shard_from(const std::optional<std::string>& shard);
BatchOutcome register_one(const LatentModel& model, const LatentContext& context, const BatchItem& item,
                          const std::string& out_dir, const RegistrationOptions& options,
                          const std::string& model_path, bool png);
// summary.csv and summary.json over every item with a result.json (atomic).
nlohmann::json write_summary(const std::string& out_dir, const std::vector<BatchItem>& items);

std::string strip_name(int i, const char* prefix, const char* ext);  // prefix_000.ext

}  // namespace baresa::cli
