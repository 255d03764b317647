#include <baresa/batch/batch.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

namespace baresa::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string host_name() {
  char h[256] = {0};
  if (::gethostname(h, sizeof h - 1) != 0) return "unknown";
  return h;
}

int count_from(const std::string& text, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || errno == ERANGE || v > 1000000000L)
    throw InputError(what + ": '" + text + "' is not a count");
  return static_cast<int>(v);
}

// A process that is gone: no such pid, or a zombie nobody has reaped yet.
bool process_dead(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0) return errno == ESRCH;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(stat, line);
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<Item> collect(const std::vector<std::string>& inputs, const std::vector<std::string>& extensions,
                          const std::string& skip_suffix) {
  std::vector<Item> items;
  auto wanted = [&](const fs::path& p) {
    const std::string ext = lower(p.extension().string());
    const std::string stem = p.stem().string();
    const bool skipped = !skip_suffix.empty() && stem.size() > skip_suffix.size() &&
                         stem.compare(stem.size() - skip_suffix.size(), skip_suffix.size(), skip_suffix) == 0;
    return std::find(extensions.begin(), extensions.end(), ext) != extensions.end() && !skipped;
  };
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && wanted(e.path())) found.push_back(e.path());
      if (ec) throw InputError(in + ": cannot list: " + ec.message());
      std::sort(found.begin(), found.end());
      for (const auto& p : found) items.push_back({p.string(), p.stem().string()});
    } else {
      items.push_back({in, fs::path(in).stem().string()});
    }
  }
  std::vector<std::string> names;
  for (const auto& it : items) names.push_back(it.name);
  std::sort(names.begin(), names.end());
  const auto twin = std::adjacent_find(names.begin(), names.end());
  if (twin != names.end())
    throw InputError("two inputs share the name '" + *twin + "' (their output folders would collide)");
  return items;
}

Shard parse_shard(const std::string& text, const std::string& what) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw InputError(what + ": expected I/N (e.g. 0/4), got '" + text + "'");
  Shard s{count_from(text.substr(0, slash), what), count_from(text.substr(slash + 1), what)};
  if (s.count < 1 || s.index >= s.count) throw InputError(what + ": I/N needs 0 <= I < N, got '" + text + "'");
  return s;
}

Shard shard_from_environment() {
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (!id || !count) return {};
  int i = count_from(id, "SLURM_ARRAY_TASK_ID");
  if (const char* mn = std::getenv("SLURM_ARRAY_TASK_MIN")) i -= count_from(mn, "SLURM_ARRAY_TASK_MIN");
  const int n = count_from(count, "SLURM_ARRAY_TASK_COUNT");
  if (n < 1 || i < 0 || i >= n)
    throw InputError("SLURM_ARRAY_TASK_ID/COUNT out of range (" + std::string(id) + "/" + count + ")");
  return {i, n};
}

std::optional<Claim> Claim::acquire(const std::string& path, std::string* holder) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      const std::string text = host_name() + " " + std::to_string(::getpid()) + "\n";
      const ssize_t w = ::write(fd, text.data(), text.size());
      ::close(fd);
      if (w != static_cast<ssize_t>(text.size())) {
        ::unlink(path.c_str());
        throw InputError(path + ": cannot write claim");
      }
      return Claim(path);
    }
    if (errno != EEXIST) throw InputError(path + ": cannot create claim: " + std::strerror(errno));
    std::istringstream in(read_text(path));
    std::string host;
    long pid = 0;
    in >> host >> pid;
    if (!(host == host_name() && process_dead(pid))) {
      if (holder) *holder = host.empty() ? std::string("another process") : host + " pid " + std::to_string(pid);
      return std::nullopt;
    }
    ::unlink(path.c_str());  // stale: its process is gone
  }
  if (holder) *holder = "another process";
  return std::nullopt;
}

Claim::Claim(Claim&& other) noexcept : path_(std::move(other.path_)) { other.path_.clear(); }

Claim::~Claim() {
  if (!path_.empty()) ::unlink(path_.c_str());
}

void open_folder(const std::string& dir, const std::string& kind, const std::string& fingerprint) {
  open_folder(dir, kind, fingerprint, json::object());
}

void open_folder(const std::string& dir, const std::string& kind, const std::string& fingerprint,
                 const json& about) {
  const fs::path d(dir);
  const fs::path manifest = d / "batch.json";
  std::error_code ec;
  if (fs::exists(d, ec) && !fs::is_directory(d, ec)) throw InputError(dir + ": exists and is not a folder");
  if (fs::is_directory(d, ec) && !fs::exists(manifest, ec) && !fs::is_empty(d, ec))
    throw InputError(dir + ": not a batch folder (it holds files but no batch.json); use an empty or new folder");
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d)) throw InputError(dir + ": cannot create the folder" + (ec ? ": " + ec.message() : ""));
  json want = about.is_object() ? about : json::object();
  want["format"] = "baresa-batch";
  want["kind"] = kind;
  want["fingerprint"] = fingerprint;
  if (!fs::exists(manifest, ec)) {
    // First writer wins: the content goes to a private file that is hard-linked into place
    // (link() fails when batch.json exists), so a reader never sees half a manifest.
    const std::string tmp = manifest.string() + ".new-" + std::to_string(::getpid());
    write_file_atomically(tmp, want.dump(2) + "\n");
    const int rc = ::link(tmp.c_str(), manifest.c_str());
    const int err = errno;
    ::unlink(tmp.c_str());
    if (rc == 0) return;
    if (err != EEXIST) throw InputError(manifest.string() + ": cannot create: " + std::strerror(err));
  }
  const json have = json::parse(read_text(manifest), nullptr, false);
  if (!have.is_object() || have.value("format", "") != "baresa-batch")
    throw InputError(manifest.string() + ": not a baresa batch manifest");
  if (have.value("kind", "") != kind)
    throw InputError(dir + ": a batch of '" + have.value("kind", "") + "', not '" + kind + "'");
  if (have.value("fingerprint", "") != fingerprint) {
    std::string what = have.contains("model") && have["model"].is_string() ? " (" + have["model"].get<std::string>() + ")" : "";
    throw InputError(dir + ": a batch of another model" + what + ", fingerprint " + have.value("fingerprint", "?") +
                     "; this model's is " + fingerprint + " (use another folder)");
  }
}

void record_failure(const std::string& dir, const std::string& name, const std::string& reason) {
  write_file_atomically((fs::path(dir) / (name + ".failed")).string(), reason + "\n");
}

void clear_failure(const std::string& dir, const std::string& name) {
  std::error_code ec;
  fs::remove(fs::path(dir) / (name + ".failed"), ec);
}

std::optional<std::string> failure(const std::string& dir, const std::string& name) {
  const fs::path p = fs::path(dir) / (name + ".failed");
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  std::string text = read_text(p);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

std::vector<JobStatus> statuses(const std::string& dir, const std::vector<Item>& items) {
  std::vector<JobStatus> out;
  for (const auto& it : items) {
    JobStatus s{it.name, it.input, "pending", "", ""};
    const fs::path result = fs::path(dir) / it.name / "result.json";
    std::error_code ec;
    if (fs::exists(result, ec)) {
      s.result_json = read_text(result);
      s.status = json::parse(s.result_json, nullptr, false).is_discarded() ? "unreadable" : "done";
      if (s.status != "done") s.result_json.clear();
    } else if (fs::exists(fs::path(dir) / (it.name + ".claim"), ec)) {
      s.status = "running";
    } else if (auto why = failure(dir, it.name)) {
      s.status = "failed";
      s.reason = *why;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace baresa::batch
