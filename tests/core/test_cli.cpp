// The CLI end to end: exit codes (0 ok, 2 bad input/usage, 1 device), one-line errors, --json.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <algorithm>
#include <filesystem>
#include <sys/stat.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "test_support.hpp"

namespace {

using Result = baresa::test::CliResult;

Result run(const std::string& args, const std::string& env = {}) {
  return baresa::test::run_cli(args, env);
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// The commands the overview of `baresa --help` lists (its "  name   summary" lines after
// "commands:").
std::vector<std::string> listed_commands(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream in(help.substr(help.find("commands:")));
  for (std::string line; std::getline(in, line);)
    if (line.rfind("  ", 0) == 0) names.push_back(line.substr(2, line.find(' ', 2) - 2));
  return names;
}

}  // namespace

using baresa::test::asset;

TEST_CASE("baresa --help lists the commands and every subcommand has --help") {
  const Result r = run("--help");
  CHECK(r.code == 0);
  for (const char* c : {"devices", "info", "convert"}) CHECK(r.out.find(c) != std::string::npos);
  // Every command listed in the overview ("  name   summary") answers --help with its usage.
  int listed = 0;
  for (const std::string& name : listed_commands(r.out)) {
    const Result h = run(name + " --help");
    CHECK_MESSAGE(h.code == 0, name);
    CHECK_MESSAGE(h.out.find("usage: baresa " + name) != std::string::npos, name);
    ++listed;
  }
  CHECK(listed >= 3);
  CHECK(run("").code == 2);
  CHECK(run("frobnicate").code == 2);
}

TEST_CASE("docs/commands.md holds every command's --help text as the binary prints it") {
  // The reference and the binary cannot drift apart: each "### baresa NAME" section's text
  // block is NAME --help, byte for byte, for every command the overview lists.
  const std::string doc = baresa::test::read_file(asset("../../docs/commands.md"));
  REQUIRE_FALSE(doc.empty());
  const Result r = run("--help");
  int checked = 0;
  for (const std::string& name : listed_commands(r.out)) {
    const auto at = doc.find("\n### baresa " + name + "\n");
    REQUIRE_MESSAGE(at != std::string::npos, "docs/commands.md has no section for " << name);
    const auto open = doc.find("```text\n", at);
    const auto close = doc.find("\n```", open + 8);
    REQUIRE(open != std::string::npos);
    REQUIRE(close != std::string::npos);
    const Result h = run(name + " --help");
    CHECK_MESSAGE(doc.substr(open + 8, close - open - 8) + "\n" == h.out,
                  name << ": docs/commands.md differs from --help (regenerate the section)");
    ++checked;
  }
  CHECK(checked >= 19);
}

TEST_CASE("devices --json names the selected device") {
  const Result r = run("devices --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["devices"].size() >= 1);
  CHECK(j["devices"][j["selected"].get<int>()]["selected"] == true);
  // A device spec that matches nothing is a usage error (2) in one line.
  const Result bad = run("devices --device no-such-device-xyz");
  CHECK(bad.code == 2);
  CHECK(run("devices --device 7").code == 2);
  CHECK(lines(bad.err) == 1);
  // No OpenCL platform at all: an empty ICD directory.
  const Result none = run("devices", "OCL_ICD_VENDORS=/nonexistent-icd-dir");
  CHECK(none.code == 1);
  CHECK(none.err.find("no OpenCL platform") != std::string::npos);
  CHECK(lines(none.err) == 1);
}

TEST_CASE("BARESA_SHOW_KERNELS=1 prints program sources and build logs") {
  const std::string cube = "'" + asset("cube_quads.obj") + "'";
  const Result r = run("distance " + cube + " " + cube + " --sigma 0.5 --quiet", "BARESA_SHOW_KERNELS=1");
  CHECK(r.code == 0);
  CHECK(r.err.find("=== baresa kernel") != std::string::npos);
  CHECK(r.err.find("__kernel") != std::string::npos);
  CHECK(r.err.find("=== build log") != std::string::npos);
  const Result quiet = run("distance " + cube + " " + cube + " --sigma 0.5 --quiet");
  CHECK(quiet.err.find("=== baresa kernel") == std::string::npos);
}

TEST_CASE("info prints topology; --json is machine-readable") {
  const Result r = run("info --json '" + asset("cube_quads.obj") + "'");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["vertices"] == 8);
  CHECK(j["faces"] == 12);
  CHECK(j["boundary_edges"] == 0);
  CHECK(j["components"] == 1);
  CHECK(j["area"].get<double>() == doctest::Approx(6.0));
  const Result fan = run("info --json '" + asset("open_fan.obj") + "'");
  CHECK(nlohmann::json::parse(fan.out)["boundary_edges"] == 5);
}

TEST_CASE("bad input exits 2 with one line naming the file") {
  for (const char* f : {"bad_nan.obj", "bad_index.obj", "empty.obj", "bad_truncated.ply", "missing.obj"}) {
    const Result r = run("info '" + asset(f) + "'");
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(f) != std::string::npos);
  }
  CHECK(run("info").code == 2);
  CHECK(run("info --bogus '" + asset("cube_quads.obj") + "'").code == 2);
}

TEST_CASE("convert between OBJ, PLY and NPY") {
  const std::string dir = baresa::test::scratch_dir("convert");
  CHECK(run("convert '" + asset("cube_binary_be.ply") + "' '" + dir + "/c.obj'").code == 0);
  CHECK(run("convert '" + dir + "/c.obj' '" + dir + "/c.ply'").code == 0);
  CHECK(run("convert '" + dir + "/c.ply' '" + dir + "/c.npy'").code == 0);
  const baresa::Mesh a = baresa::read_mesh(asset("cube_quads.obj"));
  const baresa::Mesh b = baresa::read_mesh(dir + "/c.ply");
  CHECK(a.V == b.V);
  CHECK(a.F == b.F);
  CHECK(run("convert '" + dir + "/c.npy' '" + dir + "/c2.npy'").code == 0);
  CHECK(run("convert '" + dir + "/c.npy' '" + dir + "/c3.obj'").code == 2);
  CHECK(run("convert '" + asset("bad_nan.obj") + "' '" + dir + "/x.ply'").code == 2);
  CHECK(!std::filesystem::exists(dir + "/x.ply"));
  std::filesystem::remove_all(dir);
}

// ---- The command-line contract -------------------------------------------------------------

TEST_CASE("one option grammar: short forms, unknown and repeated options, values, exclusions") {
  const std::string cube = "'" + asset("cube_quads.obj") + "'";
  // -q is --quiet, and an option-looking token is never a file.
  const Result q = run("info " + cube + " -q");
  CHECK(q.code == 0);
  const Result unknown = run("info " + cube + " -x");
  CHECK(unknown.code == 2);
  CHECK(unknown.err.find("unknown option '-x'") != std::string::npos);
  CHECK(lines(unknown.err) == 1);
  // Twice is an error, not "the last one wins"; a flag takes no value.
  const Result twice = run("distance " + cube + " " + cube + " --sigma 0.5 --sigma=0.3");
  CHECK(twice.code == 2);
  CHECK(twice.err.find("--sigma given 2 times") != std::string::npos);
  CHECK(run("info " + cube + " --json --json").code == 2);
  CHECK(run("info " + cube + " --json=1").code == 2);
  // A value is not an option; a negative number is a value.
  const std::string dir = baresa::test::scratch_dir("grammar");
  const Result needs = run("render " + cube + " --out -q");
  CHECK(needs.code == 2);
  CHECK(needs.err.find("--out needs a value") != std::string::npos);
  CHECK(run("render " + cube + " -o '" + dir + "/a.png' --size 32 -q").code == 0);
  CHECK(std::filesystem::exists(dir + "/a.png"));
  // Zero and negative counts alike where the CLI checks (render's grid never reaches the
  // library's options); a value that goes into the library is refused by the library's check,
  // whose message names its field (0 is the library's "the motion's length" for synth frames
  // and "the schedule's" for match points).
  for (const char* v : {"0", "-1"}) {
    const Result g = run("render " + cube + " --out '" + dir + "/g.png' --grid " + v);
    CHECK(g.code == 2);
    CHECK(g.err.find("--grid") != std::string::npos);
  }
  const Result frames = run("synth sequences --frames -1 --out '" + dir + "/s'");
  CHECK(frames.code == 2);
  CHECK(frames.err.find("synth: frames must be between 0 and 1000000, got -1") != std::string::npos);
  const Result points = run("match " + cube + " " + cube + " --out '" + dir + "/m' --points 1");
  CHECK(points.code == 2);
  CHECK(points.err.find("match: points must be between 2 and 1000, got 1") != std::string::npos);
  const Result parse = run("match " + cube + " " + cube + " --out '" + dir + "/m' --points 2.5");
  CHECK(parse.code == 2);
  CHECK(parse.err.find("--points: expected an integer, got '2.5'") != std::string::npos);
  // Mutually exclusive options and options that need another.
  const Result ex = run("match " + cube + " " + cube + " --out '" + dir + "/m' --print-schedule body");
  CHECK(ex.code == 2);
  CHECK(ex.err.find("exclude each other") != std::string::npos);
  CHECK(run("synth identities --body /tmp --resolution 1000 --out '" + dir + "/r'").code == 2);
  CHECK(run("render " + cube + " --out '" + dir + "/u.png' --unit mm").code == 2);
  CHECK(!std::filesystem::exists(dir + "/m"));
  CHECK(!std::filesystem::exists(dir + "/s"));
  CHECK(!std::filesystem::exists(dir + "/r"));
  // -h anywhere prints the usage.
  const Result h = run("render -h");
  CHECK(h.code == 0);
  CHECK(h.out.find("usage: baresa render") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("renamed options and schedule keys fail with their new names, before any work") {
  // One name per concept: an old spelling is refused (exit 2, one line naming the new name),
  // never silently read as something else.
  const std::string cube = "'" + asset("cube_quads.obj") + "'";
  const std::string dir = baresa::test::scratch_dir("renamed-options");
  const std::string out = " --out '" + dir + "/o'";
  {
    std::ofstream(dir + "/steps.json") << R"({"stages": [{"sigma": 0.1, "lambda": 1e3, "steps": 3}]})";
    std::ofstream(dir + "/method.json") << R"({"stages": [{"sigma": 0.1, "lambda": 1e3, "method": "dense"}]})";
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"distance " + cube + " " + cube + " --sigma 0.1 --method dense", "--method is now --sum-method"},
      {"match " + cube + " " + cube + out + " --method dense", "--method is now --sum-method"},
      {"match " + cube + " " + cube + out + " --align-scale", "--align-scale is now --align similarity"},
      {"match " + cube + " " + cube + out + " --align yes", "--align: expected none, rigid or similarity"},
      {"match " + cube + " " + cube + out + " --steps 3", "--steps is now --points"},
      {"match " + cube + " " + cube + out + " --schedule '" + dir + "/steps.json'", "\"steps\" is now \"points\""},
      {"match " + cube + " " + cube + out + " --schedule '" + dir + "/method.json'",
       "\"method\" is now \"sum_method\""},
      {"train --sequences '" + dir + "/s' --identities '" + dir + "/i'" + out, "--identities-dir"},
      {"train --body mannequin --identities 2 --identities-dir '" + dir + "/i'" + out, "--identities-dir applies"},
      {"synth sequences --identities 2" + out, "--identities is now --count"},
  };
  for (const auto& [command, expected] : cases) {
    const Result r = run(command);
    INFO(command << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(expected) != std::string::npos);
  }
  CHECK(!std::filesystem::exists(dir + "/o"));
  // The new spellings are accepted where the old ones were.
  const Result d = run("distance " + cube + " " + cube + " --sigma 0.1 --sum-method dense --json --quiet");
  CHECK(d.code == 0);
  CHECK(nlohmann::json::parse(d.out)["sum_method"] == "dense");
  std::filesystem::remove_all(dir);
}

TEST_CASE("outputs never destroy what is not theirs; failed runs leave nothing behind") {
  const std::string cube = "'" + asset("cube_quads.obj") + "'";
  const std::string dir = baresa::test::scratch_dir("outputs");
  // /dev/null stays the null device (the suite runs as root, where a rename would replace it).
  struct stat before, after;
  REQUIRE(::stat("/dev/null", &before) == 0);
  CHECK(run("render " + cube + " --out /dev/null --size 32 -q").code == 0);
  REQUIRE(::stat("/dev/null", &after) == 0);
  CHECK(S_ISCHR(after.st_mode));
  CHECK(after.st_rdev == before.st_rdev);
  // convert onto a device node named like a mesh (a test-made null device, where allowed).
  const std::string node = dir + "/null.ply";
  if (::mknod(node.c_str(), S_IFCHR | 0666, before.st_rdev) == 0) {
    CHECK(run("convert " + cube + " '" + node + "'").code == 0);
    struct stat st;
    REQUIRE(::lstat(node.c_str(), &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
  } else {
    MESSAGE("SKIP: mknod not permitted; convert onto a device not checked");
  }
  // A symbolic link is written through and stays a link.
  std::filesystem::create_symlink("real.png", dir + "/link.png");
  CHECK(run("render " + cube + " --out '" + dir + "/link.png' --size 32 -q").code == 0);
  CHECK(std::filesystem::is_symlink(dir + "/link.png"));
  CHECK(std::filesystem::file_size(dir + "/real.png") > 0);
  // render writes PNG only.
  CHECK(run("render " + cube + " --out '" + dir + "/x.jpg'").code == 2);
  CHECK(!std::filesystem::exists(dir + "/x.jpg"));
  // Unwritable outputs are input errors (2), and nothing is created.
  const Result proc = run("synth identities --out /proc/baresa-x/ids");
  CHECK(proc.code == 2);
  CHECK(lines(proc.err) == 1);
  std::ofstream(dir + "/file") << "x";
  CHECK(run("synth identities --out '" + dir + "/file'").code == 2);
  CHECK(run("synth identities --count -2 --out '" + dir + "/ids'").code == 2);
  CHECK(run("synth sequences --motions moonwalk --frames 1 --resolution 500 --out '" + dir + "/seq'").code == 2);
  CHECK(!std::filesystem::exists(dir + "/ids"));
  CHECK(!std::filesystem::exists(dir + "/seq"));
  const Result corr = run("scan " + cube + " --out '" + dir + "/s.ply' --correspondence '" + dir + "/no/such'");
  CHECK(corr.code == 2);
  CHECK(!std::filesystem::exists(dir + "/s.ply"));
  // Bounded sizes fail fast.
  const Result big = run("render " + cube + " --out '" + dir + "/b.png' --size 16384 --supersample 8");
  CHECK(big.code == 2);
  CHECK(big.err.find("limit") != std::string::npos);
  CHECK(run("scan " + cube + " --out '" + dir + "/h.ply' --holes 100000 --hole-radius 1").code == 2);
  // Clear messages for a directory and a PLY named .obj.
  const Result d = run("info '" + dir + "'");
  CHECK(d.code == 2);
  CHECK(d.err.find("is a directory") != std::string::npos);
  std::filesystem::copy_file(asset("cube_binary_le.ply"), dir + "/p.obj");
  const Result p = run("info '" + dir + "/p.obj'");
  CHECK(p.code == 2);
  CHECK(p.err.find("PLY file named .obj") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("energy takes .npy path points (with the faces of the first mesh) and reports its compute") {
  const std::string dir = baresa::test::scratch_dir("energy-npy");
  const baresa::Mesh cube = baresa::read_mesh(asset("cube_quads.obj"));
  baresa::write_mesh(dir + "/a.ply", cube);
  baresa::Vertices moved = cube.V * 1.1;
  baresa::write_npy(dir + "/b.npy", Eigen::MatrixXd(moved));
  baresa::write_mesh(dir + "/b.ply", baresa::Mesh{moved, cube.F});
  const Result n = run("energy '" + dir + "/a.ply' '" + dir + "/b.npy' --backend reference --json -q");
  REQUIRE(n.code == 0);
  const Result m = run("energy '" + dir + "/a.ply' '" + dir + "/b.ply' --backend reference --json -q");
  REQUIRE(m.code == 0);
  const auto jn = nlohmann::json::parse(n.out), jm = nlohmann::json::parse(m.out);
  CHECK(jn["energy"].get<double>() > 0);
  CHECK(jn["energy"] == jm["energy"]);
  for (const char* k : {"seconds", "device", "precision", "backend"}) CHECK(jn.contains(k));
  CHECK(jn["parameters"]["a1"] == 1000);
  // Only arrays: no faces anywhere.
  CHECK(run("energy '" + dir + "/b.npy' '" + dir + "/b.npy' -q").code == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("match --max-iterations caps every stage without a schedule file") {
  const std::string dir = baresa::test::scratch_dir("max-iter");
  const baresa::Mesh cube = baresa::read_mesh(asset("cube_quads.obj"));
  baresa::write_mesh(dir + "/a.obj", cube);
  baresa::write_mesh(dir + "/b.obj", baresa::Mesh{cube.V * 1.3, cube.F});
  const Result r = run("match '" + dir + "/a.obj' '" + dir + "/b.obj' --out '" + dir +
                       "/m' --schedule generic --points 2 --max-iterations 2 --no-png --json -q");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["stages"].size() >= 1);
  for (const auto& s : j["stages"]) {
    CHECK(s["iterations"].get<int>() <= 2);
    CHECK(!s.contains("data_start"));  // only with --symmetric
  }
  for (const char* k : {"seconds", "device", "precision", "backend"}) CHECK(j.contains(k));
  CHECK(j["parameters"].is_object());
  CHECK(run("match '" + dir + "/a.obj' '" + dir + "/b.obj' --out '" + dir + "/n' --max-iterations 0").code == 2);
  std::filesystem::remove_all(dir);
}

namespace {

// The options an --help text names ("--name" anywhere in it), and for each option line
// ("  --name ..." plus its indented continuation lines) the values it calls its default.
struct HelpOptions {
  std::set<std::string> names;
  std::map<std::string, std::vector<std::string>> defaults;
};

HelpOptions help_options(const std::string& help) {
  HelpOptions h;
  const std::regex name_re(R"((?:^|[^\w-])(--[a-z][a-z0-9-]*))");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), name_re);
       it != std::sregex_iterator(); ++it)
    h.names.insert((*it)[1]);
  const std::regex line_re(R"(^ {2,4}(--[a-z][a-z0-9-]*))");
  const std::regex default_re(R"(default:? ([^),;\s]+))");
  std::istringstream in(help);
  std::string line, current, text;
  auto flush = [&] {
    if (current.empty()) return;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), default_re);
         it != std::sregex_iterator(); ++it) {
      std::string value = (*it)[1];
      while (!value.empty() && (value.back() == '.' || value.back() == '`' || value.back() == ':'))
        value.pop_back();
      if (!value.empty() && value.front() == '`') value.erase(0, 1);
      // Words that start a phrase ("default: the model's own") are not values to compare.
      static const std::set<std::string> phrase_words = {"the", "a", "an", "one", "every", "all",
                                                          "each", "as", "same", "none:"};
      if (!value.empty() && !phrase_words.count(value)) h.defaults[current].push_back(value);
    }
    current.clear();
  };
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, line_re)) {
      flush();
      current = m[1];
      text = line;
    } else if (!current.empty() && line.rfind("      ", 0) == 0) {
      text += " " + line;
    } else {
      flush();
    }
  }
  flush();
  return h;
}

}  // namespace

TEST_CASE("docs/reference.md documents every option of every command's --help, with its default") {
  // Each "## `baresa NAME`" section names every option NAME --help names (in backticks), and
  // the table row of an option whose --help states a default carries the same value (an
  // option documented in prose: the paragraphs that name it). --help is NAME's
  // docs/commands.md section, so the two documents cannot drift apart.
  std::string doc = baresa::test::read_file(asset("../../docs/reference.md")) + "\n## ";
  REQUIRE(doc.size() > 10);
  // Digit groups as the prose writes them ("100,000") compare equal to --help's "100000".
  doc = std::regex_replace(doc, std::regex(R"((\d),(\d{3}))"), "$1$2");
  // Options every command shares are documented once, under "Conventions".
  const auto conventions_at = doc.find("\n## Conventions\n");
  REQUIRE(conventions_at != std::string::npos);
  const std::string conventions =
      doc.substr(conventions_at, doc.find("\n## ", conventions_at + 4) - conventions_at);
  const Result r = run("--help");
  std::istringstream in(r.out.substr(r.out.find("commands:")));
  std::string line;
  int commands = 0, options = 0, defaults = 0;
  while (std::getline(in, line)) {
    if (line.rfind("  ", 0) != 0 || line.size() < 3) continue;
    const std::string name = line.substr(2, line.find(' ', 2) - 2);
    const auto at = doc.find("\n## `baresa " + name + "`\n");
    REQUIRE_MESSAGE(at != std::string::npos, "docs/reference.md has no section for " << name);
    const auto end = doc.find("\n## ", at + 4);
    const std::string section = doc.substr(at, end - at);
    const HelpOptions help = help_options(run(name + " --help").out);
    for (const std::string& option : help.names) {
      const std::regex in_code_anywhere("`[^`\\n]*" + option + "(?![a-z0-9-])[^`\\n]*`");
      if (std::regex_search(conventions, in_code_anywhere)) continue;
      const std::regex in_code("`[^`\\n]*" + option + "(?![a-z0-9-])[^`\\n]*`");
      CHECK_MESSAGE(std::regex_search(section, in_code),
                    "docs/reference.md, baresa " << name << ": " << option << " is not documented");
      ++options;
    }
    for (const auto& [option, values] : help.defaults) {
      // The rows of the option's table entry (lines that name it in backticks).
      std::istringstream rows(section);
      std::string row, named;
      const std::regex names_it("`[^`\\n]*" + option + "(?![a-z0-9-])");
      while (std::getline(rows, row))
        if (row.rfind("|", 0) == 0 && std::regex_search(row, names_it)) named += row + "\n";
      // Documented in prose, not in a table: the sentence or list item that names it (its line
      // and the lines that continue it, up to a blank line or the next item) carries the value.
      const bool prose = named.empty();
      if (prose) {
        std::istringstream lines(section);
        bool in_item = false;
        while (std::getline(lines, row)) {
          const bool starts_item = row.empty() || row.rfind("* ", 0) == 0 || row.rfind("- ", 0) == 0 ||
                                   row.rfind("|", 0) == 0 || row.rfind("#", 0) == 0;
          if (std::regex_search(row, names_it)) in_item = true;
          else if (starts_item) in_item = false;
          if (in_item) named += row + "\n";
        }
      }
      for (const std::string& value : values) {
        CHECK_MESSAGE(named.find(value) != std::string::npos,
                      "docs/reference.md, baresa " << name << " " << option << ": --help says default " << value
                                                   << ", the reference's " << std::string(prose ? "text on it does" : "row does")
                                                   << " not");
        ++defaults;
      }
    }
    ++commands;
  }
  CHECK(commands >= 19);
  CHECK(options > 100);
  CHECK(defaults > 40);  // 47 defaults stated in --help when written
}

TEST_CASE("every option a command's parser reads is named by its --help (and so by the docs)") {
  // --help is the command's docs/commands.md section and docs/reference.md must name every
  // option --help names (the two tests above); this closes the loop to the code: an option
  // renamed or added in src/cli/cmd_NAME.cpp without the pages fails here. The option names
  // are the string literals the parser looks up (args.option("--x"), flag, integer_in, ...);
  // a retired name (args.retired) is a refusal, not an option.
  namespace fs = std::filesystem;
  const fs::path cli_dir = fs::path(asset("../../src/cli"));
  REQUIRE(fs::is_directory(cli_dir));
  const std::regex lookup_re(
      R"(args\.(?:option|flag|number|integer|required|integer_positive|integer_nonnegative|integer_in|int_value|number_nonnegative)\("(--[a-z][a-z0-9-]*)\")");
  int files = 0, checked = 0;
  for (const auto& entry : fs::directory_iterator(cli_dir)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("cmd_", 0) != 0 || entry.path().extension() != ".cpp") continue;
    std::string name = file.substr(4, file.size() - 8);
    std::replace(name.begin(), name.end(), '_', '-');
    const std::string source = baresa::test::read_file(entry.path().string());
    const Result h = run(name + " --help");
    REQUIRE_MESSAGE(h.code == 0, file << ": no command " << name);
    const HelpOptions help = help_options(h.out);
    for (auto it = std::sregex_iterator(source.begin(), source.end(), lookup_re); it != std::sregex_iterator(); ++it) {
      const std::string option = (*it)[1];
      CHECK_MESSAGE(help.names.count(option) == 1,
                    file << " reads " << option << ", which baresa " << name << " --help (docs/commands.md) does not name");
      ++checked;
    }
    ++files;
  }
  CHECK(files >= 19);
  CHECK(checked > 150);
}
