#pragma once
// Batches of independent jobs in one shared folder, for processes that may run at the same
// time on one machine or on a cluster (SLURM job arrays), may be killed, and may be run again:
//
//   DIR/batch.json        {"format": "baresa-batch", "kind": K, "fingerprint": F, ...}: what
//                         the folder's results were made with; another fingerprint is refused
//   DIR/<name>.claim      exclusive create: the job is running ("<host> <pid>"); a claim of a
//                         dead process on this host is stale and taken over
//   DIR/<name>/result.json  written last by the job: the job is done (skipped when run again)
//   DIR/<name>.failed     the reason the last attempt failed (removed when a retry succeeds)
//
// Shards: job i belongs to shard I of N when i % N == I; N processes with I = 0..N-1 split a
// batch without talking to each other (and claims keep overlapping ones apart).
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa::batch {

struct Item {
  std::string input;  // the input path
  std::string name;   // its stem: the job's folder name
};

// Files as given, and in folders every regular file whose extension (lower-cased) is one of
// `extensions` (".obj") and whose stem does not end in `skip_suffix` (when non-empty), sorted
// by path. Throws InputError when two items share a name (their folders would collide).
std::vector<Item> collect(const std::vector<std::string>& inputs, const std::vector<std::string>& extensions,
                          const std::string& skip_suffix);

struct Shard {
  int index = 0, count = 1;
  bool owns(std::size_t job) const { return static_cast<int>(job % count) == index; }
};
// "I/N" with 0 <= I < N; throws InputError naming `what` otherwise.
Shard parse_shard(const std::string& text, const std::string& what);
// SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_COUNT when both are set,
// else 0/1. Throws InputError for malformed or out-of-range values.
Shard shard_from_environment();

// An exclusive claim on one job, released (its file removed) on destruction.
class Claim {
 public:
  // Claims `path`; returns nothing and sets *holder ("host pid N", "another process") when a
  // live process holds it. A claim of a dead process (no such pid, or a zombie) on this host
  // is taken over. Throws InputError when the file cannot be created for another reason.
  static std::optional<Claim> acquire(const std::string& path, std::string* holder);
  Claim(Claim&& other) noexcept;
  Claim& operator=(Claim&&) = delete;
  ~Claim();

 private:
  explicit Claim(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// Opens DIR as a batch folder of `kind` made with `fingerprint`: creates DIR and batch.json
// (atomically, first writer wins) or checks the existing batch.json. Throws InputError when
// DIR holds other files but no batch.json (not a batch folder), or a batch.json of another
// kind or fingerprint ("DIR: a batch of another model (fingerprint X; this one is Y)").
// `about` (a JSON object; none: empty) is stored beside the fingerprint (e.g. which model).
void open_folder(const std::string& dir, const std::string& kind, const std::string& fingerprint);
void open_folder(const std::string& dir, const std::string& kind, const std::string& fingerprint,
                 const nlohmann::json& about);

// Failure records of job `name` in DIR.
void record_failure(const std::string& dir, const std::string& name, const std::string& reason);
void clear_failure(const std::string& dir, const std::string& name);
std::optional<std::string> failure(const std::string& dir, const std::string& name);

// One status per job: "done" (DIR/<name>/result.json parses), "failed" (with the reason),
// "running" (a claim exists), "pending" (none of these), "unreadable" (a result.json that
// does not parse).
struct JobStatus {
  std::string name, input, status, reason;
  std::string result_json;  // the result.json text when done
};
std::vector<JobStatus> statuses(const std::string& dir, const std::vector<Item>& items);

}  // namespace baresa::batch
