// `baresa eval --quick` end to end: the report holds every table, failed cells keep their rows
// and set the exit status, the figures exist; a run that is interrupted resumes from its
// stored cells and gives the same numbers bit for bit as a clean run; usage errors.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include <baresa/core/error.hpp>
#include <baresa/eval/evaluation_run.hpp>
#include <baresa/eval/report.hpp>
#include <functional>
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

// report.json without what differs between runs: seconds, the command's --out, stages.
nlohmann::json numbers(nlohmann::json j) {
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& v) {
    if (v.is_object()) {
      for (const char* k : {"seconds", "mean_seconds", "total_seconds", "stages", "command", "model"})
        v.erase(k);
      for (auto& [k, x] : v.items()) strip(x);
    } else if (v.is_array()) {
      for (auto& x : v) strip(x);
    }
  };
  strip(j);
  j.erase("table3");  // seconds only
  return j;
}

}  // namespace

TEST_CASE("baresa eval --quick: every table, failures counted, resumed run equal to a clean one") {
  const std::string root = test::scratch_dir("eval");
  const std::string dir = root + "/report";
  const auto r = test::run_cli("eval --quick --out " + dir + " --json --quiet");
  INFO(r.err);
  REQUIRE((r.code == 0 || r.code == 3));
  const auto out = nlohmann::json::parse(r.out);
  // Exit status 3 exactly when a cell failed; the report's first line says which.
  CHECK((r.code == 3) == !out["failed"].empty());
  const std::string md = test::read_file(dir + "/report.md");
  const std::string first_line = md.substr(0, md.find('\n'));
  if (out["failed"].empty()) CHECK(first_line.rfind("Every cell filled", 0) == 0);
  else CHECK(first_line.find(std::to_string(out["failed"].size()) + " of ") != std::string::npos);
  for (const char* heading : {"## Stages", "## Protocol", "## Table 1", "## Table 2", "## Table 3",
                              "## Table 4", "## Motion transfer", "## Random generation", "## Figures"})
    CHECK_MESSAGE(md.find(heading) != std::string::npos, heading);
  CHECK(md.find("baresa eval --quick") != std::string::npos);  // the command that regenerates it
  // The metric every latent method ran under is named (the paper's weights or a chosen one).
  CHECK(md.find("split H2 metric (a0, a1, b1, c1, d1, a2) = (") != std::string::npos);
  CHECK(out["stages"].size() == 8);

  const auto j = nlohmann::json::parse(test::read_file(dir + "/report.json"));
  CHECK(j["format"] == "baresa-eval-report");
  // Table 1: every scan (test-motion frames and unseen poses) by every method, failures as rows.
  const std::vector<std::string> t1methods = {"BaRe-ESA latent fit", "BaRe-ESA + refinement",
                                              "match (vertex space)", "floor (projection of the truth)"};
  CHECK(j["table1"]["methods"] == nlohmann::json(t1methods));
  const auto& t1 = j["table1"]["rows"];
  REQUIRE(t1.size() == 4 * j["scans"].size());
  int unseen = 0;
  for (const auto& s : j["scans"]) unseen += s["set"] == "unseen pose";
  CHECK(unseen == 2);
  int t1failed = 0;
  for (const auto& row : t1) {
    if (!row["failure"].is_null()) {
      ++t1failed;
      continue;
    }
    for (const char* k : {"vertex_error", "mse", "hausdorff", "chamfer", "sqrt_varifold"}) {
      REQUIRE(row[k].is_number());
      CHECK(row[k].get<double>() >= 0);
    }
    CHECK(row["chamfer"].get<double>() <= row["hausdorff"].get<double>() * 2);
  }
  // The floor is the least-squares projection: on every scan no registration is closer to the
  // truth in mean squared vertex error than the floor (up to the alternation's convergence).
  for (size_t s = 0; s < j["scans"].size(); ++s) {
    const auto& floor = t1[4 * s + 3];
    REQUIRE(floor["failure"].is_null());
    for (int m = 0; m < 2; ++m)
      if (t1[4 * s + m]["failure"].is_null())
        CHECK(t1[4 * s + m]["mse"].get<double>() >= 0.98 * floor["mse"].get<double>());
  }
  REQUIRE(j["table1"]["means"].size() == 2);
  CHECK(j["table1"]["means"][0]["set"] == "scans of test-motion frames");
  for (const auto& set : j["table1"]["means"])
    for (const auto& m : set["methods"]) CHECK(m["scans"].get<int>() + m["failed"].get<int>() <= 2);  // 2 scans per set
  // Table 2: ground-truth inputs by four methods (the vertex H2 geodesic interpolates only), scan
  // inputs (the first window's scans in the quick protocol) by the two latent ones; every row
  // has all five window positions or a failure.
  int gt = 0, scans = 0, t2failed = 0;
  for (const auto& row : j["table2"]["rows"]) {
    (row["input"] == "ground truth" ? gt : scans) += 1;
    if (!row["failure"].is_null()) {
      ++t2failed;
      continue;
    }
    CHECK(row["frames"].size() == 5);
  }
  CHECK(gt == 2 * (4 + 3));
  CHECK(scans == 2 + 2);
  CHECK(j["failed"].size() == static_cast<size_t>(t1failed + t2failed) +
                                  (j["generation"]["failure"].is_null() ? 0 : 1) + [&] {
                                    size_t n = 0;
                                    for (const auto& t : j["transfer"]) n += !t["failure"].is_null();
                                    return n;
                                  }());
  // Table 4: for each task and input, both methods over the same windows.
  for (size_t i = 0; i + 1 < j["table4"]["rows"].size(); i += 2) {
    const auto& a = j["table4"]["rows"][i];
    const auto& b = j["table4"]["rows"][i + 1];
    CHECK(a["task"] == b["task"]);
    CHECK(a["input"] == b["input"]);
    CHECK(a["sequences"] == b["sequences"]);
    CHECK(a["sequences"].get<int>() + std::max(a["failed"].get<int>(), b["failed"].get<int>()) <= 2);
  }
  CHECK(j["table4"]["rows"].size() == 8);
  CHECK(j["transfer"].size() == 2 * 3);
  CHECK(j["generation"]["requested"] == 2);
  CHECK(fs::exists(dir + "/model/model.json"));  // the trained model, reusable
  CHECK(!j["machine"]["cpu"].get<std::string>().empty());
  // Figures: the renders and the four line charts exist.
  CHECK(out["figures"].size() == 6);
  for (const auto& f : out["figures"]) {
    const std::string path = dir + "/" + f.get<std::string>();
    CHECK_MESSAGE(fs::exists(path), path);
    CHECK(fs::file_size(path) > 200);
  }

  // An interrupted run: the model and every other cell gone, as if killed half way (cells are
  // written atomically, so a killed run leaves whole cells). The rerun trains again, recomputes
  // the missing cells, reuses the rest, and gives the same numbers bit for bit.
  const std::string resumed = root + "/resumed";
  fs::create_directories(resumed + "/cells");
  int kept = 0, index = 0;
  for (const auto& e : fs::directory_iterator(dir + "/cells")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("model", 0) == 0 || index++ % 2 == 0) continue;
    fs::copy_file(e.path(), resumed + "/cells/" + name);
    ++kept;
  }
  REQUIRE(kept > 10);
  const auto r2 = test::run_cli("eval --quick --out " + resumed + " --json --quiet");
  INFO(r2.err);
  REQUIRE(r2.code == r.code);
  const auto out2 = nlohmann::json::parse(r2.out);
  CHECK(out2["cells_reused"].get<int>() == kept);
  CHECK(out2["cells_computed"].get<int>() > 0);
  const auto j2 = nlohmann::json::parse(test::read_file(resumed + "/report.json"));
  CHECK(numbers(j2) == numbers(j));
  // A rerun of a finished run computes nothing.
  const auto r3 = test::run_cli("eval --quick --out " + resumed + " --json --quiet");
  REQUIRE(r3.code == r.code);
  CHECK(nlohmann::json::parse(r3.out)["cells_computed"] == 0);

  // The README block is written from report.json alone.
  const auto block = test::run_cli("eval --readme " + dir + " --figure-prefix docs/results/");
  REQUIRE(block.code == 0);
  CHECK(block.out.find("**Table 1: registration of raw scans**") != std::string::npos);
  CHECK(block.out.find("](docs/results/figures/registrations.png)") != std::string::npos);

  CHECK(test::run_cli("eval --out " + dir + " --quiet").code == 2);          // neither --data nor --quick
  CHECK(test::run_cli("eval --quick --quiet").code == 2);                    // no --out
  CHECK(test::run_cli("eval --quick --full-size --out " + dir + " --quiet").code == 2);
  CHECK(test::run_cli("eval --quick --out " + dir + " --model /nonexistent --quiet").code == 2);
  // A non-empty folder that is not an evaluation's is refused before any work.
  fs::create_directories(root + "/other");
  std::ofstream(root + "/other/keep.txt") << "mine";
  CHECK(test::run_cli("eval --quick --out " + root + "/other --quiet").code == 2);
  CHECK(fs::exists(root + "/other/keep.txt"));
  fs::remove_all(root);
}

TEST_CASE("the README's results block is the one the checked-in report gives") {
  const std::string repo = test::asset("../..");
  const std::string readme = test::read_file(repo + "/README.md");
  const std::string begin = "<!-- results:", end = "<!-- end of results -->\n";
  const auto a = readme.find(begin), b = readme.find(end);
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  const std::string block = readme.substr(a, b + end.size() - a);
  const std::string report = test::read_file(repo + "/docs/results/report.json");
  CHECK(block == eval::readme_results_block(report, "docs/results/"));
  // Every figure it names is checked in.
  for (const char* f : {"docs/results/figures/registrations.png", "docs/results/figures/interpolation_chamfer.svg"})
    if (block.find(f) != std::string::npos) CHECK_MESSAGE(fs::exists(repo + "/" + f), f);
}

TEST_CASE("the README's block of a report folder is the block of its report.json, its figures under the folder") {
  const std::string results = test::asset("../../docs/results");
  const std::string report = test::read_file(results + "/report.json");
  CHECK(eval::readme_results_block_of_folder(results) == eval::readme_results_block(report, results + "/"));
  CHECK(eval::readme_results_block_of_folder(results, std::string("docs/results/")) ==
        eval::readme_results_block(report, "docs/results/"));
  CHECK_THROWS_AS(eval::readme_results_block_of_folder(results + "/no-such-folder"), InputError);
}

TEST_CASE("evaluation_command: the options that differ from the protocol's, the device quoted, --out last") {
  eval::EvaluationRunOptions o;
  o.out = "build/eval";
  o.quick = true;
  CHECK(eval::evaluation_command(o) == "baresa eval --quick --out build/eval");
  o.quick = false;
  o.data = "../shared/data/makehuman";
  o.full_size = true;
  o.model = "m";
  o.identities = 3;
  o.samples = 1000;
  o.unseen = 0;  // 0 differs from the protocol's (-1: its own)
  o.device = "pthread cpu";
  CHECK(eval::evaluation_command(o) ==
        "baresa eval --data ../shared/data/makehuman --full-size --model m --identities 3 --samples 1000 --unseen 0 "
        "--device 'pthread cpu' --out build/eval");
}
