#pragma once
// An output folder written all or nothing: the one contract of every function that writes a
// folder (registration, path and synthetic-data folders, models, the CLI's commands).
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
//  * Interrupted (core/unfinished_outputs.hpp: a front-end that catches SIGINT and SIGTERM
//    calls remove_unfinished_outputs()): the same folders are removed before the process
//    exits; commit()'s renames are never cut in half.
#include <string>

namespace baresa {

class OutputFolder {
 public:
  // A non-empty DIR is refused (InputError) unless `overwrite`; the message names the
  // caller's setting `overwrite_option` ("--overwrite" on the CLI).
  OutputFolder(std::string dir, bool overwrite, const std::string& overwrite_option = "overwrite");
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


}  // namespace baresa
