// Every umbrella header include/baresa/<component>.hpp compiles (this file includes them all)
// and lists every public header of its folder, so `#include <baresa/model.hpp>` gives the
// whole component.
#include <doctest/doctest.h>

#include <baresa/batch.hpp>
#include <baresa/cl.hpp>
#include <baresa/core.hpp>
#include <baresa/eval.hpp>
#include <baresa/h2.hpp>
#include <baresa/match.hpp>
#include <baresa/model.hpp>
#include <baresa/render.hpp>
#include <baresa/scan.hpp>
#include <baresa/synth.hpp>
#include <baresa/varifold.hpp>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("umbrella headers list every public header of their component") {
  const fs::path include = fs::path(baresa::test::asset("")).parent_path().parent_path().parent_path() / "include" / "baresa";
  REQUIRE(fs::is_directory(include));
  int components = 0;
  for (const auto& e : fs::directory_iterator(include)) {
    if (!e.is_directory()) continue;
    const std::string c = e.path().filename().string();
    const fs::path umbrella = include / (c + ".hpp");
    INFO(c);
    REQUIRE(fs::exists(umbrella));
    const std::string text = baresa::test::read_file(umbrella.string());
    for (const auto& h : fs::directory_iterator(e.path()))
      if (h.path().extension() == ".hpp")
        CHECK_MESSAGE(text.find("#include <baresa/" + c + "/" + h.path().filename().string() + ">") != std::string::npos,
                      umbrella.string() << " misses " << h.path().filename().string());
    ++components;
  }
  CHECK(components == 11);
}
