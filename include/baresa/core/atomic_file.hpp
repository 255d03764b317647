#pragma once
// Output files that never destroy what is not theirs.
//
// AtomicFile writes a regular file atomically: content goes to "<target>.tmp.<pid>" beside the
// target, which is renamed over the target on commit(); a writer destroyed without commit()
// removes it. The target is the path with its symbolic links followed, so writing through
// "link.png" updates the file the link points to and keeps the link. Only a regular file or a
// new path is ever replaced by rename:
//  * a character device or a FIFO (/dev/null, a named pipe with a reader) is written in place,
//    and so is anything reached through /proc or /dev/fd (/dev/stdout);
//  * a directory, a block device, a socket, or a FIFO that nobody reads is refused with an
//    InputError naming the path (nothing is created or changed).
// A replaced regular file keeps its permission bits.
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
  // Whether the output goes straight to its target (a device, a FIFO) instead of a
  // temporary file renamed into place.
  bool in_place() const { return in_place_; }

 private:
  std::string path_;      // as given, for messages
  std::string target_;    // symbolic links followed
  std::string tmp_path_;  // empty when writing in place
  std::ofstream out_;
  bool in_place_ = false;
  bool committed_ = false;
  unsigned mode_ = 0;  // permission bits to keep (0: the default for a new file)
};

// Whole-file convenience.
void write_file_atomically(const std::string& path, const std::string& content);

// Up-front checks, so a command can refuse before it starts work (and leave nothing behind):
// throw InputError naming the path, change nothing on disk.
// A file PATH can be written: its folder exists and accepts a new file (checked by creating
// and removing a probe file there), and PATH is not a directory, a block device, a socket or
// a FIFO without a reader.
void check_output_file(const std::string& path);
// A folder DIR can hold the outputs: it is a writable directory, or it does not exist and its
// nearest existing ancestor is a writable directory (nothing is created). Throws when DIR or
// an ancestor is a file.
void check_output_directory(const std::string& dir);

}  // namespace baresa
