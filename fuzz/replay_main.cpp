// fuzz_replay: runs fuzz targets over committed inputs in the normal build (no clang, no
// libFuzzer). Every fuzz/fuzz_*.cpp is compiled in with its LLVMFuzzerTestOneInput renamed
// to baresa_fuzz_<name> (CMake), listed in fuzz_registry.inc.
//   fuzz_replay TARGET PATH...   every file under each PATH (folders recursively, sorted)
// A finding aborts, as under libFuzzer; the input being replayed is printed first. Exit 2 when
// no input was found (an empty corpus would pass vacuously), 0 when all ran.
#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#define BARESA_FUZZ_TARGET(name) extern "C" int baresa_fuzz_##name(const std::uint8_t*, std::size_t);
#include "fuzz_registry.inc"
#undef BARESA_FUZZ_TARGET

namespace {

struct Target {
  const char* name;
  int (*entry)(const std::uint8_t*, std::size_t);
};
const Target targets[] = {
#define BARESA_FUZZ_TARGET(name) {#name, baresa_fuzz_##name},
#include "fuzz_registry.inc"
#undef BARESA_FUZZ_TARGET
};

char current[4096] = "";

void on_fatal(int sig) {
  const char prefix[] = "fuzz_replay: finding while replaying ";
  (void)!::write(2, prefix, sizeof prefix - 1);
  (void)!::write(2, current, std::strlen(current));
  (void)!::write(2, "\n", 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_replay TARGET PATH...\ntargets:");
    for (const auto& t : targets) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  const Target* target = nullptr;
  for (const auto& t : targets)
    if (std::strcmp(t.name, argv[1]) == 0) target = &t;
  if (!target) {
    std::fprintf(stderr, "fuzz_replay: unknown target %s\n", argv[1]);
    return 2;
  }
  std::vector<std::string> files;
  for (int i = 2; i < argc; ++i) {
    std::error_code ec;
    if (fs::is_directory(argv[i], ec)) {
      for (const auto& e : fs::recursive_directory_iterator(argv[i]))
        if (e.is_regular_file()) files.push_back(e.path().string());
    } else if (fs::is_regular_file(argv[i], ec)) {
      files.push_back(argv[i]);
    } else {
      std::fprintf(stderr, "fuzz_replay: %s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "fuzz_replay: no inputs for %s\n", target->name);
    return 2;
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, on_fatal);
  std::size_t bytes = 0;
  for (const auto& f : files) {
    std::snprintf(current, sizeof current, "%s", f.c_str());
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes += data.size();
    // A copy of exactly the input's size, so out-of-bounds reads are caught under ASan.
    std::unique_ptr<std::uint8_t[]> copy(new std::uint8_t[data.size() ? data.size() : 1]);
    if (!data.empty()) std::memcpy(copy.get(), data.data(), data.size());  // an empty vector's data() may be null
    target->entry(copy.get(), data.size());
  }
  std::printf("fuzz_replay %s: %zu inputs (%zu bytes) replayed, no finding\n", target->name, files.size(), bytes);
  return 0;
}
