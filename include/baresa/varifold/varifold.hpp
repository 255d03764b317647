#pragma once
// Kernel varifold and current data term (docs/theory.md §4):
//   <S,T> = Σ_{i∈S} Σ_{j∈T} a_i a_j exp(-|c_i - c_j|² / σ²) k(n_i, n_j),
//   D_σ(S,T) = <S,S> - 2 <S,T> + <T,T>,
// with k = (n·n')² (Varifold, unoriented) or k = n·n' (Current, oriented), and the gradient
// of D_σ with respect to S's vertices (through centroids, unit normals and areas), by the
// hand-derived adjoint. Two backends behind one interface (backend.hpp): OpenCL kernels and
// a plain double-precision C++ reference (the test oracle). The OpenCL kernels run in the
// precision of ComputeOptions::precision:
//   Float32 (default): fp32 terms, double-float accumulators. Fast; D has an absolute error
//           of a few 1e-9 <S,S>, so 1e-4 relative wherever D/<S,S> >= 1e-5.
//   Float64: the same kernels with double terms and sums (needs cl_khr_fp64). Use it near a
//           match, where D/<S,S> falls below 1e-5 (1e-4 relative measured at 7e-7).
// Host reduction in double in a fixed order: bitwise reproducible.
#include <baresa/core/backend.hpp>
#include <baresa/varifold/face_samples.hpp>
#include <baresa/core/mesh.hpp>
#include <memory>
#include <string>

namespace baresa {

enum class OrientationKernel { Varifold, Current };  // (n·n')² or n·n'

const char* to_string(OrientationKernel k);           // "varifold" / "current"
// Parses "varifold" / "current"; throws UsageError otherwise.
OrientationKernel orientation_kernel_from_string(const std::string& name);

// Which OpenCL kernel family runs. Auto: the BARESA_VARIFOLD_VARIANT environment variable
// ("cpu" or "gpu") if set, else by device type (GPU -> Gpu, anything else -> Cpu).
//   Cpu: 16 faces i per work-item as float16 lanes (fp64: 8 as double8), SoA, local size 1,
//        explicit fma, exp2
//        (docs/performance.md "Kernels on CPUs (PoCL)": PoCL vectorises only this form).
//   Gpu: one face i per work-item, work-groups of 64, source blocks staged in local memory.
enum class VarifoldVariant { Auto, Cpu, Gpu };
const char* to_string(VarifoldVariant v);

// How the double sums are evaluated. Every method has the same interface and an exact
// gradient of what it computes.
//   Dense: every pair of faces.
//   Truncated: skip pairs farther apart than truncation_radius·σ (spatially sorted blocks of
//     16 faces culled by bounding boxes; pairs a little farther may still be summed, and all
//     are when the boxes keep more than 60 % of the block pairs: the dense loop is faster then).
//   Clustered: faces are aggregated per cell of a grid of side h = σ/κ (κ = cluster_ratio):
//     a cluster carries its area, its area-weighted centroid and, exactly, its orientation
//     moment (Σ a n for the current, Σ a n nᵀ for the varifold), so only positions are
//     approximated. Error model: a face moved by δ to its cluster's centroid changes its kernel
//     values by O(δ/σ) at first order, which cancels over a cluster only where the orientation
//     is locally constant, leaving O((h/σ)²). Measured on bodies (bench/cluster_bench): the
//     varifold's D is within about 0.15/κ² relative; the current's is not (1e-2 to 2e-1 at
//     κ = 4..16), since a closed surface's current nearly cancels at coarse σ and what remains
//     is the first-order term the centroids drop. The target's clusters are built once (prepare_target); the source's
//     assignment of faces to clusters is fixed by the first evaluation of this kernel object
//     (its clusters then move with their faces), so the objective stays smooth for L-BFGS:
//     use one VarifoldKernel per optimisation stage, or reset_source_clusters().
//   ClusteredTruncated: clusters, and pairs of clusters beyond the truncation radius skipped.
//   Grid: a grid Gauss transform on the host (double precision, threads; docs/multiscale.md).
//     Every face's weight (a n for the current, a n nᵀ for the varifold) is spread onto the
//     p³ nodes around its centroid of a grid of spacing h = σ/κ (κ = grid_ratio, p =
//     grid_order) by tensor-product Lagrange interpolation, the charges are convolved with
//     the sampled Gaussian (separable, truncated at 3.5..5 σ: the radius at which the dropped
//     samples add <= 5 % to the bound, or truncation_radius if set) and read back with
//     the same weights. This is the exact double sum with K(x - y) replaced by its Lagrange
//     interpolant K~ in both points, the same K~ for <S,S>, <S,T> and <T,T>: D~ = |q_S - q_T|²
//     >= 0, and the gradient is the exact adjoint of D~. Error: |D~ - D| <= ε (|S| + |T|)²
//     (|S| the area of S), with ε >= sup |K~ - K| computed from p, κ and the radius
//     (sum_method_kernel_bound()); reported per evaluation as VarifoldBreakdown::error_bound.
//     Cost: O(p³) per face plus the grid convolution (nodes ~ (extent/h)³): cheap at coarse σ.
//   Auto: chosen from σ, the target and the tolerance (resolve_sum_method()).
enum class SumMethod { Auto, Dense, Truncated, Clustered, ClusteredTruncated, Grid };
// "auto", "dense", "truncated", "clustered", "clustered+truncated", "grid"
const char* to_string(SumMethod m);
// Parses the names above (also "both" for clustered+truncated); throws UsageError otherwise.
SumMethod sum_method_from_string(const std::string& name);
// The method of a sum asked to be truncated (skip pairs beyond the truncation radius): Auto
// becomes Truncated, Truncated and ClusteredTruncated stay; any other method contradicts the
// truncation (InputError naming it).
SumMethod truncated_sum_method(SumMethod method);

struct VarifoldOptions {
  double sigma = 0.0;  // kernel width in metres (> 0)
  OrientationKernel kernel = OrientationKernel::Varifold;
  SumMethod sum_method = SumMethod::Auto;
  // Older spelling of sum_method = Truncated: when true and sum_method is Auto, Truncated is used.
  bool truncate = false;
  // r in units of σ; 0 = default_truncation_radius() (neglected kernel mass < 1e-7).
  double truncation_radius = 0.0;
  // κ = σ / h for the clustered methods; 0 = default_cluster_ratio().
  double cluster_ratio = 0.0;
  ComputeOptions compute;
  VarifoldVariant variant = VarifoldVariant::Auto;
  // Grid: κ = σ / h of the grid and p, the Lagrange order (points per axis, even). 0 for
  // either: Auto (and Grid with a tolerance) choose the cheapest of κ in 4, 5, 6, 8, 10, 12 and
  // p in 4, 6, 8, 10 whose bound meets the tolerance; Grid without one takes κ = 6, p = 8.
  double grid_ratio = 0.0;
  int grid_order = 0;
  // Auto (and Grid with a tolerance): the largest accepted bound on |D~ - D| relative to
  // <T,T>, i.e. ε (2|T|)² <= tolerance·<T,T>; 0 = default_auto_tolerance().
  double tolerance = 0.0;
};

// κ used when VarifoldOptions::cluster_ratio is 0 (see its definition for the measurement).
double default_cluster_ratio();

// p used when VarifoldOptions::grid_order is 0 (8).
int default_grid_order();
// The tolerance used when VarifoldOptions::tolerance is 0: 1e-3, a guaranteed
// |D~ - D| <= 1e-3 <T,T> (what truncation at the default radius guarantees a 27k-face body at
// σ = 0.025; measured errors are 1e-3 to 1e-4 of the bounds, docs/multiscale.md).
double default_auto_tolerance();

// What the target looks like to Auto.
struct TargetSummary {
  long long faces = 0;
  double diagonal = 0.0;       // of the centroids' bounding box (metres)
  double area = 0.0;           // |T|
  double self_inner = 0.0;     // <T,T> on the grid (0: grid not evaluated)
  double grid_bound = 0.0;     // ε of the grid evaluated
  double grid_seconds = 0.0;   // estimated seconds of one grid E + gradient
  double dense_seconds = 0.0;  // estimated seconds of one dense (or truncated) E + gradient
};
// What Auto resolves to: Dense below 4000 target faces (cheap, and exact); Grid where its
// bound meets the tolerance, ε (2|T|)² <= tolerance·<T,T>, and its estimated cost is below
// a third of the OpenCL sums' (prepare_target() picks the cheapest order and ratio that meet
// it); else Truncated when the truncation radius is below a quarter of the diagonal (where it
// pays; its bound is reported, not tested against the tolerance); else Dense. Auto does not use the monopole clusters (their first-order error, see Clustered).
// The second overload has no grid summary (never Grid).
SumMethod resolve_sum_method(const VarifoldOptions& options, const TargetSummary& target);
SumMethod resolve_sum_method(const VarifoldOptions& options, long long target_faces,
                             double target_diagonal, long long target_clusters);
// ε of a method: |D~ - D| <= ε (|S| + |T|)² for every S and T. Dense 0 (floating-point
// rounding aside); Truncated exp(-r²) (each skipped kernel value is below it); Grid the
// bound on sup |K~ - K| (see Grid); Clustered 2 sup|∇K| √3 h = 2.97/κ (a face moved by at most
// the cell diagonal √3 h to its cluster's centroid), plus exp(-r²) when also truncated.
// Grid with grid_ratio 0 reports the ratio 6.
double sum_method_kernel_bound(SumMethod method, const VarifoldOptions& options);
// A one-line statement of the method's error bound (for --json and progress output).
std::string sum_method_error_bound(SumMethod method, const VarifoldOptions& options);

// r = sqrt(ln 1e7) = 4.01: a flat surface loses exp(-r²) = 1e-7 of its Gaussian mass beyond
// rσ, and no skipped pair has a kernel value above 1e-7. Tests and varifold_bench measure the
// error against the dense sum.
double default_truncation_radius();

// The three inner products of a distance evaluation.
struct VarifoldBreakdown {
  double ss = 0.0;  // <S,S>
  double st = 0.0;  // <S,T>
  double tt = 0.0;  // <T,T>
  // |D~ - D| <= error_bound: ε (|S| + |T|)² of the method (sum_method_kernel_bound()); 0
  // for dense sums (whose floating-point error varifold.hpp's header states).
  double error_bound = 0.0;
  double distance() const { return ss - 2.0 * st + tt; }
};

// The option ranges VarifoldKernel refuses when it is made, as an InputError "varifold: NAME
// must be ..., got V" (core/option_range.hpp): sigma > 0; truncation_radius, cluster_ratio,
// grid_ratio and tolerance >= 0 (0: the default); grid_order 0 (the default) or even in 2..16.
void check_varifold_options(const VarifoldOptions& options);

class VarifoldKernel {
 public:
  // Throws InputError for options out of range (check_varifold_options).
  explicit VarifoldKernel(VarifoldOptions options);
  ~VarifoldKernel();
  VarifoldKernel(const VarifoldKernel&) = delete;
  VarifoldKernel& operator=(const VarifoldKernel&) = delete;

  const VarifoldOptions& options() const { return options_; }
  // The variant that runs (Cpu or Gpu; resolved from Auto).
  VarifoldVariant variant() const;
  // "reference (double, CPU)" or the OpenCL device name.
  std::string device_name() const;

  double inner(const Mesh& S, const Mesh& T) const;     // <S,T>
  double distance(const Mesh& S, const Mesh& T) const;  // D_σ(S,T)
  VarifoldBreakdown breakdown(const Mesh& S, const Mesh& T) const;

  // A target with <T,T> computed once (per target, σ, kernel) and its device buffers kept.
  // Use it only with the kernel that prepared it (other options throw InputError).
  class Target;
  std::shared_ptr<const Target> prepare_target(const Mesh& T) const;

  // Clustered methods: forget the source's frozen face-to-cluster assignment (the next
  // evaluation fixes a new one from its source's positions).
  void reset_source_clusters() const;

  // D_σ(S,T) and, if gradient != nullptr, dD/dV_S (nV x 3), by the hand-derived adjoint.
  double distance(const Mesh& S, const Target& T, Vertices* gradient) const;
  VarifoldBreakdown breakdown(const Mesh& S, const Target& T, Vertices* gradient = nullptr) const;

  class Impl;

 private:
  VarifoldOptions options_;
  std::unique_ptr<Impl> impl_;
};

class VarifoldKernel::Target {
 public:
  ~Target();
  double self_inner() const { return tt_; }  // <T,T> (as the method computes it)
  // The samples the sums run over: the faces, or the clusters' pseudo-faces.
  const FaceSamples& samples() const { return samples_; }
  Eigen::Index num_faces() const { return faces_; }
  // The method used with this target (never Auto) and, for the clustered ones, the number of
  // clusters.
  SumMethod sum_method() const { return sum_method_; }
  long long num_clusters() const { return clusters_; }
  // |T| (the target's area) and ε of its method: an evaluation against S is within
  // ε (|S| + |T|)² of the dense D.
  double area() const { return area_; }
  double kernel_bound() const { return kernel_bound_; }
  // Grid: the grid's κ = σ/h and p (0 for the other methods).
  double grid_ratio() const { return grid_ratio_; }
  int grid_order() const { return grid_order_; }

  struct Device;  // OpenCL buffers and blocks (varifold_device.cpp)
  struct Grid;    // grid charges and field (varifold_grid.cpp)

 private:
  friend class VarifoldKernel;
  friend class VarifoldKernel::Impl;
  Target() = default;
  VarifoldOptions options_;  // those of the kernel that prepared it
  SumMethod sum_method_ = SumMethod::Dense;
  Eigen::Index faces_ = 0;
  long long clusters_ = 0;
  FaceSamples samples_;
  double tt_ = 0.0;
  double area_ = 0.0, kernel_bound_ = 0.0, grid_ratio_ = 0.0;
  int grid_order_ = 0;
  std::shared_ptr<Device> device_;
  std::shared_ptr<Grid> grid_;
};

}  // namespace baresa
