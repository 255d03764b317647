#include <atomic>
#include <baresa/core/progress.hpp>
#include <cstdio>

namespace baresa {
namespace {
std::atomic<bool> enabled{true};
}

void set_progress_enabled(bool e) { enabled = e; }
bool progress_enabled() { return enabled; }

void progress(const std::string& line) {
  if (!enabled) return;
  const std::string text = "baresa: " + line + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace baresa
