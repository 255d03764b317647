#pragma once
// The options path_bench and shoot_bench share: the model, the body and its motions the paths
// are cut from, the frame rates, the identity, the interpolation half and the --json report.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "bench_main.hpp"

namespace baresa::bench {

struct MotionBenchOptions {
  std::string model_dir;                    // --model DIR
  std::string body_dir = makehuman_dir();   // --body DIR
  std::string motions = "test";             // --motions test|a,b
  std::vector<double> fps = {15, 60};       // --fps 15,60
  std::uint64_t identity_seed = 2026;       // --identity-seed S
  bool interpolation = true;                // --no-interpolation
  std::string json_path;                    // --json FILE

  // Reads option `a` when it is one of the above (its value from next()); false otherwise.
  template <class Next>
  bool read(const std::string& a, Next next) {
    if (a == "--model") model_dir = next();
    else if (a == "--body") body_dir = next();
    else if (a == "--motions") motions = next();
    else if (a == "--identity-seed") identity_seed = static_cast<std::uint64_t>(parse_int(next(), a, 0));
    else if (a == "--no-interpolation") interpolation = false;
    else if (a == "--json") json_path = next();
    else if (a == "--fps") {
      fps.clear();
      std::stringstream ss(next());
      std::string t;
      while (std::getline(ss, t, ',')) fps.push_back(parse_positive(t, a));
    } else {
      return false;
    }
    return true;
  }
};

}  // namespace baresa::bench
