#include <baresa/core/unfinished_outputs.hpp>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>
#include <utility>

namespace baresa {

namespace {

namespace fs = std::filesystem;

struct Tracked {
  std::mutex mutex;
  std::vector<std::pair<std::string, std::string>> folders;  // staging, created parent
};

Tracked& tracked() {
  static Tracked* t = new Tracked;  // never destroyed: a signal thread may outlive main's statics
  return *t;
}

}  // namespace

void track_unfinished_folder(const std::string& staging, const std::string& created) {
  Tracked& t = tracked();
  std::lock_guard<std::mutex> lock(t.mutex);
  t.folders.emplace_back(staging, created);
}

void release_unfinished_folder(const std::string& staging) {
  Tracked& t = tracked();
  std::lock_guard<std::mutex> lock(t.mutex);
  for (auto it = t.folders.begin(); it != t.folders.end(); ++it)
    if (it->first == staging) {
      t.folders.erase(it);
      return;
    }
}

void without_removal(const std::function<void()>& step) {
  std::lock_guard<std::mutex> lock(tracked().mutex);
  step();
}

std::vector<std::string> remove_unfinished_outputs() {
  Tracked& t = tracked();
  t.mutex.lock();  // never unlocked: the process exits next
  std::vector<std::string> removed;
  std::error_code ec;
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [staging, created] : t.folders) {
      fs::remove_all(staging, ec);
      if (!created.empty()) fs::remove_all(created, ec);
      if (pass == 0) removed.push_back(staging);
    }
    if (pass == 0 && !t.folders.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  return removed;
}

}  // namespace baresa
