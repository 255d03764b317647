// The documentation and the binary agree: a test generated from README.md and every page in
// docs/ (docs/*.md, in name order after the README).
//
//  * Every `baresa ...` command line in a code block (fenced, or indented by four
//    spaces; "$ " prompts, "\" continuations and trailing "# comments" allowed) runs and
//    exits 0. Synopsis lines (with [options], A|B alternatives, "..." or upper-case
//    placeholders such as MESH or DIR) are not commands and are skipped.
//  * The lines of one page run in their order in one scratch folder per page, so later lines
//    can use the outputs of earlier ones. Input files a line names that do not exist yet are made up, small:
//    .obj/.ply a 162-vertex sphere of radius 0.15 m (one connectivity for all), .npy its
//    vertex array, or one scalar per vertex after --scalars; globs (frame_*.npy) and
//    {a,b} braces get three / each of their names. Paths under ../shared use the shared
//    data; where it is absent the line is skipped with a printed reason.
//  * `baresa match` lines get --max-iterations 2 appended unless they set it, to stay quick.
//  * Every JSON key list "JSON keys of `baresa CMD`: `k1`, `k2`, `obj.k3`, `list[].k4`, ..."
//    on any page is checked against the --json output of every example of that command on any
//    page (--json is appended when missing); a key followed by "(with `--opt`)" is checked
//    only when the example uses --opt. A key list without a runnable example fails.
//  * `<!-- readme-test: skip REASON -->` before a code block skips it (printing REASON); a
//    ```text block (quoted --help or output) is never run.
//  * BARESA_README_TIMES=1 prints the wall time of every line on stderr.
//  * Every relative link and picture of a page names a file that exists, and a link with an
//    #anchor into a page names one of its headings (GitHub's anchor rule).
//  * Every citation of a page in the sources (src, include, kernels, tests, bench, python):
//    `docs/theory.md §N[.M]` names a numbered section of docs/theory.md, and
//    `docs/PAGE.md "Heading"` a heading of that page; no source cites notes outside the
//    repository (MATH.md, PERFORMANCE.md).
// New pages and sections are picked up without changes here.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <iostream>
#include <filesystem>
#include <map>
#include <vector>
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
  std::string page;  // "README.md", "docs/reference.md"
  int line = 0;      // 1-based line where the command starts
  std::string text;
};

struct KeyList {
  std::string page;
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

// The source tree (tests/assets is two levels below it).
fs::path source_root() { return fs::path(baresa::test::asset("../..")).lexically_normal(); }

std::string readme_path() { return (source_root() / "README.md").string(); }

// README.md, then docs/*.md in name order, as paths relative to the source tree.
std::vector<std::string> doc_pages() {
  std::vector<std::string> pages = {"README.md"};
  std::vector<std::string> docs;
  const fs::path dir = source_root() / "docs";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".md") docs.push_back("docs/" + e.path().filename().string());
  std::sort(docs.begin(), docs.end());
  pages.insert(pages.end(), docs.begin(), docs.end());
  return pages;
}

// Runnable command lines and JSON key lists of one page.
void parse_page(const std::string& page, std::vector<Example>& examples, std::vector<KeyList>& key_lists,
                std::vector<std::string>& skipped) {
  std::istringstream in(baresa::test::read_file((source_root() / page).string()));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  bool fenced = false, skip_block = false, text_block = false;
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
      text_block = fenced && trim(t.substr(3)) == "text";  // ```text: quoted output or --help
      continue;
    }
    if (text_block) continue;
    const bool indented = l.rfind("    ", 0) == 0;
    if (!fenced && !indented) {
      // JSON key lists are prose paragraphs.
      static const std::regex head("JSON keys of `baresa ([a-z][a-z -]*)`:");
      std::smatch hm;
      if (std::regex_search(l, hm, head)) {
        KeyList kl;
        kl.page = page;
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
      skipped.push_back(page + ":" + std::to_string(start) + ": " + skip_reason);
      continue;
    }
    examples.push_back({page, start, cmd});
  }
}

// The key lists (of any page) of the command an example runs: those whose command name is the
// longest that starts the example ("synth scans" before "synth").
std::vector<const KeyList*> key_lists_for(const std::vector<KeyList>& lists, const std::string& cmd) {
  size_t best = 0;
  for (const auto& kl : lists)
    if ((cmd + " ").rfind("baresa " + kl.command + " ", 0) == 0) best = std::max(best, kl.command.size());
  std::vector<const KeyList*> out;
  for (const auto& kl : lists)
    if (best > 0 && kl.command.size() == best && (cmd + " ").rfind("baresa " + kl.command + " ", 0) == 0)
      out.push_back(&kl);
  return out;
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

TEST_CASE("README and docs: every baresa command line runs and every JSON key listed is in the output") {
  std::vector<Example> examples;
  std::vector<KeyList> key_lists;
  std::vector<std::string> skipped;
  const std::vector<std::string> pages = doc_pages();
  for (const auto& page : pages) parse_page(page, examples, key_lists, skipped);
  REQUIRE(examples.size() >= 5);
  REQUIRE(key_lists.size() >= 3);
  for (const auto& s : skipped) MESSAGE("SKIP: " << s);
  const baresa::Mesh small = baresa::test::icosphere(2, 0.15);
  std::set<const KeyList*> checked;
  std::map<std::string, std::string> scratch;  // page -> its scratch folder
  for (const auto& page : pages) {
    std::string tag = page;
    for (char& c : tag)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '-';
    scratch[page] = fs::absolute(baresa::test::scratch_dir("readme-" + tag)).string();
  }
  for (auto ex : examples) {
    const std::string dir = scratch[ex.page];
    const std::string where = ex.page + ":" + std::to_string(ex.line) + ": " + ex.text;
    const std::string why = prepare(ex.text, dir, small);
    if (!why.empty()) {
      MESSAGE("SKIP: " << where << " (" << why << ")");
      continue;
    }
    const std::vector<std::string> w = words(ex.text);
    if (w.size() > 1 && w[1] == "match" && ex.text.find("--max-iterations") == std::string::npos &&
        ex.text.find("--print-schedule") == std::string::npos)
      ex.text += " --max-iterations 2";
    const std::vector<const KeyList*> lists = key_lists_for(key_lists, ex.text);
    const bool json_out = !lists.empty() && ex.text.find("--print-schedule") == std::string::npos;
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
    for (const KeyList* kl : lists) {
      checked.insert(kl);
      for (const auto& key : kl->keys) {
        if (!key.condition.empty() && (" " + ex.text + " ").find(" " + key.condition + " ") == std::string::npos)
          continue;
        CHECK_MESSAGE(has_key(j, key.path), where << "\n  " << kl->page << ":" << kl->line << " lists key `"
                                                  << key.path << "` for baresa " << kl->command
                                                  << ", the output lacks it");
      }
    }
  }
  for (const auto& kl : key_lists)
    CHECK_MESSAGE(checked.count(&kl) == 1, kl.page << ":" << kl.line << ": JSON keys of `baresa " << kl.command
                                                    << "` are listed but no example of it ran");
  for (const auto& [page, dir] : scratch) fs::remove_all(dir);
}

TEST_CASE("README and docs: the command table and the reference cover every subcommand, and each has --help") {
  const std::string readme = baresa::test::read_file(readme_path());
  const std::string reference = baresa::test::read_file((source_root() / "docs/reference.md").string());
  REQUIRE_MESSAGE(!reference.empty(), "docs/reference.md is missing");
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
    CHECK_MESSAGE(reference.find("\n## `baresa " + name + "`\n") != std::string::npos,
                  "docs/reference.md has no section \"## `baresa " << name << "`\"");
    CHECK_MESSAGE(baresa::test::run_cli(name + " --help").code == 0, "baresa " << name << " --help fails");
  }
  CHECK(listed >= 8);
}

namespace {

// The headings of a page in order (the text after the #s, trimmed), outside fenced code.
std::vector<std::string> heading_list(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  bool fenced = false;
  for (std::string l; std::getline(in, l);) {
    if (trim(l).rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || l.empty() || l[0] != '#') continue;
    const auto start = l.find_first_not_of('#');
    if (start != std::string::npos && l[start] == ' ') out.push_back(trim(l.substr(start)));
  }
  return out;
}

// GitHub's anchor of a heading: lower case, spaces to '-', only letters, digits, '-' and '_'
// kept (bytes of non-ASCII characters are kept as they are); repeats get -1, -2, ...
std::set<std::string> heading_anchors(const std::string& text) {
  std::set<std::string> anchors;
  std::map<std::string, int> seen;
  for (const std::string& heading : heading_list(text)) {
    std::string a;
    for (char c : heading) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u >= 0x80 || std::isalnum(u) || c == '-' || c == '_') a += static_cast<char>(std::tolower(u));
      else if (c == ' ') a += '-';
    }
    const int n = seen[a]++;
    anchors.insert(n == 0 ? a : a + "-" + std::to_string(n));
  }
  return anchors;
}

// The headings of a page (text after the #s), for citations by name.
std::set<std::string> headings(const std::string& text) {
  const std::vector<std::string> list = heading_list(text);
  return std::set<std::string>(list.begin(), list.end());
}

// The text of a page without its code (fenced blocks and `inline code`), where links live.
std::string prose(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  bool fenced = false;
  for (std::string l; std::getline(in, l);) {
    if (trim(l).rfind("```", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    if (fenced) continue;
    bool code = false;
    for (char c : l) {
      if (c == '`') code = !code;
      else if (!code) out += c;
    }
    out += '\n';
  }
  return out;
}

}  // namespace

TEST_CASE("README and docs: every relative link and picture exists, every #anchor is a heading") {
  int links = 0, anchors = 0;
  for (const auto& page : doc_pages()) {
    const fs::path file = source_root() / page;
    const std::string text = prose(baresa::test::read_file(file.string()));
    static const std::regex link_re("!?\\[[^\\]]*\\]\\(([^)\\s]+)\\)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), link_re); it != std::sregex_iterator(); ++it) {
      const std::string target = (*it)[1];
      if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0) continue;
      const auto hash = target.find('#');
      const std::string path = target.substr(0, hash), anchor = hash == std::string::npos ? "" : target.substr(hash + 1);
      const fs::path resolved = path.empty() ? file : (file.parent_path() / path).lexically_normal();
      ++links;
      if (!fs::exists(resolved)) {
        CHECK_MESSAGE(false, page << ": link target " << target << " does not exist");
        continue;
      }
      if (anchor.empty()) continue;
      ++anchors;
      CHECK_MESSAGE(heading_anchors(baresa::test::read_file(resolved.string())).count(anchor) == 1,
                    page << ": link " << target << ": no heading with the anchor #" << anchor);
    }
  }
  CHECK(links >= 20);
  CHECK(anchors >= 10);
}

TEST_CASE("sources cite sections of the repository's own docs that exist") {
  const fs::path root = source_root();
  const std::string theory = baresa::test::read_file((root / "docs/theory.md").string());
  REQUIRE_MESSAGE(!theory.empty(), "docs/theory.md is missing");
  // Numbered sections of theory.md: "## 5. The latent ..." gives 5, "### 5.3 Registration" 5.3.
  std::set<std::string> numbers;
  for (const auto& h : headings(theory)) {
    static const std::regex num("^(\\d+(\\.\\d+)?)\\.?\\s");
    std::smatch m;
    if (std::regex_search(h, m, num)) numbers.insert(m[1]);
  }
  REQUIRE(numbers.count("5.5") == 1);
  static const std::regex theory_cite("docs/theory\\.md\\s+§\\s*(\\d+(\\.\\d+)?)(\\s*(-|–)\\s*(\\d+))?");
  static const std::regex named_cite("docs/([a-z_-]+\\.md),?\\s+\"([^\"]+)\"");
  int citations = 0;
  for (const char* top : {"src", "include", "kernels", "tests", "bench", "python", "fuzz", "examples"}) {
    if (!fs::is_directory(root / top)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / top)) {
      if (!e.is_regular_file()) continue;
      const std::string ext = e.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".cl" && ext != ".clh" && ext != ".py" && ext != ".h") continue;
      std::string text = baresa::test::read_file(e.path().string());
      const std::string rel = fs::relative(e.path(), root).string();
      // This test's own patterns are not citations.
      if (rel == "tests/core/test_readme.cpp") continue;
      // Comments wrap lines: join "//" continuations so a citation may span two lines.
      text = std::regex_replace(text, std::regex("\\n\\s*(//|#)\\s*"), " ");
      for (const std::string gone : {"MATH.md", "PERFORMANCE.md", "ARCHITECTURE.md"})
        CHECK_MESSAGE(text.find(gone) == std::string::npos, rel << " cites " << gone << ", which is not in the repository");
      for (auto it = std::sregex_iterator(text.begin(), text.end(), theory_cite); it != std::sregex_iterator(); ++it) {
        ++citations;
        CHECK_MESSAGE(numbers.count((*it)[1]) == 1, rel << ": docs/theory.md §" << (*it)[1] << " does not exist");
        if ((*it)[5].matched)
          CHECK_MESSAGE(numbers.count((*it)[5]) == 1, rel << ": docs/theory.md §" << (*it)[5] << " does not exist");
      }
      for (auto it = std::sregex_iterator(text.begin(), text.end(), named_cite); it != std::sregex_iterator(); ++it) {
        ++citations;
        const std::string page = (*it)[1], heading = (*it)[2];
        const std::string body = baresa::test::read_file((root / "docs" / page).string());
        if (body.empty()) {
          MESSAGE(rel << " cites docs/" << page << ", a docs page not in this tree");
          continue;
        }
        CHECK_MESSAGE(headings(body).count(heading) == 1, rel << ": docs/" << page << " has no heading \"" << heading << "\"");
      }
    }
  }
  CHECK(citations >= 30);
}
