// Random generation in the evaluation (report.hpp: generation_summary).
#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/generation.hpp>
#include <chrono>
#include <limits>

#include "eval/cell_store.hpp"

namespace baresa::eval {

GenerationSummary generation_summary(const LatentModel& model, const std::vector<Eigen::VectorXd>& codes,
                                     const EvalProtocol& protocol, const std::string& device,
                                     CellStore* store) {
  auto compute = [&]() {
    nlohmann::json cell;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      GenerationOptions o;
      o.count = protocol.generation_count;
      o.seed = protocol.generation_seed;
      o.steps = protocol.generation_steps;
      o.geodesic_iterations = protocol.generation_geodesic_iterations;
      o.compute = ComputeOptions{Backend::OpenCL, Precision::Float64, device};
      o.progress = false;
      const GenerationResult r = generate_bodies(model, codes, o);
      // How far each body is from the bodies it was fitted to: a body on top of a fit is a copy.
      std::vector<Vertices> fits;
      for (const auto& c : codes) fits.push_back(model.decode(c));
      nlohmann::json nearest = nlohmann::json::array(), residual = nlohmann::json::array();
      for (const auto& b : r.bodies) {
        const Vertices q = model.decode(b.code);
        double best = std::numeric_limits<double>::infinity();
        for (const auto& f : fits) best = std::min(best, (q - f).rowwise().norm().mean());
        nearest.push_back(best);
        residual.push_back(b.max_relative_residual);
      }
      cell = {{"generated", r.bodies.size()}, {"nearest_fit", nearest}, {"residual", residual}};
    } catch (const DeviceError&) {
      throw;
    } catch (const Error& e) {
      cell = {{"failure", e.what()}, {"generated", 0}};
    }
    cell["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return cell;
  };
  const std::string key = "generation/" + std::to_string(codes.size()) + " codes";
  const nlohmann::json cell = store ? store->get(key, compute) : compute();
  GenerationSummary g;
  g.requested = protocol.generation_count;
  g.fitted_codes = static_cast<int>(codes.size());
  g.generated = cell["generated"].get<int>();
  if (cell.contains("failure")) g.failure = cell["failure"].get<std::string>();
  if (cell.contains("nearest_fit")) g.nearest_fit = cell["nearest_fit"].get<std::vector<double>>();
  if (cell.contains("residual")) g.residual = cell["residual"].get<std::vector<double>>();
  g.seconds = cell["seconds"].get<double>();
  progress("eval: generation: " + std::to_string(g.generated) + " of " + std::to_string(g.requested) +
           " bodies" + (g.failure.empty() ? "" : ", FAILED: " + g.failure));
  return g;
}

}  // namespace baresa::eval
