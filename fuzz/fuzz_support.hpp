#pragma once
// Shared by the libFuzzer targets: a loader may reject its input only with baresa::InputError
// (a one-line message). Any other exception escapes LLVMFuzzerTestOneInput and libFuzzer
// reports it as a crash (std::terminate), as it does sanitizer findings.
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace baresa::fuzz {

template <class F>
void expect_input_error_only(F&& body) {
  try {
    body();
  } catch (const baresa::InputError& e) {
    const std::string what = e.what();
    // Errors are one line (the CLI prints them as they are) and not empty.
    if (what.empty() || what.find('\n') != std::string::npos) std::abort();
  }
}

// The body of the mesh readers' targets: `read(stream, name)` on the bytes as a stream; what
// it returns must be a valid mesh (baresa::validate, in the same InputError-only contract).
template <class Read>
int fuzz_mesh_reader(const std::uint8_t* data, std::size_t size, Read read, const char* name) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  expect_input_error_only([&] { baresa::validate(read(in, name), name); });
  return 0;
}

// A scratch folder of this process (fuzz targets that need files on disk), removed at exit.
inline const std::string& scratch() {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() /
                   ("baresa-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                      ("baresa-fuzz-" + std::to_string(::getpid())),
                                  ec);
    });
    return d.string();
  }();
  return dir;
}

inline void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

inline void write_text(const std::string& path, const std::string& text) {
  write_bytes(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace baresa::fuzz
