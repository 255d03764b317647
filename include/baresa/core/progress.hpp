#pragma once
// Progress of long work (stage, iteration, energy) goes to stderr as single lines prefixed
// "baresa: "; the CLI's --quiet turns it off for the whole process.
#include <string>

namespace baresa {

void set_progress_enabled(bool enabled);
bool progress_enabled();
// Prints "baresa: <line>" to stderr when enabled (thread-safe, one write per line).
void progress(const std::string& line);

}  // namespace baresa
