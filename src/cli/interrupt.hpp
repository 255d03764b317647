#pragma once
// Ctrl-C (SIGINT) and SIGTERM leave nothing behind: the staging folders of the output folders
// still being written (OutputFolder registers its own) are removed, one line on stderr names
// the signal and what was removed, and the process exits with 128 + the signal's number.
//
// watch_interrupts() blocks both signals in the calling thread before any other thread exists
// (threads inherit the mask, so no thread is ever interrupted inside a library call) and starts
// one thread that waits for them with sigwait(): the clean-up runs in that thread's ordinary
// context, never in a signal handler, so it may allocate, lock and remove files.
#include <functional>
#include <string>

namespace baresa::cli {

// Call once, first thing in main(); `command` names the command in the message.
void watch_interrupts(const std::string& command);

// A folder removed on an interrupt until it is released (OutputFolder: from its creation to
// commit() or destruction). `created` is the outermost parent folder the run created for it
// ("" if none), removed as well.
void track_staging_folder(const std::string& staging, const std::string& created);
void release_staging_folder(const std::string& staging);
// Runs `step` with interrupts held off (an interrupt waits until it returns): for the renames
// that put a finished folder in place, which must not be cut in half. `step` must not call
// track_staging_folder or release_staging_folder.
void without_interrupts(const std::function<void()>& step);

}  // namespace baresa::cli
