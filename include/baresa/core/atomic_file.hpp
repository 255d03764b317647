#pragma once
// Writes a file atomically: content goes to "<path>.tmp.<pid>" beside the target, which is
// renamed over the target on commit(); a writer destroyed without commit() removes it.
#include <fstream>
#include <string>

namespace baresa {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path, bool binary = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks the stream, renames; throws InputError naming the path on failure.
  void commit();

 private:
  std::string path_;
  std::string tmp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Whole-file convenience.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace baresa
