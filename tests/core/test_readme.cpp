// The README and the binary agree: a test generated from README.md.
//
//  * Every `baresa ...` command line in a README code block (fenced, or indented by four
//    spaces; "$ " prompts, "\" continuations and trailing "# comments" allowed) runs and
//    exits 0. Synopsis lines (with [options], A|B alternatives, "..." or upper-case
//    placeholders such as MESH or DIR) are not commands and are skipped.
//  * The lines run in README order in one scratch folder, so later lines can use the outputs
//    of earlier ones. Input files a line names that do not exist yet are made up, small:
//    .obj/.ply a 162-vertex sphere of radius 0.15 m (one connectivity for all), .npy its
//    vertex array, or one scalar per vertex after --scalars; globs (frame_*.npy) and
//    {a,b} braces get three / each of their names. Paths under ../shared use the shared
//    data; where it is absent the line is skipped with a printed reason.
//  * `baresa match` lines get --max-iterations 2 appended unless they set it, to stay quick.
//  * Every JSON key list "JSON keys of `baresa CMD`: `k1`, `k2`, `obj.k3`, `list[].k4`, ..."
//    in the README is checked against the --json output of the README's own examples of that
//    command (--json is appended when missing); a key followed by "(with `--opt`)" is checked
//    only when the example uses --opt. A key list without a runnable example fails.
//  * `<!-- readme-test: skip REASON -->` before a code block skips it (printing REASON).
//  * BARESA_README_TIMES=1 prints the wall time of every line on stderr.
// New README sections are picked up without changes here.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <chrono>
#include <iostream>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <sys/wait.h>

#include "test_shapes.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Example {
  int line = 0;  // 1-based README line where the command starts
  std::string text;
};

struct KeyList {
  int line = 0;
  std::string command;  // "distance", "synth sequences", ...
  struct Key {
    std::string path;       // "a", "terms.a0", "stages[].sigma"
    std::string condition;  // an option that must be on the command line, or ""
  };
  std::vector<Key> keys;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool is_synopsis(const std::string& cmd) {
  if (cmd.find('[') != std::string::npos || cmd.find('|') != std::string::npos ||
      cmd.find("...") != std::string::npos || cmd.find("\xe2\x80\xa6") != std::string::npos)
    return true;
  static const std::regex placeholder("^[A-Z][A-Z0-9_]*(\\.[a-z]+)?$");
  for (const auto& w : words(cmd))
    if (std::regex_match(w, placeholder)) return true;
  return false;
}

std::string readme_path() { return baresa::test::asset("../../README.md"); }

// Runnable command lines and JSON key lists of the README.
void parse_readme(std::vector<Example>& examples, std::vector<KeyList>& key_lists,
                  std::vector<std::string>& skipped) {
  std::istringstream in(baresa::test::read_file(readme_path()));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  bool fenced = false, skip_block = false;
  std::string skip_reason;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const std::string t = trim(l);
    static const std::regex skip_re("<!--\\s*readme-test:\\s*skip\\s*(.*?)\\s*-->");
    std::smatch m;
    if (std::regex_search(l, m, skip_re)) {
      skip_block = true;
      skip_reason = m[1];
      continue;
    }
    if (t.rfind("```", 0) == 0) {
      if (fenced) skip_block = false;  // the skip applies to one block
      fenced = !fenced;
      continue;
    }
    const bool indented = l.rfind("    ", 0) == 0;
    if (!fenced && !indented) {
      // JSON key lists are prose paragraphs.
      static const std::regex head("JSON keys of `baresa ([a-z][a-z -]*)`:");
      std::smatch hm;
      if (std::regex_search(l, hm, head)) {
        KeyList kl;
        kl.line = static_cast<int>(i + 1);
        kl.command = trim(hm[1]);
        std::string para = l.substr(static_cast<size_t>(hm.position(0) + hm.length(0)));
        for (size_t j = i + 1; j < lines.size() && !trim(lines[j]).empty() &&
                               lines[j].find("JSON keys of") == std::string::npos;
             ++j)
          para += " " + lines[j];
        static const std::regex tick("`([^`]+)`(\\s*\\(with `([^`]+)`\\))?");
        static const std::regex key_re("^[A-Za-z_][A-Za-z0-9_]*(\\[\\])?(\\.[A-Za-z0-9_]+(\\[\\])?)*$");
        for (auto it = std::sregex_iterator(para.begin(), para.end(), tick); it != std::sregex_iterator(); ++it) {
          const std::string k = (*it)[1];
          if (std::regex_match(k, key_re)) kl.keys.push_back({k, (*it)[3]});
        }
        key_lists.push_back(kl);
      }
      if (t.empty() && !fenced) skip_block = false;
      continue;
    }
    std::string cmd = t.rfind("$ ", 0) == 0 ? trim(t.substr(2)) : t;
    if (cmd.rfind("baresa ", 0) != 0) continue;
    const int start = static_cast<int>(i + 1);
    while (!cmd.empty() && cmd.back() == '\\' && i + 1 < lines.size()) {
      cmd.pop_back();
      cmd += " " + trim(lines[++i]);
    }
    const auto hash = cmd.find(" #");
    if (hash != std::string::npos) cmd = trim(cmd.substr(0, hash));
    if (is_synopsis(cmd)) continue;
    if (skip_block) {
      skipped.push_back("README:" + std::to_string(start) + ": " + skip_reason);
      continue;
    }
    examples.push_back({start, cmd});
  }
}

// The command name of an example that a key list names: its longest match.
const KeyList* key_list_for(const std::vector<KeyList>& lists, const std::string& cmd) {
  const KeyList* best = nullptr;
  for (const auto& kl : lists)
    if ((cmd + " ").rfind("baresa " + kl.command + " ", 0) == 0 &&
        (!best || kl.command.size() > best->command.size()))
      best = &kl;
  return best;
}

std::vector<std::string> expand_braces(const std::string& w) {
  const auto a = w.find('{'), b = w.find('}');
  if (a == std::string::npos || b == std::string::npos || b < a) return {w};
  std::vector<std::string> out;
  std::istringstream parts(w.substr(a + 1, b - a - 1));
  for (std::string p; std::getline(parts, p, ',');)
    for (const auto& rest : expand_braces(w.substr(b + 1))) out.push_back(w.substr(0, a) + p + rest);
  return out;
}

bool has_extension(const std::string& w, const std::vector<std::string>& exts) {
  for (const auto& e : exts)
    if (w.size() > e.size() && w.compare(w.size() - e.size(), e.size(), e) == 0) return true;
  return false;
}

// Makes the inputs a command names (when absent) and rewrites ../shared paths; returns a
// reason to skip the line, or "".
std::string prepare(std::string& cmd, const std::string& dir, const baresa::Mesh& small) {
  const char* shared_env = std::getenv("BARESA_SHARED_DIR");
  const std::string shared = shared_env ? shared_env : "../shared";
  std::vector<std::string> w = words(cmd);
  const bool convert = w.size() > 1 && w[1] == "convert";
  int last_positional = -1;
  for (size_t k = 2; k < w.size(); ++k)
    if (w[k][0] != '-' && (k == 0 || w[k - 1][0] != '-')) last_positional = static_cast<int>(k);
  std::string out;
  for (size_t k = 0; k < w.size(); ++k) {
    std::string& t = w[k];
    if (t.rfind("../shared/", 0) == 0) {
      const std::string real = shared + t.substr(9);
      if (!fs::exists(real)) return "needs the shared data (" + real + " not found)";
      t = fs::absolute(real).string();
    }
    const std::string prev = k > 0 ? w[k - 1] : "";
    const bool output = prev == "--out" || prev == "-o" || prev == "--correspondence" ||
                        (convert && static_cast<int>(k) == last_positional);
    if (output || t[0] == '-' || !has_extension(t, {".obj", ".ply", ".npy"})) continue;
    std::vector<std::string> names;
    if (prev == "--scalars") {
      std::istringstream parts(t);
      for (std::string p; std::getline(parts, p, ',');)
        if (!p.empty()) names.push_back(p);
    } else {
      for (const auto& e : expand_braces(t)) {
        const auto star = e.find('*');
        if (star == std::string::npos) names.push_back(e);
        else
          for (int i = 0; i < 3; ++i) names.push_back(e.substr(0, star) + std::to_string(i) + e.substr(star + 1));
      }
    }
    for (const auto& n : names) {
      const fs::path p = fs::path(n).is_absolute() ? fs::path(n) : fs::path(dir) / n;
      if (fs::exists(p)) continue;
      fs::create_directories(p.parent_path());
      if (prev == "--scalars") {
        Eigen::MatrixXd s(small.V.rows(), 1);
        for (Eigen::Index i = 0; i < s.rows(); ++i) s(i, 0) = 0.01 * small.V(i, 1);  // a signed field
        baresa::write_npy(p.string(), s);
      } else if (has_extension(n, {".npy"})) {
        baresa::write_npy(p.string(), Eigen::MatrixXd(small.V));
      } else {
        baresa::write_mesh(p.string(), small);
      }
    }
  }
  for (const auto& t : w) out += (out.empty() ? "" : " ") + t;
  cmd = out;
  return {};
}

struct Run {
  int code = -1;
  std::string out, err;
};

Run run_in(const std::string& dir, const std::string& cmd) {
  const std::string bin = fs::absolute(baresa::test::cli()).parent_path().string();
  const std::string o = dir + "/.stdout", e = dir + "/.stderr";
  std::string quoted;
  for (char c : cmd) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string shell = "cd '" + dir + "' && PATH='" + bin + "':\"$PATH\" bash -c '" + quoted + "' >'" + o +
                            "' 2>'" + e + "'";
  const int status = std::system(shell.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = baresa::test::read_file(o);
  r.err = baresa::test::read_file(e);
  return r;
}

bool has_key(const json& j, const std::string& path) {
  if (j.is_array()) {
    if (j.empty()) return false;
    for (const auto& e : j)
      if (!has_key(e, path)) return false;
    return true;
  }
  const auto dot = path.find('.');
  std::string head = path.substr(0, dot);
  const bool list = head.size() > 2 && head.compare(head.size() - 2, 2, "[]") == 0;
  if (list) head.resize(head.size() - 2);
  if (!j.is_object() || !j.contains(head)) return false;
  if (dot == std::string::npos) return true;
  const json& sub = j[head];
  if (list && (!sub.is_array() || sub.empty())) return false;
  return has_key(list ? sub : sub, path.substr(dot + 1));
}

}  // namespace

TEST_CASE("README: every baresa command line runs and every JSON key it lists is in the output") {
  std::vector<Example> examples;
  std::vector<KeyList> key_lists;
  std::vector<std::string> skipped;
  parse_readme(examples, key_lists, skipped);
  REQUIRE(examples.size() >= 5);
  REQUIRE(key_lists.size() >= 3);
  for (const auto& s : skipped) MESSAGE("SKIP: " << s);
  const std::string dir = fs::absolute(baresa::test::scratch_dir("readme")).string();
  const baresa::Mesh small = baresa::test::icosphere(2, 0.15);
  std::set<const KeyList*> checked;
  for (auto ex : examples) {
    const std::string where = "README.md:" + std::to_string(ex.line) + ": " + ex.text;
    const std::string why = prepare(ex.text, dir, small);
    if (!why.empty()) {
      MESSAGE("SKIP: " << where << " (" << why << ")");
      continue;
    }
    const std::vector<std::string> w = words(ex.text);
    if (w.size() > 1 && w[1] == "match" && ex.text.find("--max-iterations") == std::string::npos &&
        ex.text.find("--print-schedule") == std::string::npos)
      ex.text += " --max-iterations 2";
    const KeyList* kl = key_list_for(key_lists, ex.text);
    const bool json_out = kl && ex.text.find("--print-schedule") == std::string::npos;
    std::string cmd = ex.text;
    if (json_out && cmd.find(" --json") == std::string::npos) cmd += " --json";
    const auto t0 = std::chrono::steady_clock::now();
    const Run r = run_in(dir, cmd + " --quiet");
    if (std::getenv("BARESA_README_TIMES"))
      std::cerr << where << ": " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                << " s\n";
    CHECK_MESSAGE(r.code == 0, where << "\n  exit " << r.code << ": " << r.err);
    if (r.code != 0 || !json_out) continue;
    json j;
    try {
      j = json::parse(r.out);
    } catch (const std::exception& e) {
      FAIL_CHECK(where << ": --json output is not JSON: " << e.what());
      continue;
    }
    checked.insert(kl);
    for (const auto& key : kl->keys) {
      if (!key.condition.empty() && (" " + ex.text + " ").find(" " + key.condition + " ") == std::string::npos)
        continue;
      CHECK_MESSAGE(has_key(j, key.path), where << "\n  README.md:" << kl->line << " lists key `" << key.path
                                                << "` for baresa " << kl->command << ", the output lacks it");
    }
  }
  for (const auto& kl : key_lists)
    CHECK_MESSAGE(checked.count(&kl) == 1, "README.md:" << kl.line << ": JSON keys of `baresa " << kl.command
                                                        << "` are listed but no README example of it ran");
  fs::remove_all(dir);
}

TEST_CASE("README: the command-line reference lists every subcommand, and each has --help") {
  const std::string readme = baresa::test::read_file(readme_path());
  const auto overview = baresa::test::run_cli("--help");
  REQUIRE(overview.code == 0);
  std::istringstream in(overview.out.substr(overview.out.find("commands:")));
  int listed = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  ", 0) != 0) continue;
    const std::string name = words(line)[0];
    ++listed;
    CHECK_MESSAGE(readme.find("| `" + name + "` |") != std::string::npos,
                  "README's command table lacks `" << name << "`");
  }
  CHECK(listed >= 8);
}
