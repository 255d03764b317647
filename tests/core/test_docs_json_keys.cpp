// docs/commands.md names every key a command's --json prints: the keys of the output (at every
// depth) of one run of each command below are looked up as words in the command's part of the
// page (its "### baresa NAME" section, which is its --help, and the "- **`NAME ...`:**" items
// of the JSON lists). A key renamed or added in a command without the page is a failure here.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "test_shapes.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Every object key of `j` at every depth (array elements included).
void collect_keys(const json& j, std::set<std::string>& keys) {
  if (j.is_object())
    for (const auto& [k, v] : j.items()) {
      keys.insert(k);
      collect_keys(v, keys);
    }
  else if (j.is_array())
    for (const auto& e : j) collect_keys(e, keys);
}

// The text of docs/commands.md about command `name`: its "### baresa NAME" section and every
// list item whose bold label starts with `NAME (the JSON lists).
std::string command_text(const std::string& doc, const std::string& name) {
  std::string text;
  const auto at = doc.find("\n### baresa " + name + "\n");
  if (at != std::string::npos) text += doc.substr(at, doc.find("\n### ", at + 5) - at);
  const std::string label = "\n- **`" + name;
  for (auto p = doc.find(label); p != std::string::npos; p = doc.find(label, p + 1)) {
    const char next = doc[p + label.size()];
    if (next != '`' && next != ' ') continue;  // `register-sequence` is not `register`
    const auto end = std::min(doc.find("\n- ", p + 1), doc.find("\n\n", p + 1));
    text += doc.substr(p, end - p);
  }
  return text;
}

bool names_word(const std::string& text, const std::string& word) {
  return std::regex_search(text, std::regex("(^|[^A-Za-z0-9_])" + word + "($|[^A-Za-z0-9_])"));
}

}  // namespace

TEST_CASE("docs/commands.md names every key each command's --json prints") {
  const std::string doc = baresa::test::read_file(baresa::test::asset("../../docs/commands.md"));
  REQUIRE(doc.size() > 1000);
  const std::string dir = baresa::test::scratch_dir("docs-json-keys");
  const std::string a = dir + "/a.obj", b = dir + "/b.ply";
  baresa::write_mesh(a, baresa::test::icosphere(1, 0.2));
  baresa::write_mesh(b, baresa::test::icosphere(2, 0.21));
  const std::string model = "'" + baresa::test::asset("model_tetra") + "'";
  // name, arguments (before --json --quiet)
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"info", a},
      {"convert", a + " " + dir + "/c.ply"},
      {"devices", ""},
      {"distance", a + " " + b + " --sigma 0.1"},
      {"energy", a + " " + a},
      {"compare", a + " " + b + " --samples 500"},
      {"render", a + " " + b + " --out " + dir + "/r.png --size 64 --supersample 1"},
      {"scan", a + " --out " + dir + "/s.ply --voxel 0.05"},
      {"synth", "identities --resolution 500 --count 1 --out " + dir + "/ids"},
      {"synth", "scans --resolution 500 --count 1 --voxel 0.05 --out " + dir + "/scans"},
      {"model", "info " + model},
      {"register", model + " " + b + " --out " + dir + "/reg"},
      {"match", a + " " + b + " --out " + dir + "/m --schedule body-coarse --points 2 --max-iterations 2 --no-png"},
  };
  int keys_checked = 0;
  for (const auto& [name, arguments] : runs) {
    const auto r = baresa::test::run_cli(name + " " + arguments + " --json --quiet");
    INFO(name << " " << arguments << ": " << r.err);
    REQUIRE(r.code == 0);
    std::set<std::string> keys;
    collect_keys(json::parse(r.out), keys);
    CHECK(!keys.empty());
    const std::string text = command_text(doc, name);
    REQUIRE_MESSAGE(!text.empty(), "docs/commands.md has nothing about " << name);
    for (const auto& k : keys) {
      CHECK_MESSAGE(names_word(text, k), "baresa " << name << " --json prints \"" << k
                                                   << "\", docs/commands.md does not name it for " << name);
      ++keys_checked;
    }
  }
  CHECK(keys_checked > 60);
  fs::remove_all(dir);
}
