// baresa distance A B --sigma S: kernel varifold / current inner products and distance.
#include <baresa/core/mesh_checks.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

// Above 80 lines: the option list, one library call (VarifoldKernel::breakdown) and the two
// printed forms of its result (--json and text), each a flat list of fields.
int run_distance(Args& args) {
  const CommonOptions common = common_options(args);
  VarifoldOptions o;
  const auto sigma = args.option("--sigma");
  if (!sigma) throw UsageError("missing required option --sigma (kernel width in metres)");
  o.sigma = parse_double(*sigma, "--sigma");
  o.kernel = orientation_kernel_from_string(args.option("--kernel", "varifold"));
  args.retired("--method", "--sum-method");
  const bool truncate_flag = args.truncation(false);
  o.sum_method = sum_method_from_string(args.option("--sum-method", "auto"));
  o.truncation_radius = args.number("--radius", 0.0);  // 0: the default (check_varifold_options)
  o.cluster_ratio = args.number("--kappa", 0.0);
  o.grid_ratio = args.number("--grid-ratio", 0.0);
  o.grid_order = args.int_value("--grid-order", 0);
  o.tolerance = args.number("--tolerance", 0.0);
  if (truncate_flag || o.truncation_radius > 0) o.sum_method = truncated_sum_method(o.sum_method);  // --truncate, --radius
  o.compute.backend = backend_from_string(args.option("--backend", "opencl"), "--backend");
  o.compute.precision = precision_from_string(args.option("--precision", "fp32"), "--precision");
  o.compute.device = common.device;
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected two meshes A and B (see --help)");
  check_varifold_options(o);  // the library's ranges, before any file is read

  const Mesh A = read_mesh(files[0]);
  const Mesh B = read_mesh(files[1]);
  if (o.compute.backend == Backend::OpenCL) {  // fp32 kernels: coordinates within range
    validate_precision(A.V, o.compute.precision, files[0], "--precision");
    validate_precision(B.V, o.compute.precision, files[1], "--precision");
  }
  const auto t0 = std::chrono::steady_clock::now();
  VarifoldKernel kernel(o);
  const auto target = kernel.prepare_target(B);
  const SumMethod method = target->sum_method();
  const bool truncated = method == SumMethod::Truncated || method == SumMethod::ClusteredTruncated;
  progress("distance: " + std::to_string(A.num_faces()) + " x " + std::to_string(B.num_faces()) +
           " faces, sigma " + *sigma + " m, " + to_string(o.kernel) + ", " + to_string(method) +
           " on " + kernel.device_name());
  const VarifoldBreakdown b = kernel.breakdown(A, *target);
  VarifoldOptions chosen = o;  // the grid's order and ratio as the target chose them
  chosen.grid_ratio = target->grid_ratio();
  chosen.grid_order = target->grid_order();
  const std::string bound_text = sum_method_error_bound(method, chosen);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double d = b.distance();
  const double sqrt_d = std::sqrt(std::max(d, 0.0));  // D >= 0; rounding may give -0

  if (common.json) {
    nlohmann::json j = {{"a", files[0]},
                        {"b", files[1]},
                        {"aa", b.ss},
                        {"ab", b.st},
                        {"bb", b.tt},
                        {"distance", d},
                        {"sqrt_distance", sqrt_d},
                        {"sigma", o.sigma},
                        {"kernel", to_string(o.kernel)},
                        {"truncate", truncated},
                        {"sum_method", to_string(method)},
                        {"clusters", target->num_clusters()},
                        {"error_bound", bound_text},
                        {"bound", b.error_bound},
                        {"bound_relative", d != 0 ? b.error_bound / std::abs(d) : 0.0},
                        {"grid_ratio", target->grid_ratio()},
                        {"grid_order", target->grid_order()},
                        {"backend", to_string(o.compute.backend)},
                        {"precision", to_string(o.compute.precision)},
                        {"device", kernel.device_name()},
                        {"seconds", seconds}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("<A,A>     %.12g\n", b.ss);
  std::printf("<A,B>     %.12g\n", b.st);
  std::printf("<B,B>     %.12g\n", b.tt);
  std::printf("D         %.12g\n", d);
  std::printf("sqrt(D)   %.12g\n", sqrt_d);
  if (b.error_bound > 0) std::printf("|D~ - D| <= %.3g (%.2g of D; %s)\n", b.error_bound, b.error_bound / std::abs(d), bound_text.c_str());
  std::printf("(<.,.> and D in m^4; sigma %g m, %s kernel, %s, %s, %s, %.3f s)\n", o.sigma,
              to_string(o.kernel), to_string(method),
              o.compute.backend == Backend::Reference ? "double"
                                                      : to_string(o.compute.precision),
              kernel.device_name().c_str(), seconds);
  return 0;
}

// --help: the "### baresa distance" section of docs/commands.md.
const CommandRegistration reg({"distance", "kernel varifold / current distance D_sigma between two meshes", "", run_distance});

}  // namespace
}  // namespace baresa::cli
