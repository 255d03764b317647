// `baresa eval --quick` end to end: the report holds every table available, the figures
// exist, the missing pieces are named; usage errors.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace baresa;

TEST_CASE("baresa eval --quick writes report.md, report.json and figures with Tables 1-4") {
  const std::string dir = test::scratch_dir("eval") + "/report";
  const auto r = test::run_cli("eval --quick --out " + dir + " --json --quiet");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto out = nlohmann::json::parse(r.out);
  const std::string md = test::read_file(dir + "/report.md");
  for (const char* heading : {"## Protocol", "## Table 1", "## Table 2", "### interpolation",
                              "### extrapolation", "## Table 3", "## Table 4", "## Figures"})
    CHECK_MESSAGE(md.find(heading) != std::string::npos, heading);
  CHECK(md.find("baresa eval --quick") != std::string::npos);  // the command that regenerates it

  const auto j = nlohmann::json::parse(test::read_file(dir + "/report.json"));
  CHECK(j["format"] == "baresa-eval-report");
  // Table 1: every scan registered by BaRe-ESA and vertex-space match, finite metrics, MSE.
  const auto& t1 = j["table1"]["rows"];
  REQUIRE(t1.size() == 2 * j["scans"].size());
  CHECK(j["table1"]["methods"] == nlohmann::json({"match (vertex space)", "BaRe-ESA"}));
  for (const auto& row : t1) {
    for (const char* k : {"mse", "hausdorff", "chamfer", "sqrt_varifold"}) {
      REQUIRE(row[k].is_number());
      CHECK(std::isfinite(row[k].get<double>()));
      CHECK(row[k].get<double>() >= 0);
    }
    CHECK(row["chamfer"].get<double>() <= row["hausdorff"].get<double>() * 2);
  }
  // Table 2: per sequence, interpolation by the two linear models, the vertex H2 geodesic and
  // BaRe-ESA (latent BVP); extrapolation by the two linear models and BaRe-ESA (shooting).
  int interp = 0, extrap = 0, geo = 0, bare = 0;
  for (const auto& row : j["table2"]["rows"]) {
    interp += row["task"] == "interpolation";
    extrap += row["task"] == "extrapolation";
    geo += row["method"] == "H2 geodesic (vertex space)";
    bare += row["method"] == "BaRe-ESA";
    CHECK(row["frames"].size() == 3);
  }
  // A BaRe-ESA run that fails (e.g. a shooting step that does not converge) is listed under
  // "missing" with its error instead of a row.
  int failed = 0;
  for (const auto& m : j["missing"]) failed += m.get<std::string>().rfind("failed: BaRe-ESA", 0) == 0;
  CHECK(interp == 8);  // 2 motions x 4 methods
  CHECK(extrap + failed == 6);  // 2 motions x 3 methods
  CHECK(geo == 2);
  CHECK(bare + failed == 4);
  CHECK(failed == j["missing"].size());
  CHECK(std::filesystem::exists(dir + "/model/model.json"));  // the trained model, reusable
  // Table 3: a row per task and method, the machine and device named.
  CHECK(j["table3"].size() >= 4);
  CHECK(!j["machine"]["cpu"].get<std::string>().empty());
  CHECK(!j["machine"]["device"].get<std::string>().empty());
  // Table 4: the latent linear model and BaRe-ESA on both tasks.
  CHECK(j["table4"]["rows"].size() == (failed == 2 ? 3 : 4));
  // Figures: the renders and the four line charts exist.
  CHECK(out["figures"].size() == 6);
  for (const auto& f : out["figures"]) {
    const std::string path = dir + "/" + f.get<std::string>();
    CHECK_MESSAGE(std::filesystem::exists(path), path);
    CHECK(std::filesystem::file_size(path) > 200);
  }
  CHECK(test::read_file(dir + "/figures/interpolation_chamfer.svg").find("polyline") != std::string::npos);

  CHECK(test::run_cli("eval --out " + dir + " --quiet").code == 2);          // neither --data nor --quick
  CHECK(test::run_cli("eval --quick --quiet").code == 2);                    // no --out
  CHECK(test::run_cli("eval --quick --out " + dir + " --model /nonexistent --quiet").code == 2);
  std::filesystem::remove_all(std::filesystem::path(dir).parent_path());
}
