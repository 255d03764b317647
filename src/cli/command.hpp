#pragma once
// The CLI is thin: each subcommand lives in its own src/cli/cmd_*.cpp, parses with Args,
// calls the library and prints (human-readable, or JSON with --json). Subcommands register
// themselves with a static CommandRegistration.
#include <baresa/core/error.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace baresa::cli {

// Command-line arguments after the subcommand name. Options are looked up by name
// ("--sigma 0.1" or "--sigma=0.1"); what is left once every option was asked for are the
// positionals. finish() rejects anything nobody asked for.
class Args {
 public:
  explicit Args(std::vector<std::string> tokens);

  bool flag(const std::string& name);
  std::optional<std::string> option(const std::string& name);
  std::string option(const std::string& name, const std::string& fallback);
  double number(const std::string& name, double fallback);
  long long integer(const std::string& name, long long fallback);
  std::string required(const std::string& name);
  // Unconsumed tokens that do not start with "--" (call after every option lookup).
  std::vector<std::string> positionals();
  // Throws UsageError naming the first token nobody consumed.
  void finish();

 private:
  std::vector<std::string> tokens_;
  std::vector<bool> used_;
};

struct Command {
  std::string name;
  std::string summary;  // one line, for `baresa --help`
  std::string usage;    // full text for `baresa NAME --help`
  std::function<int(Args&)> run;
};

std::vector<Command>& commands();

struct CommandRegistration {
  explicit CommandRegistration(Command c) { commands().push_back(std::move(c)); }
};

// Options every subcommand understands: --device SPEC, --quiet, --json. Applies --device
// and --quiet to the process and returns whether --json was given.
struct CommonOptions {
  bool json = false;
  bool quiet = false;
  std::string device;
};
CommonOptions common_options(Args& args);

double parse_double(const std::string& text, const std::string& what);
long long parse_integer(const std::string& text, const std::string& what);

}  // namespace baresa::cli
