#include <baresa/core/output_folder.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/unfinished_outputs.hpp>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <system_error>
#include <unistd.h>

namespace baresa {

namespace fs = std::filesystem;

namespace {

// Removes "<parent>/.<name>.partial-<pid>" folders whose process no longer exists: a run that
// was killed (SIGINT, SIGTERM, SIGKILL) never reached its destructor. A folder of a live
// process (another run writing the same DIR) is left alone; kill(pid, 0) failing with ESRCH
// is the one proof that nobody owns it.
void remove_stale_staging(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + ".partial-";
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.size() <= prefix.size() || f.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = f.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(digits);
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

}  // namespace

OutputFolder::OutputFolder(std::string dir, bool overwrite, const std::string& overwrite_option)
    : dir_(std::move(dir)) {
  check_output_directory(dir_);
  std::error_code ec;
  fs::path target(dir_);
  if (fs::is_symlink(target, ec)) {  // a link to a folder: the folder is replaced, the link stays
    target = fs::canonical(target, ec);
    if (ec) throw InputError(dir_ + ": " + ec.message());
  }
  ec.clear();
  target = fs::absolute(target, ec).lexically_normal();  // "out/", "./out", "." name folders
  if (ec) throw InputError(dir_ + ": " + ec.message());
  while (target.has_filename() == false && target.has_parent_path() && target != target.parent_path())
    target = target.parent_path();  // "out/" names "out"
  target_ = target.string();
  if (fs::is_directory(target, ec) && !fs::is_empty(target, ec) && !overwrite)
    throw InputError(dir_ + ": folder exists and is not empty (" + overwrite_option + " replaces its contents)");
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // The outermost missing ancestor, so a failure removes exactly what was created.
  for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    created_ = p.string();
    if (p == p.parent_path()) break;
  }
  fs::create_directories(parent, ec);
  if (ec) throw InputError(dir_ + ": cannot create " + parent.string() + ": " + ec.message());
  remove_stale_staging(parent, target.filename().string());
  staging_ = (parent / ("." + target.filename().string() + ".partial-" + std::to_string(::getpid()))).string();
  fs::remove_all(staging_, ec);
  track_unfinished_folder(staging_, created_);  // before it exists: an interrupt now removes it too
  if (!fs::create_directory(staging_, ec) || ec) {
    release_unfinished_folder(staging_);
    throw InputError(dir_ + ": cannot create a folder beside it: " + ec.message());
  }
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (!created_.empty()) fs::remove_all(created_, ec);
  release_unfinished_folder(staging_);
}

std::string OutputFolder::file(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void OutputFolder::commit() {
  without_removal([this] { put_in_place(); });
  release_unfinished_folder(staging_);
  committed_ = true;
}

void OutputFolder::put_in_place() {
  std::error_code ec;
  const fs::path target(target_);
  if (fs::exists(target, ec)) {
    // Empty: removed; not empty (overwrite was given): moved aside, replaced, then deleted.
    const fs::path old = target.parent_path() / ("." + target.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::rename(target, old, ec);
    if (ec) throw InputError(dir_ + ": cannot replace: " + ec.message());
    fs::rename(staging_, target, ec);
    if (ec) {
      std::error_code back;
      fs::rename(old, target, back);
      throw InputError(dir_ + ": cannot replace: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging_, target, ec);
    if (ec) throw InputError(dir_ + ": cannot create: " + ec.message());
  }
}

}  // namespace baresa
