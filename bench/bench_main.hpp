#pragma once
// Shared by the benches: every bench ends bad input with a one-line message and an exit code
// (2 bad input or usage, 1 device or internal error), never std::terminate; option values are
// parsed strictly.
#include <baresa/core/error.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

namespace baresa::bench {

inline int guarded_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", name, e.what());
    return 2;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "%s: device error: %s\n", name, e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name, e.what());
    return 1;
  }
}

// The value of option argv[i] (argv[i + 1]; i moves on to it); UsageError when it is the last
// argument.
inline std::string option_value(int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " needs a value");
  return argv[++i];
}

// The shared MakeHuman data: $BARESA_SHARED_DIR/data/makehuman, else ../shared/data/makehuman.
inline std::string makehuman_dir() {
  const char* shared = std::getenv("BARESA_SHARED_DIR");
  return std::string(shared ? shared : "../shared") + "/data/makehuman";
}

// A bench's --json report: doc.dump(2) written to `path`; InputError when it cannot be written.
template <class Json>
void write_json(const std::string& path, const Json& doc) {
  std::ofstream out(path);
  out << doc.dump(2) << "\n";
  if (!out) throw InputError(path + ": cannot write");
}

// An integer option value >= min; UsageError otherwise.
inline long long parse_int(const std::string& text, const std::string& option, long long min) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || v < min)
    throw UsageError(option + ": expected an integer >= " + std::to_string(min) + ", got '" +
                     text + "'");
  return v;
}

// A finite number option value > 0; UsageError otherwise.
inline double parse_positive(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || !(v > 0))
    throw UsageError(option + ": expected a positive number, got '" + text + "'");
  return v;
}

// The CPU's model name (/proc/cpuinfo), for the line every bench prints about its machine.
inline std::string cpu_name() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// The 1, 5 and 15 minute load averages (/proc/loadavg): a timing is a measurement only at low load.
inline std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace baresa::bench
