#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace baresa {
namespace {

namespace fs = std::filesystem;

bool under_proc(const std::string& p) {
  return p.rfind("/proc/", 0) == 0 || p.rfind("/dev/fd/", 0) == 0 || p == "/dev/stdout" ||
         p == "/dev/stderr";
}

// What writing to a path means, decided before anything is created.
struct Target {
  std::string path;  // the file written or renamed over (links followed)
  enum Kind { New, Regular, InPlace } kind = New;
  unsigned mode = 0;
};

std::string why(int err) { return std::strerror(err); }

// Follows symbolic links (relative ones from their own folder) to the path that a write
// reaches; paths through /proc or /dev/fd are left to the kernel (their links name pipes and
// descriptors, not files).
Target classify(const std::string& path) {
  if (path.empty()) throw InputError("empty output path");
  std::string p = path;
  for (int hop = 0;; ++hop) {
    if (under_proc(p)) return {path, Target::InPlace, 0};
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) throw InputError(path + ": cannot write: " + why(errno));
      return {p, Target::New, 0};
    }
    if (S_ISLNK(st.st_mode)) {
      if (hop >= 40) throw InputError(path + ": too many levels of symbolic links");
      char buf[PATH_MAX];
      const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
      if (n < 0) throw InputError(path + ": cannot read symbolic link: " + why(errno));
      const std::string link(buf, static_cast<size_t>(n));
      p = link.front() == '/' ? link : (fs::path(p).parent_path() / link).string();
      continue;
    }
    if (S_ISREG(st.st_mode)) return {p, Target::Regular, static_cast<unsigned>(st.st_mode & 07777)};
    if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a file name");
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return {p, Target::InPlace, 0};
    if (S_ISBLK(st.st_mode))
      throw InputError(path + ": is a block device; refusing to write over it");
    throw InputError(path + ": is not a regular file (a socket?); refusing to write over it");
  }
}

// A FIFO without a reader would block the writer forever: probe it without blocking.
// Returns an open descriptor (kept while the real stream opens) or -1 for other kinds.
int probe_fifo(const Target& t, const std::string& path) {
  struct stat st;
  if (::stat(t.path.c_str(), &st) != 0 || !S_ISFIFO(st.st_mode)) return -1;
  const int fd = ::open(t.path.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENXIO) throw InputError(path + ": is a FIFO that nobody reads; refusing to block on it");
    throw InputError(path + ": cannot open for writing: " + why(errno));
  }
  return fd;
}

std::string folder_of(const std::string& p) {
  const fs::path parent = fs::path(p).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

AtomicFile::AtomicFile(std::string path, bool binary) : path_(std::move(path)) {
  const Target t = classify(path_);
  target_ = t.path;
  in_place_ = t.kind == Target::InPlace;
  mode_ = t.mode;
  const auto flags = binary ? std::ios::out | std::ios::binary | std::ios::trunc
                            : std::ios::out | std::ios::trunc;
  if (in_place_) {
    const int probe = probe_fifo(t, path_);
    out_.open(target_, flags);
    const int err = errno;
    if (probe >= 0) ::close(probe);
    if (!out_) throw InputError(path_ + ": cannot open for writing: " + why(err));
    return;
  }
  const std::string dir = folder_of(target_);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(path_ + ": folder " + dir + " does not exist");
  tmp_path_ = target_ + ".tmp." + std::to_string(::getpid());
  out_.open(tmp_path_, flags);
  if (!out_) throw InputError(path_ + ": cannot open for writing: " + why(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    if (!tmp_path_.empty()) std::remove(tmp_path_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  committed_ = true;
  if (!ok || out_.fail()) {
    if (!tmp_path_.empty()) std::remove(tmp_path_.c_str());
    throw InputError(path_ + ": write failed");
  }
  if (in_place_) return;
  if (mode_ != 0) ::chmod(tmp_path_.c_str(), mode_);
  if (std::rename(tmp_path_.c_str(), target_.c_str()) != 0) {
    const std::string reason = why(errno);
    std::remove(tmp_path_.c_str());
    throw InputError(path_ + ": cannot rename temporary file into place: " + reason);
  }
}

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicFile file(path);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

void check_output_file(const std::string& path) {
  const Target t = classify(path);
  if (t.kind == Target::InPlace) {
    const int probe = probe_fifo(t, path);
    if (probe >= 0) {
      ::close(probe);
      return;
    }
    if (::access(t.path.c_str(), W_OK) != 0) throw InputError(path + ": cannot write: " + why(errno));
    return;
  }
  const std::string dir = folder_of(t.path);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0)
    throw InputError(path + ": folder " + dir + " does not exist");
  if (!S_ISDIR(st.st_mode)) throw InputError(path + ": " + dir + " is not a folder");
  // A probe file tells what access() cannot (read-only mounts, /proc, root's rights).
  const std::string probe = (fs::path(dir) / (".baresa-probe." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw InputError(path + ": cannot create files in " + dir + ": " + why(errno));
  ::close(fd);
  ::unlink(probe.c_str());
  if (t.kind == Target::Regular && ::access(t.path.c_str(), W_OK) != 0 && errno == EROFS)
    throw InputError(path + ": read-only file system");
}

void check_output_directory(const std::string& dir) {
  if (dir.empty()) throw InputError("empty output folder name");
  fs::path p = fs::path(dir);
  // The nearest existing ancestor decides (stat follows links: a link to a folder is fine).
  for (;;) {
    struct stat st;
    if (::stat(p.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw InputError(dir + ": " + (p == fs::path(dir) ? std::string("exists and is not a folder")
                                                          : p.string() + " is not a folder"));
      const std::string probe = (p / (".baresa-probe." + std::to_string(::getpid()))).string();
      if (::mkdir(probe.c_str(), 0700) != 0)
        throw InputError(dir + ": cannot create folders in " + p.string() + ": " + why(errno));
      ::rmdir(probe.c_str());
      return;
    }
    if (errno != ENOENT) throw InputError(dir + ": " + why(errno));
    if (!p.has_parent_path() || p.parent_path() == p) {
      p = ".";
      continue;
    }
    p = p.parent_path();
    if (p.empty()) p = ".";
  }
}

}  // namespace baresa
