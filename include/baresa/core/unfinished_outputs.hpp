#pragma once
// The outputs still being written in this process (the staging folders of OutputFolder), so
// that a process stopped by a signal leaves nothing behind: its signal handling (the CLI's
// cli/interrupt.hpp, in an ordinary thread, never in a signal handler) calls
// remove_unfinished_outputs() and exits.
#include <functional>
#include <string>
#include <vector>

namespace baresa {

// A folder removed by remove_unfinished_outputs() until it is released (OutputFolder: from
// its creation to commit() or destruction). `created` is the outermost parent folder the
// run created for it ("" if none), removed as well.
void track_unfinished_folder(const std::string& staging, const std::string& created);
void release_unfinished_folder(const std::string& staging);

// Runs `step` with the removal held off (a removal waits until it returns): for the renames
// that put a finished folder in place, which must not be cut in half. `step` must not call
// track_unfinished_folder or release_unfinished_folder.
void without_removal(const std::function<void()>& step);

// Removes every tracked folder and returns the staging folders removed. For a process about
// to exit: the registry stays locked afterwards, so nothing is tracked, released or put in
// place any more. Removes twice, a moment apart: the working threads keep running until the
// process exits and may have been creating a subfolder at the instant of the first removal.
std::vector<std::string> remove_unfinished_outputs();

}  // namespace baresa
