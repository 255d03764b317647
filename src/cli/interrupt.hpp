#pragma once
// Ctrl-C (SIGINT) and SIGTERM leave nothing behind: the unfinished output folders
// (core/unfinished_outputs.hpp) are removed, one line on stderr names the signal and what was
// removed, and the process exits with 128 + the signal's number.
//
// watch_interrupts() blocks both signals in the calling thread before any other thread exists
// (threads inherit the mask, so no thread is ever interrupted inside a library call) and starts
// one thread that waits for them with sigwait(): the clean-up runs in that thread's ordinary
// context, never in a signal handler, so it may allocate, lock and remove files.
#include <string>

namespace baresa::cli {

// Call once, first thing in main(); `command` names the command in the message.
void watch_interrupts(const std::string& command);

}  // namespace baresa::cli
