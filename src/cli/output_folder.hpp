#pragma once
// A command's output folder, written all or nothing: the one contract of every command that
// writes a folder (register, interpolate, extrapolate, transfer, generate, train, model
// import, demo, eval).
//  * Checked when constructed, before any work: DIR must be creatable
//    (check_output_directory), and an existing DIR that holds anything is refused unless
//    `overwrite` is set (so a rerun never leaves an old run's frame_004.obj beside the new
//    frames, and never silently replaces a model).
//  * Files are written into a staging folder beside DIR, "<parent>/.<name>.partial-<pid>";
//    commit() puts it in DIR's place (the old content, with overwrite, is removed only then).
//  * Staging folders of the same DIR left by runs that were killed (their process no longer
//    exists) are removed when the next run claims DIR.
//  * Destroyed without commit() (an error, an exception): the staging folder and any parent
//    folders it had to create are removed, so a failed run leaves nothing behind.
//  * Interrupted (SIGINT, SIGTERM; cli/interrupt.hpp): the same folders are removed before the
//    process exits; commit()'s renames are never cut in half.
#include <string>

namespace baresa::cli {

class OutputFolder {
 public:
  OutputFolder(std::string dir, bool overwrite);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where to write: the staging folder (until commit) and a file in it.
  const std::string& staging() const { return staging_; }
  std::string file(const std::string& name) const;
  // The folder the user named.
  const std::string& dir() const { return dir_; }
  void commit();

 private:
  void put_in_place();    // the renames of commit()
  std::string dir_;       // as given
  std::string target_;    // DIR with a symbolic link to a folder followed
  std::string staging_;
  std::string created_;   // the outermost parent folder this object created ("" if none)
  bool committed_ = false;
};

// The usage line every command with an output folder shares.
inline const char* overwrite_help() {
  return "  --overwrite      replace the contents of a non-empty --out folder (default: refuse it)\n";
}

}  // namespace baresa::cli
