#include "cli/interrupt.hpp"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <pthread.h>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

namespace baresa::cli {

namespace {

namespace fs = std::filesystem;

struct Tracked {
  std::mutex mutex;
  std::vector<std::pair<std::string, std::string>> folders;  // staging, created parent
};

Tracked& tracked() {
  static Tracked* t = new Tracked;  // never destroyed: the watcher may outlive main's statics
  return *t;
}

[[noreturn]] void clean_up_and_exit(const std::string& command, int sig) {
  Tracked& t = tracked();
  std::lock_guard<std::mutex> lock(t.mutex);  // no folder is tracked or released meanwhile
  std::string removed;
  std::error_code ec;
  // Twice, a moment apart: the working thread keeps running until _exit and may have been
  // creating a subfolder of the staging folder at the instant of the first removal.
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [staging, created] : t.folders) {
      fs::remove_all(staging, ec);
      if (!created.empty()) fs::remove_all(created, ec);
      if (pass == 0) removed += (removed.empty() ? "" : ", ") + staging;
    }
    if (pass == 0 && !t.folders.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  std::cerr << "baresa " << command << ": interrupted by " << (sig == SIGINT ? "SIGINT" : "SIGTERM")
            << (removed.empty() ? std::string("; no unfinished output to remove") : "; removed the unfinished output " + removed)
            << "\n"
            << std::flush;
  std::_Exit(128 + sig);
}

}  // namespace

void watch_interrupts(const std::string& command) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;  // signals keep their default action
  std::thread([set, command]() {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    clean_up_and_exit(command, sig);
  }).detach();
}

void track_staging_folder(const std::string& staging, const std::string& created) {
  Tracked& t = tracked();
  std::lock_guard<std::mutex> lock(t.mutex);
  t.folders.emplace_back(staging, created);
}

void release_staging_folder(const std::string& staging) {
  Tracked& t = tracked();
  std::lock_guard<std::mutex> lock(t.mutex);
  for (auto it = t.folders.begin(); it != t.folders.end(); ++it)
    if (it->first == staging) {
      t.folders.erase(it);
      return;
    }
}

}  // namespace baresa::cli

namespace baresa::cli {

void without_interrupts(const std::function<void()>& step) {
  std::lock_guard<std::mutex> lock(tracked().mutex);
  step();
}

}  // namespace baresa::cli
