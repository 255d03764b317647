#pragma once
// Internals of the varifold component shared by its .cpp files (and its tests).
#include <baresa/varifold/face_samples.hpp>
#include <baresa/varifold/varifold.hpp>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

namespace baresa::varifold_detail {

// dD/dc, dD/dn, dD/da per face of S.
struct FaceGradient {
  FacePoints dc, dn;
  Eigen::VectorXd da;
};

constexpr double kNoCutoff = std::numeric_limits<double>::infinity();

// --- Double-precision reference (the oracle) ---------------------------------------------
// Σ_i Σ_j X.a_i Y.a_j exp(-|c_i-c_j|²/σ²) k(n_i,n_j) over pairs with |c_i-c_j| <= cutoff
// (metres). Rows run in parallel, their sums are added in row order: reproducible.
double reference_inner(const FaceSamples& X, const FaceSamples& Y, double sigma,
                       OrientationKernel kernel, double cutoff = kNoCutoff);
// <S,S>, <S,T> and, if grad != nullptr, the per-face gradient of D = <S,S> - 2<S,T> + <T,T>:
//   dD/da_i = 2 Σ_j w_j K_ij k_ij,  dD/dc_i = -(4 a_i/σ²) Σ_j w_j K_ij k_ij (c_i - x_j),
//   dD/dn_i = 2 a_i Σ_j w_j K_ij k'(n_i·m_j) m_j,
// with j over S (w_j = a_j) and T (w_j = -b_j).
void reference_distance(const FaceSamples& S, const FaceSamples& T, double sigma,
                        OrientationKernel kernel, double cutoff, double& ss, double& st,
                        FaceGradient* grad);

// --- Spatial blocks (truncation, and the face order the OpenCL kernels use) -------------
// A permutation of the points by recursive bisection along the longest axis of their
// bounding box, splitting at multiples of `align`: every aligned run of `align` (or a
// divisor of it) consecutive points is spatially compact. Deterministic.
std::vector<int> bisection_order(const FacePoints& points, int align);

struct Box {
  Eigen::Vector3d lo, hi;
};
// Bounding boxes of consecutive runs of `block` points of points[order[...]].
std::vector<Box> block_boxes(const FacePoints& points, const std::vector<int>& order, int block);
// Squared distance between boxes: per axis the gap between the intervals (0 where they overlap).
inline double box_distance2(const Box& a, const Box& b) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max(std::max(a.lo[k] - b.hi[k], b.lo[k] - a.hi[k]), 0.0);
    d2 += gap * gap;
  }
  return d2;
}

// For every i-block, the source blocks whose boxes lie within `cutoff` (CSR: begin has
// ni+1 entries). Source boxes of several sets are passed concatenated, in kernel order.
struct InteractionList {
  std::vector<int> begin, blocks;
  long long pairs_of_blocks() const { return static_cast<long long>(blocks.size()); }
};
InteractionList interaction_list(const std::vector<Box>& i_blocks,
                                 const std::vector<Box>& source_blocks, double cutoff);

// --- Clusters (multiscale sums at coarse σ) -------------------------------------------
// Faces are grouped by the grid cell (side `cell`) of their centroid. A cluster I carries its
// area A_I = Σ a_i, its area-weighted centroid C_I and, exactly, its orientation moment:
// N_I = Σ a_i n_i (current) or T_I = Σ a_i n_i n_iᵀ (varifold, since
// Σ_ij a_i b_j (n_i·m_j)² = <T_I, T'_J>_F). Only positions are approximated (c_i -> C_I).
struct FaceClustering {
  std::vector<int> cluster;  // per face; -1 for zero-area faces (they contribute nothing)
  int count = 0;
  double cell = 0.0;
};
FaceClustering cluster_faces(const FaceSamples& s, double cell);

// The clusters as pseudo-faces any kernel sum accepts: current, one per cluster
// (c = C_I, a n = N_I); varifold, three per cluster (c = C_I, (a, n) the eigenpairs of T_I).
struct ClusterSamples {
  FaceSamples samples;                 // pseudo-faces, cluster-major
  FacePoints centroid;                 // C_I
  Eigen::VectorXd area;                // A_I
  std::vector<Eigen::Matrix3d> frames;  // varifold: eigenvectors of T_I (columns)
  OrientationKernel kernel = OrientationKernel::Varifold;
};
ClusterSamples aggregate_clusters(const FaceSamples& s, const FaceClustering& c,
                                  OrientationKernel kernel);
// Chain rule from the pseudo-faces' gradient (dc, dn, da) to the faces' (exact for the
// clustered objective, with the face-to-cluster assignment held fixed).
FaceGradient cluster_pullback(const FaceSamples& s, const FaceClustering& c,
                              const ClusterSamples& cs, const FaceGradient& pseudo);

}  // namespace baresa::varifold_detail

namespace baresa::cl {
class Context;
class Buffer;
}  // namespace baresa::cl

namespace baresa::varifold_detail {

// Source block size of both kernel variants (sources per fp32 partial sum).
constexpr int kSourceBlock = 32;
// ... of the truncated kernels: 16 sources per block box (on a 27k-face body at σ = 0.025 m,
// 1.9x the pairs within the cutoff are summed instead of 2.3x with 32).
constexpr int kTruncatedSourceBlock = 16;

// The frame every face of one evaluation is expressed in on the device: coordinates
// (c - origin)·scale with scale = sqrt(log2 e)/σ, so that exp2(-|Δ|²) = exp(-|c-c'|²/σ²);
// weights log2(a / area_ref) with area_ref a power of two (exact rescaling). Fixed per target.
struct DeviceFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double scale = 1.0;
  double area_ref = 1.0;
  bool fp64 = false;  // terms in double (Precision::Float64): weights not rounded to fp32
};

// Faces i as kernel lanes: SoA (c_x c_y c_z n_x n_y n_z) x npad in the frame, in `order`.
struct LaneSet {
  std::vector<double> data;  // uploaded as the kernels' real type
  int n = 0, npad = 0;
  std::vector<Box> group_boxes;  // per group of lanes (metres)
};

// The OpenCL side of VarifoldKernel.
class DeviceEngine {
 public:
  DeviceEngine(const VarifoldOptions& options, VarifoldVariant variant);
  ~DeviceEngine();
  std::string device_name() const;

  // Sorts and uploads T (its frame, order, sources, boxes).
  std::shared_ptr<VarifoldKernel::Target::Device> layout(const FaceSamples& T) const;
  // layout(T) and <T,T>.
  std::shared_ptr<VarifoldKernel::Target::Device> prepare(const FaceSamples& T, double& tt) const;
  // <S,T> for a T prepared by prepare().
  double inner(const FaceSamples& S, const VarifoldKernel::Target::Device& T) const;
  // <S,S>, <S,T> and, if grad, the per-face gradient of D.
  void distance(const FaceSamples& S, const VarifoldKernel::Target::Device& T, double& ss,
                double& st, FaceGradient* grad) const;

 private:
  LaneSet lanes(const FaceSamples& X, const std::vector<int>& order, const DeviceFrame& f) const;
  // Runs varifold_energy (4 rows) or varifold_gradient (16 rows) of `lanes` against source
  // blocks a (counted +) then b (counted -); source_boxes (a's then b's) for truncation.
  std::vector<double> launch(bool gradient, const LaneSet& lanes, const cl::Buffer& a, int blocks_a,
                            const cl::Buffer& b, int blocks_b,
                            const std::vector<Box>& source_boxes) const;

  VarifoldOptions options_;
  VarifoldVariant variant_;
  cl::Context* context_ = nullptr;
  bool fp64_ = false;
  int group_ = 16;
  int jb_ = kSourceBlock;  // sources per block (kSourceBlock, or kTruncatedSourceBlock)  // faces i per work-item (Cpu) or per work-group (Gpu)
  std::string program_, build_options_;
};

}  // namespace baresa::varifold_detail

namespace baresa::varifold_detail {

// --- Grid Gauss transform (varifold_grid.cpp) ------------------------------------------
// The double sums as a quadratic form on a regular grid of spacing h = σ/κ (nodes at
// anchor + h·k, k integer): each face's weight w_i (a n for the current; a (n nᵀ) as 6
// components for the varifold) is spread onto the p^3 nodes around its centroid with the
// tensor-product Lagrange weights L_g(c) of order p (p points per axis), the grid charges are
// convolved with the sampled Gaussian K(g - g') (separable; truncated at `radius`·σ per
// axis), and the field is read back with the same weights:
//   <S,T>~ = Σ_g Σ_g' q_S(g)·K(g - g') q_T(g'),  q_X(g) = Σ_i L_g(c_i) w_i,
// i.e. the exact sums with K(c_i - d_j) replaced by the interpolated kernel
//   K~(x, y) = Σ_g Σ_g' L_g(x) K(g - g') L_g'(y)   (the Lagrange interpolant in both points).
// The same K~ for <S,S>, <S,T> and <T,T>, so D~ = |q_S - q_T|²_K >= 0 and the gradient is the
// exact adjoint of D~ (chain rule through L_g(c_i) and w_i).
struct GridParameters {
  int order = 8;        // p, even
  double ratio = 6.0;   // κ = σ / h
  double radius = 0.0;  // convolution truncated at radius·σ per axis (0: grid_radius(order, ratio))
};

// A rigorous bound on sup_{x,y} |K~(x, y) - K(x - y)| (varifold.hpp, SumMethod::Grid):
// per axis, with k(t) = exp(-t²/σ²), e_L = (h/σ)^p max_s|H_p(s) e^{-s²}| / p! · max_f Π_m|f - o_m|
// (the Lagrange remainder), Λ the Lebesgue constant of the stencil and e_t = exp(-radius²) the
// largest dropped kernel sample: e_1 = (Λ + 1) e_L + Λ² e_t; in 3-D ε = (1 + e_1)³ - 1.
struct GridKernelBound {
  double interpolation = 0, lebesgue = 0, truncation = 0, per_axis = 0, kernel = 0;
};
GridKernelBound grid_kernel_bound(const GridParameters& p);
// The convolution's radius (σ units) at which its dropped samples add at most 5 % to the
// interpolation part of the bound, Λ² e^{-r²} <= 0.05 (Λ + 1) e_L, within [3.5, 5].
double grid_radius(int order, double ratio);

// Grid charges or fields on a box of nodes [lo, lo + n) (per axis), components interleaved:
// v[((z·n_y + y)·n_x + x)·comps + c].
struct GridBox {
  Eigen::Vector3i lo = Eigen::Vector3i::Zero(), n = Eigen::Vector3i::Zero();
  long long nodes() const { return static_cast<long long>(n[0]) * n[1] * n[2]; }
};

class GridTransform {
 public:
  GridTransform(double sigma, OrientationKernel kernel, const GridParameters& p,
                const Eigen::Vector3d& anchor);
  int comps() const { return comps_; }
  double spacing() const { return h_; }
  const GridParameters& parameters() const { return params_; }
  // The nodes the stencils of X's faces touch (empty box for no face).
  GridBox support(const FaceSamples& X) const;
  // q = Σ_i L_g(c_i) w_i on `box` (which must contain support(X)).
  std::vector<double> spread(const FaceSamples& X, const GridBox& box) const;
  // K * q, q and the result on `box` (the truncated sampled Gaussian; nodes outside are 0).
  std::vector<double> convolve(const std::vector<double>& q, const GridBox& box) const;
  // The same, the output on `out` (a box containing `in`, e.g. in grown by the radius).
  std::vector<double> convolve(const std::vector<double>& q, const GridBox& in, const GridBox& out) const;
  // Σ_g Σ_c ω_c a(g)_c b(g)_c over the nodes of box a that box b holds (ω = 1, and 2 for the
  // varifold's off-diagonal components: the Frobenius product of symmetric matrices).
  double dot(const std::vector<double>& a, const GridBox& box_a, const std::vector<double>& b,
             const GridBox& box_b) const;
  // dD/d(c, n, a) per face of X for D with dD/dq = field (on `box`; nodes outside are 0).
  void gather(const FaceSamples& X, const std::vector<double>& field, const GridBox& box,
              FaceGradient& grad) const;
  // Nodes within reach of the truncated convolution: box grown by ceil(radius·κ) per side.
  GridBox grown(const GridBox& box) const;

 private:
  double sigma_, h_;
  OrientationKernel kernel_;
  GridParameters params_;
  Eigen::Vector3d anchor_;
  int comps_, reach_;
  std::vector<double> taps_;      // K(d h) for d = 0..reach_
  std::vector<double> denom_;     // Π_{j≠m} (o_m - o_j)
};

}  // namespace baresa::varifold_detail

namespace baresa::varifold_detail {

// A target on the grid: its charges q_T on its support, and the field K q_T on the support of
// the last source it was evaluated against (sources move little between evaluations: an
// unchanged support reuses it).
struct GridTarget {
  GridTarget(double sigma, OrientationKernel kernel, const GridParameters& p, const Eigen::Vector3d& anchor)
      : transform(sigma, kernel, p, anchor) {}
  GridTransform transform;
  GridBox box;
  std::vector<double> charges;
  double tt = 0.0;
  // K q_T on `field_box`, computed on first use for a source support.
  std::shared_ptr<const std::vector<double>> field_on(const GridBox& source_box) const;

 private:
  mutable std::mutex mutex_;
  mutable GridBox field_box_;
  mutable std::shared_ptr<const std::vector<double>> field_;
};
// Grid nodes (times components) above which a grid is not built (memory: 8 bytes each).
constexpr long long kMaxGridValues = 40'000'000;
// Node count of the support of points spanning `extent` (metres) at spacing h, order p.
long long grid_nodes_estimate(const Eigen::Vector3d& extent, double h, int order);
// Builds T's grid target (throws InputError when its grid would exceed kMaxGridValues).
std::shared_ptr<GridTarget> make_grid_target(const FaceSamples& T, double sigma, OrientationKernel kernel,
                                             const GridParameters& p);
// <S,S>~, <S,T>~ and, if grad, the per-face gradient of D~ = <S,S>~ - 2<S,T>~ + <T,T>~.
void grid_distance(const GridTarget& T, const FaceSamples& S, double& ss, double& st, FaceGradient* grad);

}  // namespace baresa::varifold_detail
