// baresa: command-line entry. Exit codes: 0 success, 2 bad input or usage, 1 device or
// internal error; every error is one line on stderr.
#include <algorithm>
#include <baresa/core/error.hpp>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"

namespace {

// "PATH: reason" from a filesystem_error (whose what() repeats the operation's name).
std::string filesystem_message(const std::filesystem::filesystem_error& e) {
  std::string path = e.path1().string();
  if (path.empty()) return e.what();
  return path + ": " + e.code().message();
}

void print_overview() {
  auto cmds = baresa::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::cout << "baresa: Basis Restricted Elastic Shape Analysis on OpenCL devices\n\n"
               "usage: baresa COMMAND [ARGS] [--device SPEC] [--quiet] [--json]\n\ncommands:\n";
  for (const auto& c : cmds) {
    std::cout << "  " << c.name << std::string(c.name.size() < 12 ? 12 - c.name.size() : 1, ' ')
              << c.summary << "\n";
  }
  std::cout << "\n`baresa COMMAND --help` describes one command. --device takes an index or a\n"
               "name substring (see `baresa devices`); BARESA_DEVICE sets the same.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    print_overview();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::cout << "baresa 0.1.0\n";
    return 0;
  }
  const std::string name = argv[1];
  const auto& cmds = baresa::cli::commands();
  auto it = std::find_if(cmds.begin(), cmds.end(), [&](const auto& c) { return c.name == name; });
  if (it == cmds.end()) {
    std::cerr << "baresa: unknown command '" << name << "' (see baresa --help)\n";
    return 2;
  }
  baresa::cli::watch_interrupts(name);  // before any thread starts (threads inherit the mask)
  std::vector<std::string> tokens(argv + 2, argv + argc);
  if (baresa::cli::wants_help(tokens)) {
    const std::string usage = baresa::cli::usage_text(*it);
    std::cout << usage;
    if (!usage.empty() && usage.back() != '\n') std::cout << "\n";
    return 0;
  }
  try {
    baresa::cli::Args args(tokens);
    return it->run(args);
  } catch (const baresa::InputError& e) {
    std::cerr << "baresa " << name << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user named could not be created or read (e.g. an output folder under
    // /proc or below an existing file): the user's input, exit 2.
    std::cerr << "baresa " << name << ": error: " << filesystem_message(e) << "\n";
    return 2;
  } catch (const baresa::DeviceError& e) {
    std::cerr << "baresa " << name << ": device error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "baresa " << name << ": internal error: " << e.what() << "\n";
    return 1;
  }
}
