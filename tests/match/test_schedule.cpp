// Schedules: the built-ins parse, JSON round trips, and bad files fail with one-line
// InputErrors that name the file.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/match/schedule.hpp>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "test_support.hpp"

using namespace baresa;

TEST_CASE("built-in schedules parse and round-trip through JSON") {
  REQUIRE(!builtin_schedule_names().empty());
  for (const auto& name : builtin_schedule_names()) {
    const Schedule s = builtin_schedule(name);
    CHECK(s.name == name);
    CHECK(!s.description.empty());
    REQUIRE(!s.stages.empty());
    for (const auto& st : s.stages) {
      CHECK(st.sigma > 0);
      CHECK(st.lambda > 0);
      CHECK(st.points >= 2);
    }
    const Schedule r = parse_schedule(to_json(s), "round trip");
    REQUIRE(r.stages.size() == s.stages.size());
    CHECK(r.sigma_unit == s.sigma_unit);
    for (std::size_t i = 0; i < s.stages.size(); ++i) {
      CHECK(r.stages[i].sigma == s.stages[i].sigma);
      CHECK(r.stages[i].lambda == s.stages[i].lambda);
      CHECK(r.stages[i].kernel == s.stages[i].kernel);
      CHECK(r.stages[i].iterations == s.stages[i].iterations);
      CHECK(r.stages[i].points == s.stages[i].points);
      CHECK(r.stages[i].tolerance == s.stages[i].tolerance);
    }
    CHECK(load_schedule(name).stages.size() == s.stages.size());
  }
}

TEST_CASE("schedule defaults, units and errors") {
  const Schedule s = parse_schedule(
      R"({"sigma_unit": "diagonal", "stages": [{"sigma": 0.1, "lambda": 10, "points": 3},
          {"sigma": 0.05, "lambda": 100, "kernel": "varifold"}]})",
      "inline");
  REQUIRE(s.stages.size() == 2);
  CHECK(s.stages[0].kernel == OrientationKernel::Current);
  CHECK(s.stages[1].points == 3);  // inherited from the previous stage
  CHECK(s.stages[1].iterations == 100);
  CHECK(s.stages[1].kernel == OrientationKernel::Varifold);
  CHECK(s.sigma_metres(s.stages[0], 2.0) == doctest::Approx(0.2));

  auto bad = [](const std::string& text) {
    try {
      parse_schedule(text, "my.json");
    } catch (const InputError& e) {
      const std::string m = e.what();
      CHECK(m.rfind("my.json: ", 0) == 0);
      CHECK(m.find('\n') == std::string::npos);
      return true;
    }
    return false;
  };
  CHECK(bad("{"));
  CHECK(bad("[]"));
  CHECK(bad(R"({"stages": []})"));
  CHECK(bad(R"({"stages": [{"lambda": 1}]})"));
  CHECK(bad(R"({"stages": [{"sigma": -1, "lambda": 1}]})"));
  CHECK(bad(R"({"stages": [{"sigma": 1, "lambda": 1, "kernel": "gauss"}]})"));
  CHECK(bad(R"({"stages": [{"sigma": 1, "lambda": 1, "points": 1}]})"));
  CHECK(bad(R"({"stages": [{"sigma": 1, "lambda": 1, "iterations": 2.5}]})"));
  CHECK(bad(R"({"stages": [{"sigma": 1, "lambda": 1, "sgima": 2}]})"));
  CHECK(bad(R"({"sigma_unit": "feet", "stages": [{"sigma": 1, "lambda": 1}]})"));

  // A renamed key fails with its new name (not "unknown key"): N is "points", the sums' method
  // "sum_method".
  for (const auto& [old_key, new_key] : std::vector<std::pair<std::string, std::string>>{
           {"steps", "points"}, {"method", "sum_method"}}) {
    const std::string text = R"({"stages": [{"sigma": 1, "lambda": 1, ")" + old_key + R"(": 3}]})";
    CHECK_THROWS_WITH_AS(parse_schedule(text, "my.json"),
                         ("my.json: stage 0: \"" + old_key + "\" is now \"" + new_key + "\"").c_str(), InputError);
  }
  CHECK(parse_schedule(R"({"stages": [{"sigma": 1, "lambda": 1, "points": 4, "sum_method": "dense"}]})", "my.json")
            .stages[0].points == 4);

  CHECK_THROWS_AS(builtin_schedule("no-such-schedule"), InputError);
  CHECK_THROWS_AS(load_schedule("no-such-schedule"), InputError);
  CHECK_THROWS_AS(load_schedule("/nonexistent/dir/s.json"), InputError);

  const std::string dir = baresa::test::scratch_dir("schedule");
  const std::string path = dir + "/s.json";
  std::ofstream(path) << R"({"name": "mine", "stages": [{"sigma": 0.3, "lambda": 5}]})";
  const Schedule f = load_schedule(path);
  CHECK(f.name == "mine");
  CHECK(f.stages[0].sigma == 0.3);
  std::filesystem::remove_all(dir);
}
