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

int run_distance(Args& args) {
  const CommonOptions common = common_options(args);
  VarifoldOptions o;
  const auto sigma = args.option("--sigma");
  if (!sigma) throw UsageError("missing required option --sigma (kernel width in metres)");
  o.sigma = parse_double(*sigma, "--sigma");
  if (!(o.sigma > 0)) throw UsageError("--sigma: expected a positive number, got '" + *sigma + "'");
  o.kernel = orientation_kernel_from_string(args.option("--kernel", "varifold"));
  const bool truncate_flag = args.truncation(false);
  o.method = sum_method_from_string(args.option("--method", "auto"));
  o.truncation_radius = args.number_positive("--radius", 0.0);
  o.cluster_ratio = args.number_positive("--kappa", 0.0);
  o.grid_ratio = args.number_positive("--grid-ratio", 0.0);
  o.grid_order = static_cast<int>(args.integer_in("--grid-order", 0, 2, 16));
  if (o.grid_order % 2 != 0) throw UsageError("--grid-order: expected an even number, got " + std::to_string(o.grid_order));
  o.tolerance = args.number_positive("--tolerance", 0.0);
  if (truncate_flag || o.truncation_radius > 0) {
    if (o.method != SumMethod::Auto && o.method != SumMethod::Truncated &&
        o.method != SumMethod::ClusteredTruncated)
      throw UsageError("--truncate/--radius contradict --method " + std::string(to_string(o.method)));
    if (o.method == SumMethod::Auto) o.method = SumMethod::Truncated;
  }
  const std::string backend = args.option("--backend", "opencl");
  if (backend == "reference")
    o.compute.backend = Backend::Reference;
  else if (backend != "opencl")
    throw UsageError("--backend: expected 'opencl' or 'reference', got '" + backend + "'");
  const std::string precision = args.option("--precision", "fp32");
  if (precision == "fp64")
    o.compute.precision = Precision::Float64;
  else if (precision != "fp32")
    throw UsageError("--precision: expected 'fp32' or 'fp64', got '" + precision + "'");
  o.compute.device = common.device;
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected two meshes A and B (see --help)");

  const Mesh A = read_mesh(files[0]);
  const Mesh B = read_mesh(files[1]);
  if (o.compute.backend == Backend::OpenCL) {  // fp32 kernels: coordinates within range
    validate_precision(A.V, o.compute.precision, files[0]);
    validate_precision(B.V, o.compute.precision, files[1]);
  }
  const auto t0 = std::chrono::steady_clock::now();
  VarifoldKernel kernel(o);
  const auto target = kernel.prepare_target(B);
  const SumMethod method = target->method();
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
                        {"method", to_string(method)},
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

const CommandRegistration reg(
    {"distance", "kernel varifold / current distance D_sigma between two meshes",
     "usage: baresa distance A B --sigma S [--kernel varifold|current] [--method M]\n"
     "                       [--truncate|--dense] [--radius R] [--kappa K] [--tolerance T]\n"
     "                       [--grid-ratio K] [--grid-order P] [--precision fp32|fp64]\n"
     "                       [--backend opencl|reference] [--device SPEC]\n"
     "                       [--quiet] [--json]\n\n"
     "Reads meshes A and B (OBJ or PLY; any connectivity, resolution or holes) and prints\n"
     "the inner products <A,A>, <A,B>, <B,B>, the distance\n"
     "  D = <A,A> - 2<A,B> + <B,B>,  <S,T> = sum_ij a_i a_j exp(-|c_i-c_j|^2/S^2) k(n_i,n_j)\n"
     "over face centroids c, unit normals n and areas a, and sqrt(D).\n\n"
     "  --sigma S      kernel width in metres (required; the paper's evaluation uses 0.025)\n"
     "  --kernel K     varifold: k = (n.n')^2, unoriented (default); current: k = n.n'\n"
     "  --method M     auto (default): dense below 4000 target faces; grid where its\n"
     "                 guaranteed error meets --tolerance and it is cheaper (coarse sigma);\n"
     "                 truncated where truncation skips much (fine sigma); else dense.\n"
     "                 Or dense, truncated, grid (a grid Gauss transform of side\n"
     "                 sigma/K, Lagrange order P: |D~ - D| <= eps (|A| + |B|)^2 with eps\n"
     "                 computed; docs/multiscale.md), clustered (faces aggregated per cell of\n"
     "                 side sigma/K: exact orientation moments, approximated positions) or\n"
     "                 clustered+truncated\n"
     "  --tolerance T  auto and grid: accept a guaranteed |D~ - D| <= T <B,B> (> 0, default\n"
     "                 1e-3; measured errors are 1e-3..1e-4 of the guarantee)\n"
     "  --grid-ratio K grid side sigma/K (> 0; default: the cheapest meeting the tolerance)\n"
     "  --grid-order P grid interpolation points per axis (even, 2..16; default as above)\n"
     "  --truncate     the same as --method truncated\n"
     "  --radius R     truncation radius in units of sigma (> 0, default 4.01: the neglected\n"
     "                 Gaussian mass of a flat surface is 1e-7; implies truncation)\n"
     "  --kappa K      cluster cells of side sigma/K (> 0, default 8)\n"
     "  --precision P  fp32 (default: fp32 terms, double-float sums; an absolute error of a\n"
     "                 few 1e-9 <A,A> on D) or fp64 (double terms: 1e-4 relative on D even\n"
     "                 when D/<A,A> ~ 1e-7, near a match; slower, needs a device with fp64)\n"
     "  --backend B    opencl (default) or reference (plain C++ double precision, slow)\n"
     "  --device SPEC  OpenCL device index or name substring (see `baresa devices`)\n"
     "  --quiet, -q    no progress line on stderr\n"
     "  --json         print {\"aa\", \"ab\", \"bb\", \"distance\", \"sqrt_distance\", \"sigma\",\n"
     "                 \"kernel\", \"method\", \"clusters\", \"error_bound\" (the bound in words),\n"
     "                 \"bound\" (|D~ - D| <= bound), \"bound_relative\" (bound / D),\n"
     "                 \"grid_ratio\", \"grid_order\", \"truncate\", \"backend\",\n"
     "                 \"precision\", \"device\", \"seconds\", \"a\", \"b\"}\n"
     "                 (inner products and D in m^4: areas squared; sqrt_distance in m^2)\n\n"
     "The variant of the OpenCL kernel follows the device type; BARESA_VARIFOLD_VARIANT=cpu|gpu\n"
     "overrides it. Results are bitwise identical from run to run. Exit status: 0 success,\n"
     "2 bad input or usage, 1 device error.\n",
     run_distance});

}  // namespace
}  // namespace baresa::cli
