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

// Exit status of a command whose path stopped early (a shooting step that did not converge):
// the frames before that step were written, result.json says why (docs/commands.md).
constexpr int kExitPartialPath = 3;

// Command-line arguments after the subcommand name, with one grammar for every subcommand
// (README "Option grammar"):
//  * Every token that starts with '-' (other than "-" alone) is an option, never a file name.
//    Options are looked up by name: "--sigma 0.1" or "--sigma=0.1". The conventional short
//    forms -q (--quiet) and -o (--out) are the same options; other short tokens are unknown.
//  * An option's value is the next token unless that token is itself an option name ("--x",
//    -q, -o): "--out -q" is "--out needs a value", while "--count -2" hands -2 to --count.
//  * An option given twice is an error, and so is a value given to a flag ("--json=1").
//  * What is left once every option was asked for are the positionals; finish() rejects
//    anything nobody asked for (an unknown option or a surplus argument).
//  * Numbers: an option whose value goes into a library options struct is only parsed here
//    (number, integer, int_value: "NAME: expected a number, got 'x'"); its range is the
//    library's check of that struct (core/option_range.hpp), whose message the CLI prints as
//    it is, as Python raises it. The *_positive/_nonnegative/integer_in lookups check the
//    options that never reach the library (e.g. render's image size).
class Args {
 public:
  explicit Args(std::vector<std::string> tokens);

  bool flag(const std::string& name);
  std::optional<std::string> option(const std::string& name);
  std::string option(const std::string& name, const std::string& fallback);
  double number(const std::string& name, double fallback);
  long long integer(const std::string& name, long long fallback);
  // An integer option of an int field: "NAME: expected an integer, got 'x'" also for a value
  // outside int's range (the library checks the field's own range).
  int int_value(const std::string& name, int fallback);
  std::string required(const std::string& name);
  // Unconsumed tokens that are not options (call after every option lookup).
  std::vector<std::string> positionals();
  // Throws UsageError naming the first token nobody consumed.
  void finish();

  // Whether NAME appears among the tokens (consumed or not), as "NAME", "NAME=..." or its
  // short form.
  bool given(const std::string& name) const;
  // UsageError when more than one of NAMES is given ("--out and --print-schedule exclude
  // each other").
  void exclusive(const std::vector<std::string>& names) const;
  // UsageError "NAME needs OTHER" when NAME is given without OTHER.
  void needs(const std::string& name, const std::string& other) const;
  // Range-checked numbers: "> 0" / ">= 0" (integers also "1 .. max"); the message names the
  // option, the rule and the value given.
  long long integer_positive(const std::string& name, long long fallback);
  long long integer_nonnegative(const std::string& name, long long fallback);
  long long integer_in(const std::string& name, long long fallback, long long lo, long long hi);
  double number_nonnegative(const std::string& name, double fallback);
  // A verb ("synth sequences"): the first token when it is one of WORDS, consumed and
  // returned; "" otherwise (the verb must come first, so "--out scans" is no verb).
  std::string verb(const std::vector<std::string>& words);
  // An option name that is no longer used: UsageError "OLD is now NEW ..." when given, so an
  // old command line fails with the new spelling instead of meaning something else.
  void retired(const std::string& old_name, const std::string& replacement);
  // The varifold sums' truncation, one spelling for every command: --truncate (skip pairs
  // beyond 4 sigma where that pays) or --dense (every pair), exclusive; otherwise `fallback`.
  bool truncation(bool fallback);
  // Every option name any lookup asked for, in order (for --help checks and messages).
  const std::vector<std::string>& asked() const { return asked_; }

 private:
  bool is_option_name(const std::string& token) const;
  void note(const std::string& name);

  std::vector<std::string> tokens_;    // short forms replaced by their long names
  std::vector<std::string> original_;  // as typed, for messages
  std::vector<bool> used_;
  std::vector<std::string> asked_;
};

struct Command {
  std::string name;
  std::string summary;  // one line, for `baresa --help`
  std::string usage;    // full text for `baresa NAME --help`; "": its docs/commands.md section
  std::function<int(Args&)> run;
};

// What `baresa NAME --help` prints: the command's usage, or (usage "") the text block of the
// "### baresa NAME" section of docs/commands.md, embedded in the binary at build time.
std::string usage_text(const Command& command);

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

// Whether a subcommand's usage text is printed for these tokens (-h or --help anywhere).
bool wants_help(const std::vector<std::string>& tokens);

double parse_double(const std::string& text, const std::string& what);
long long parse_integer(const std::string& text, const std::string& what);

}  // namespace baresa::cli
