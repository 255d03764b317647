#include "cli/interrupt.hpp"

#include <baresa/core/unfinished_outputs.hpp>
#include <csignal>
#include <iostream>
#include <pthread.h>
#include <thread>

namespace baresa::cli {

namespace {

[[noreturn]] void clean_up_and_exit(const std::string& command, int sig) {
  std::string removed;
  for (const auto& staging : remove_unfinished_outputs()) removed += (removed.empty() ? "" : ", ") + staging;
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

}  // namespace baresa::cli
