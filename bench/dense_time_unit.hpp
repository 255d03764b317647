#pragma once
// The registration benches' unit of time: one dense distance + gradient at σ = 0.025 m of a
// source (the model's template) against a scan, timed after a first, warming evaluation
// (kernel build, buffers). Registration times are reported as multiples of it, so they
// compare across machines.
#include <baresa/core/mesh.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>

namespace baresa::bench {

inline double dense_unit_seconds(const Mesh& source, const Mesh& scan) {
  VarifoldOptions dvo;
  dvo.sigma = 0.025;
  dvo.sum_method = SumMethod::Dense;
  const VarifoldKernel dk(dvo);
  const auto dt = dk.prepare_target(scan);
  Vertices dg;
  dk.distance(source, *dt, &dg);  // warm
  const auto t = std::chrono::steady_clock::now();
  dk.distance(source, *dt, &dg);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace baresa::bench
