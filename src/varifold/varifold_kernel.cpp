#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/varifold/varifold.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "varifold/varifold_detail.hpp"

namespace baresa {

using varifold_detail::DeviceEngine;
using varifold_detail::FaceGradient;

const char* to_string(OrientationKernel k) {
  return k == OrientationKernel::Varifold ? "varifold" : "current";
}

OrientationKernel orientation_kernel_from_string(const std::string& name) {
  if (name == "varifold") return OrientationKernel::Varifold;
  if (name == "current") return OrientationKernel::Current;
  throw UsageError("kernel: expected 'varifold' or 'current', got '" + name + "'");
}

const char* to_string(VarifoldVariant v) {
  switch (v) {
    case VarifoldVariant::Cpu: return "cpu";
    case VarifoldVariant::Gpu: return "gpu";
    default: return "auto";
  }
}


const char* to_string(SumMethod m) {
  switch (m) {
    case SumMethod::Dense: return "dense";
    case SumMethod::Truncated: return "truncated";
    case SumMethod::Clustered: return "clustered";
    case SumMethod::ClusteredTruncated: return "clustered+truncated";
    case SumMethod::Grid: return "grid";
    default: return "auto";
  }
}

SumMethod truncated_sum_method(SumMethod method) {
  if (method == SumMethod::Auto) return SumMethod::Truncated;
  if (method == SumMethod::Truncated || method == SumMethod::ClusteredTruncated) return method;
  throw InputError(std::string("a truncated sum contradicts sum method ") + to_string(method));
}

SumMethod sum_method_from_string(const std::string& name) {
  if (name == "auto") return SumMethod::Auto;
  if (name == "dense") return SumMethod::Dense;
  if (name == "truncated") return SumMethod::Truncated;
  if (name == "clustered") return SumMethod::Clustered;
  if (name == "clustered+truncated" || name == "both") return SumMethod::ClusteredTruncated;
  if (name == "grid") return SumMethod::Grid;
  throw UsageError("sum method: expected auto, dense, truncated, clustered, clustered+truncated or grid, got '" +
                   name + "'");
}

double default_truncation_radius() {
  // A flat surface loses exp(-r²) of its Gaussian mass beyond r (∫_r^∞ e^{-ρ²} 2πρ dρ / π);
  // that is also the largest kernel value skipped. 1e-7: r = sqrt(ln 1e7) = 4.01.
  return std::sqrt(std::log(1e7));
}

double default_cluster_ratio() {
  // h = σ/8. Measured by bench/cluster_bench (mannequin, 6k and 27k faces, rest-pose template
  // against a shaped posed body and against a near fit): relative error of the varifold D
  // against dense 1e-3 to 2.4e-3 at σ = 0.4 and 0.2 (about 0.1/κ² to 0.15/κ²).
  return 8.0;
}

int default_grid_order() { return 8; }

double default_auto_tolerance() {
  // A guaranteed |D~ - D| <= 1e-3 <T,T>: of the order of what the truncated sums at the
  // default radius guarantee a 27k-face body at σ = 0.025 (exp(-r²)(2|T|)² ~ 5e-4 <T,T>),
  // which Auto has used there all along. The bounds are worst cases (every pair with the
  // largest kernel error, all of one sign): the measured errors are 1e-3 to 1e-4 of the
  // bound (docs/multiscale.md).
  return 1e-3;
}

namespace {

constexpr long long kDenseBelowFaces = 4000;
// Grid ratios Auto tries, smallest (cheapest) first.
constexpr double kGridRatios[] = {4.0, 5.0, 6.0, 8.0, 10.0, 12.0};
constexpr double kDefaultGridRatio = 6.0;

double truncation_r(const VarifoldOptions& o) {
  return o.truncation_radius > 0 ? o.truncation_radius : default_truncation_radius();
}
double cluster_kappa(const VarifoldOptions& o) {
  return o.cluster_ratio > 0 ? o.cluster_ratio : default_cluster_ratio();
}
double tolerance_of(const VarifoldOptions& o) { return o.tolerance > 0 ? o.tolerance : default_auto_tolerance(); }
varifold_detail::GridParameters grid_parameters(const VarifoldOptions& o, double ratio) {
  varifold_detail::GridParameters p;
  p.order = o.grid_order > 0 ? o.grid_order : default_grid_order();
  p.ratio = ratio;
  p.radius = o.truncation_radius;  // 0: grid_radius() for the order and ratio
  return p;
}
bool truncating(SumMethod m) { return m == SumMethod::Truncated || m == SumMethod::ClusteredTruncated; }
bool clustering(SumMethod m) { return m == SumMethod::Clustered || m == SumMethod::ClusteredTruncated; }

double centroid_diagonal(const FaceSamples& s) {
  if (s.size() == 0) return 0.0;
  return (s.centers.colwise().maxCoeff() - s.centers.colwise().minCoeff()).norm();
}

}  // namespace

SumMethod resolve_sum_method(const VarifoldOptions& o, const TargetSummary& t) {
  if (o.sum_method != SumMethod::Auto) return o.sum_method;
  if (o.truncate) return SumMethod::Truncated;
  if (t.faces < kDenseBelowFaces) return SumMethod::Dense;
  // The grid where its worst-case bound meets the tolerance and it costs under a third of the
  // OpenCL sums (estimates: the grid's nodes and faces, the OpenCL sums' pairs).
  if (t.self_inner > 0 && t.grid_bound * 4.0 * t.area * t.area <= tolerance_of(o) * t.self_inner &&
      t.grid_seconds * 3.0 < t.dense_seconds)
    return SumMethod::Grid;
  const bool truncation_pays = truncation_r(o) * o.sigma < 0.25 * t.diagonal;
  return truncation_pays ? SumMethod::Truncated : SumMethod::Dense;
}

SumMethod resolve_sum_method(const VarifoldOptions& o, long long target_faces,
                             double target_diagonal, long long /*target_clusters*/) {
  TargetSummary t;
  t.faces = target_faces;
  t.diagonal = target_diagonal;
  return resolve_sum_method(o, t);
}

double sum_method_kernel_bound(SumMethod m, const VarifoldOptions& o) {
  const double r = truncation_r(o);
  switch (m) {
    case SumMethod::Dense: return 0.0;
    case SumMethod::Truncated: return std::exp(-r * r);
    case SumMethod::Clustered:
    case SumMethod::ClusteredTruncated:
      // sup|∇K| = sqrt(2/e)/σ; each of the two faces of a pair moved by <= √3 h = √3 σ/κ.
      return 2.0 * std::sqrt(2.0 / std::exp(1.0)) * std::sqrt(3.0) / cluster_kappa(o) +
             (m == SumMethod::ClusteredTruncated ? std::exp(-r * r) : 0.0);
    case SumMethod::Grid: {
      varifold_detail::GridParameters p = grid_parameters(o, o.grid_ratio > 0 ? o.grid_ratio : kDefaultGridRatio);
      if (!(p.radius > 0)) p.radius = varifold_detail::grid_radius(p.order, p.ratio);
      return varifold_detail::grid_kernel_bound(p).kernel;
    }
    default: return 0.0;
  }
}

std::string sum_method_error_bound(SumMethod m, const VarifoldOptions& o) {
  char buf[320];
  const double kappa = cluster_kappa(o);
  std::string out;
  if (m == SumMethod::Grid) {
    const double ratio = o.grid_ratio > 0 ? o.grid_ratio : kDefaultGridRatio;
    std::snprintf(buf, sizeof buf,
                  "grid of side sigma/%.3g, Lagrange order %d: |D~ - D| <= %.2e (|A| + |B|)^2 "
                  "(sup |K~ - K|, worst case)",
                  ratio, o.grid_order > 0 ? o.grid_order : default_grid_order(), sum_method_kernel_bound(m, o));
    return buf;
  }
  if (clustering(m)) {
    std::snprintf(buf, sizeof buf,
                  o.kernel == OrientationKernel::Varifold
                      ? "clusters of side sigma/%.3g: relative error of D about %.1e (0.15/kappa^2, measured on bodies)"
                      : "clusters of side sigma/%.3g: relative error of D up to %.1e (1/kappa, measured on bodies: the current's first-order term is dropped)",
                  kappa, o.kernel == OrientationKernel::Varifold ? 0.15 / (kappa * kappa) : 1.0 / kappa);
    out = buf;
  }
  if (truncating(m)) {
    std::snprintf(buf, sizeof buf, "%spairs beyond %.3g sigma skipped: each skipped kernel value < %.1e",
                  out.empty() ? "" : "; ", truncation_r(o), std::exp(-truncation_r(o) * truncation_r(o)));
    out += buf;
  }
  if (out.empty()) out = "dense: exact up to floating-point accumulation";
  return out;
}

// --- Impl -------------------------------------------------------------------------------

class VarifoldKernel::Impl {
 public:
  explicit Impl(const VarifoldOptions& o) : options(o) {
    if (o.compute.backend == Backend::Reference) {
      variant = VarifoldVariant::Cpu;
      return;
    }
    variant = o.variant;
    if (variant == VarifoldVariant::Auto) {
      const char* env = std::getenv("BARESA_VARIFOLD_VARIANT");
      if (env && std::strcmp(env, "gpu") == 0) {
        variant = VarifoldVariant::Gpu;
      } else if (env && std::strcmp(env, "cpu") == 0) {
        variant = VarifoldVariant::Cpu;
      } else if (env && *env) {
        throw InputError(std::string("BARESA_VARIFOLD_VARIANT: expected 'cpu' or 'gpu', got '") +
                         env + "'");
      } else {
        variant = cl::Context::get(o.compute.device).device().is_gpu() ? VarifoldVariant::Gpu
                                                                      : VarifoldVariant::Cpu;
      }
    }
    // Build the engine the options name now, so device errors surface at construction.
    engine(o.truncate || truncating(o.sum_method));
  }

  bool reference() const { return options.compute.backend == Backend::Reference; }
  double cutoff(SumMethod m) const {
    return truncating(m) ? truncation_r(options) * options.sigma : varifold_detail::kNoCutoff;
  }
  double cell() const { return options.sigma / cluster_kappa(options); }
  // The OpenCL engine for dense or truncated sums (built on first use).
  DeviceEngine& engine(bool truncated) const {
    std::lock_guard<std::mutex> lock(mutex);
    auto& e = engines[truncated ? 1 : 0];
    if (!e) {
      VarifoldOptions eo = options;
      eo.truncate = truncated;
      e = std::make_unique<DeviceEngine>(eo, variant);
    }
    return *e;
  }
  // Targets are tied to the options that made them (σ, kernel, method, backend, device).
  bool same_options(const VarifoldOptions& o) const {
    return o.sigma == options.sigma && o.kernel == options.kernel && o.sum_method == options.sum_method &&
           o.truncate == options.truncate && o.truncation_radius == options.truncation_radius &&
           o.cluster_ratio == options.cluster_ratio && o.grid_ratio == options.grid_ratio &&
           o.grid_order == options.grid_order && o.tolerance == options.tolerance &&
           o.compute.backend == options.compute.backend && o.compute.device == options.compute.device &&
           o.compute.precision == options.compute.precision;
  }
  // The source's frozen clustering (made from S on first use, or when S has another number
  // of faces than the one it was made for).
  varifold_detail::FaceClustering source_clusters(const FaceSamples& s) const {
    std::lock_guard<std::mutex> lock(mutex);
    if (!frozen || frozen_faces != s.size()) {
      frozen = std::make_unique<varifold_detail::FaceClustering>(varifold_detail::cluster_faces(s, cell()));
      frozen_faces = s.size();
    }
    return *frozen;
  }

  VarifoldOptions options;
  VarifoldVariant variant = VarifoldVariant::Cpu;
  mutable std::mutex mutex;
  mutable std::unique_ptr<DeviceEngine> engines[2];
  mutable std::unique_ptr<varifold_detail::FaceClustering> frozen;
  mutable Eigen::Index frozen_faces = -1;
};

// A target's grid (SumMethod::Grid).
struct VarifoldKernel::Target::Grid {
  std::shared_ptr<varifold_detail::GridTarget> target;
};

VarifoldKernel::Target::~Target() = default;

namespace {

// Meshes must fit the precision the kernels run in (fp32: |x| <= 1e9 m; the reference and
// fp64 kernels run in double).
void validate_for_kernel(const Mesh& mesh, const VarifoldOptions& o, const std::string& name) {
  validate(mesh, name);
  if (o.compute.backend == Backend::OpenCL) validate_precision(mesh.V, o.compute.precision, name);
}

// Every value leaving a kernel is finite, or an InputError naming the mesh, the term and
// (for gradients) the first face whose value is not.
void check_finite(double value, const char* term) {
  if (!std::isfinite(value))
    throw InputError(std::string("varifold: ") + term + " is not finite (" +
                     std::to_string(value) + ")");
}

void check_finite(const FaceGradient& g, const std::string& mesh) {
  for (Eigen::Index f = 0; f < g.da.size(); ++f)
    if (!std::isfinite(g.da[f]) || !g.dc.row(f).allFinite() || !g.dn.row(f).allFinite())
      throw InputError(mesh + ": varifold gradient is not finite at face " + std::to_string(f));
}

}  // namespace

// --- VarifoldKernel ---------------------------------------------------------------------

void check_varifold_options(const VarifoldOptions& o) {
  check_positive("varifold", "sigma", o.sigma);
  check_non_negative("varifold", "truncation_radius", o.truncation_radius);
  check_non_negative("varifold", "cluster_ratio", o.cluster_ratio);
  check_non_negative("varifold", "grid_ratio", o.grid_ratio);
  check_integer_range("varifold", "grid_order", o.grid_order, 0, 16);
  if (o.grid_order % 2 != 0)
    throw InputError("varifold: grid_order must be 0 (the default) or even, got " + std::to_string(o.grid_order));
  check_non_negative("varifold", "tolerance", o.tolerance);
}

VarifoldKernel::VarifoldKernel(VarifoldOptions options) : options_(std::move(options)) {
  check_varifold_options(options_);
  impl_ = std::make_unique<Impl>(options_);
}

VarifoldKernel::~VarifoldKernel() = default;

VarifoldVariant VarifoldKernel::variant() const { return impl_->variant; }

std::string VarifoldKernel::device_name() const {
  return impl_->reference() ? std::string("reference (double, CPU)")
                            : impl_->engine(false).device_name();
}

void VarifoldKernel::reset_source_clusters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->frozen.reset();
  impl_->frozen_faces = -1;
}

namespace {

// Estimated CPU seconds of one E + gradient on an x86 CPU (calibrated with
// bench/varifold_bench on 27k-face bodies, docs/multiscale.md), used by Auto only as a ratio:
// OpenCL fp32 dense sums ~2.9e9 pairs per CPU second (|T|·2|T| pairs for S ~ T; truncated
// ones pay for the pairs their blocks keep, ~2x those within the radius; a GPU ~30x more);
// the grid 3 p³ C multiply-adds per face (spread, read back with the gradient) at ~7e9/s
// and two convolutions of 3 passes x (2 reach + 1) taps x C per node at ~5e9/s.
double dense_seconds_estimate(long long faces, double diagonal, const VarifoldOptions& o, bool gpu) {
  double pairs = 2.0 * static_cast<double>(faces) * static_cast<double>(faces);
  const double r = truncation_r(o) * o.sigma;
  if (r < 0.25 * diagonal) {
    // Kept fraction of a body-like surface (area ~ diagonal²/2): ~2 π r² / area, x2 for blocks.
    const double area = 0.5 * diagonal * diagonal;
    pairs *= std::min(1.0, 2.0 * M_PI * r * r / area * 2.0);
  }
  return pairs / (gpu ? 9e10 : 2.9e9);
}

double grid_seconds_estimate(long long faces, long long nodes, const varifold_detail::GridParameters& p,
                             int comps) {
  const double per_face = 3.0 * std::pow(p.order, 3) * comps;
  const double conv = 2.0 * 3.0 * (2.0 * std::ceil(p.radius * p.ratio) + 1.0) * comps * static_cast<double>(nodes);
  return static_cast<double>(faces) * per_face / 7e9 + conv / 5e9;
}

struct GridCandidate {
  varifold_detail::GridParameters params;
  long long nodes = 0;
  double seconds = 0.0, bound = 0.0;
};

// The grid orders and ratios to try: the asked ones, else all of them when choosing (Auto, or
// a tolerance); the defaults when there is nothing to choose from.
struct GridSearch {
  std::vector<int> orders;
  std::vector<double> ratios;
  bool choose = false;
};

GridSearch grid_search(const VarifoldOptions& o, bool auto_method) {
  GridSearch g;
  if (o.grid_order > 0) g.orders = {o.grid_order};
  else g.orders = {4, 6, 8};  // p = 10 measured slower than p = 8 at a finer ratio
  if (o.grid_ratio > 0) g.ratios = {o.grid_ratio};
  else g.ratios.assign(std::begin(kGridRatios), std::end(kGridRatios));
  g.choose = (auto_method || o.tolerance > 0) && g.orders.size() * g.ratios.size() > 1;
  if (!g.choose) {
    g.orders = {o.grid_order > 0 ? o.grid_order : default_grid_order()};
    g.ratios = {o.grid_ratio > 0 ? o.grid_ratio : kDefaultGridRatio};
  }
  return g;
}

// Every (order, ratio) of the search with its node count, estimated seconds and kernel bound,
// cheapest first; Auto leaves out the grids too large or too slow to pay against dense sums.
std::vector<GridCandidate> grid_candidates(const FaceSamples& faces, const VarifoldOptions& o,
                                           const GridSearch& search, const TargetSummary& summary,
                                           bool auto_method) {
  const int comps = o.kernel == OrientationKernel::Current ? 3 : 6;
  const Eigen::Vector3d extent =
      faces.size() > 0 ? Eigen::Vector3d((faces.centers.colwise().maxCoeff() - faces.centers.colwise().minCoeff()).transpose())
                       : Eigen::Vector3d::Zero();
  std::vector<GridCandidate> candidates;
  for (int order : search.orders)
    for (double ratio : search.ratios) {
      GridCandidate c;
      c.params = grid_parameters(o, ratio);
      c.params.order = order;
      if (!(c.params.radius > 0)) c.params.radius = varifold_detail::grid_radius(order, ratio);
      const double h = o.sigma / ratio;
      c.nodes = varifold_detail::grid_nodes_estimate(extent, h, order);
      c.seconds = grid_seconds_estimate(summary.faces, c.nodes, c.params, comps);
      c.bound = varifold_detail::grid_kernel_bound(c.params).kernel;
      if (auto_method && static_cast<double>(c.nodes) * comps > static_cast<double>(varifold_detail::kMaxGridValues))
        continue;
      if (auto_method && c.seconds * 3.0 >= summary.dense_seconds) continue;  // would not pay
      candidates.push_back(c);
    }
  std::sort(candidates.begin(), candidates.end(),
            [](const GridCandidate& a, const GridCandidate& b) { return a.seconds < b.seconds; });
  return candidates;
}

// The grid target of the candidates (null: none): the cheapest when not choosing, else the
// cheapest whose bound meets the tolerance against a lower bound of <T,T> (a probe grid's value
// minus its own bound), else for Grid the most accurate. Sets the summary's grid bound and seconds.
std::shared_ptr<varifold_detail::GridTarget> chosen_grid(const FaceSamples& faces, const VarifoldOptions& o,
                                                         const std::vector<GridCandidate>& candidates, bool choose,
                                                         bool auto_method, TargetSummary& summary) {
  std::shared_ptr<varifold_detail::GridTarget> grid;
  if (candidates.empty()) return grid;
  const double mass2 = 4.0 * summary.area * summary.area;  // (|S| + |T|)² for S ~ T
  if (!choose) {
    grid = varifold_detail::make_grid_target(faces, o.sigma, o.kernel, candidates[0].params);
    summary.grid_bound = candidates[0].bound;
    summary.grid_seconds = candidates[0].seconds;
    return grid;
  }
  // <T,T> from the most accurate affordable candidate among the cheap half.
  const GridCandidate* probe = &candidates[0];
  for (size_t k = 0; k < (candidates.size() + 1) / 2; ++k)
    if (candidates[k].bound < probe->bound) probe = &candidates[k];
  auto probe_grid = varifold_detail::make_grid_target(faces, o.sigma, o.kernel, probe->params);
  const double tt_lower = probe_grid->tt - probe->bound * 4.0 * summary.area * summary.area;
  for (const GridCandidate& c : candidates) {
    if (!(tt_lower > 0) || c.bound * mass2 > tolerance_of(o) * tt_lower) continue;
    grid = &c == probe ? probe_grid : varifold_detail::make_grid_target(faces, o.sigma, o.kernel, c.params);
    summary.grid_bound = c.bound;
    summary.grid_seconds = c.seconds;
    break;
  }
  if (!grid && !auto_method) {  // Grid with a tolerance none meets: the most accurate one
    const GridCandidate* best = &candidates[0];
    for (const GridCandidate& c : candidates)
      if (c.bound < best->bound) best = &c;
    grid = varifold_detail::make_grid_target(faces, o.sigma, o.kernel, best->params);
    summary.grid_bound = best->bound;
    summary.grid_seconds = best->seconds;
  }
  return grid;
}

}  // namespace

std::shared_ptr<const VarifoldKernel::Target> VarifoldKernel::prepare_target(const Mesh& T) const {
  validate_for_kernel(T, options_, "varifold target mesh");
  std::shared_ptr<Target> t(new Target());
  FaceSamples faces = face_samples(T);
  t->options_ = options_;
  t->faces_ = faces.size();
  t->area_ = faces.areas.sum();
  varifold_detail::FaceClustering clusters;
  long long count = 0;
  if (clustering(options_.sum_method)) {
    clusters = varifold_detail::cluster_faces(faces, impl_->cell());
    count = clusters.count;
  }
  // Auto: the grid is tried where it may pay; Grid: built with the asked (or chosen) order and
  // ratio. Choosing: the cheapest (order, ratio) whose bound meets the tolerance against a
  // lower bound of <T,T> (a first grid's value minus its own bound).
  TargetSummary summary;
  summary.faces = faces.size();
  summary.diagonal = centroid_diagonal(faces);
  summary.area = t->area_;
  std::shared_ptr<varifold_detail::GridTarget> grid;
  const bool auto_method = options_.sum_method == SumMethod::Auto && !options_.truncate;
  if ((auto_method && summary.faces >= kDenseBelowFaces) || options_.sum_method == SumMethod::Grid) {
    bool gpu = false;
    if (!impl_->reference()) gpu = cl::Context::get(options_.compute.device).device().is_gpu();
    summary.dense_seconds = dense_seconds_estimate(summary.faces, summary.diagonal, options_, gpu);
    const GridSearch search = grid_search(options_, auto_method);
    const std::vector<GridCandidate> candidates = grid_candidates(faces, options_, search, summary, auto_method);
    grid = chosen_grid(faces, options_, candidates, search.choose, auto_method, summary);
    if (grid) summary.self_inner = grid->tt;
    if (!grid && options_.sum_method == SumMethod::Grid)
      throw InputError("varifold: no grid fits the target at this sigma (grid too large)");
  }
  t->sum_method_ = resolve_sum_method(options_, summary);
  if (t->sum_method_ == SumMethod::Grid) {
    t->grid_ = std::make_shared<Target::Grid>();
    t->grid_->target = grid;
    t->tt_ = grid->tt;
    t->kernel_bound_ = summary.grid_bound;
    t->grid_ratio_ = grid->transform.parameters().ratio;
    t->grid_order_ = grid->transform.parameters().order;
    t->samples_ = std::move(faces);
    check_finite(t->tt_, "<T,T> of the target mesh");
    return t;
  }
  t->kernel_bound_ = sum_method_kernel_bound(t->sum_method_, options_);
  if (clustering(t->sum_method_)) {
    t->clusters_ = count;
    t->samples_ = varifold_detail::aggregate_clusters(faces, clusters, options_.kernel).samples;
  } else {
    t->samples_ = std::move(faces);
  }
  if (impl_->reference()) {
    t->tt_ = varifold_detail::reference_inner(t->samples_, t->samples_, options_.sigma,
                                              options_.kernel, impl_->cutoff(t->sum_method_));
  } else {
    t->device_ = impl_->engine(truncating(t->sum_method_)).prepare(t->samples_, t->tt_);
  }
  check_finite(t->tt_, "<T,T> of the target mesh");
  return t;
}

VarifoldBreakdown VarifoldKernel::breakdown(const Mesh& S, const Target& T, Vertices* gradient) const {
  if (!impl_->same_options(T.options_))
    throw InputError("varifold: target prepared with other options (sigma, kernel, method, "
                     "backend, precision or device) than this kernel's");
  const SumMethod method = T.sum_method_;
  if (method != SumMethod::Grid && !impl_->reference() && !T.device_)
    throw InputError("varifold: target prepared by the reference backend, used with OpenCL");
  validate_for_kernel(S, options_, "varifold source mesh");
  const FaceSamples faces = face_samples(S);
  varifold_detail::FaceClustering clusters;
  varifold_detail::ClusterSamples cs;
  if (clustering(method)) {
    clusters = impl_->source_clusters(faces);
    cs = varifold_detail::aggregate_clusters(faces, clusters, options_.kernel);
  }
  const FaceSamples& s = clustering(method) ? cs.samples : faces;
  VarifoldBreakdown b;
  b.tt = T.tt_;
  const double mass = faces.areas.sum() + T.area_;
  b.error_bound = T.kernel_bound_ * mass * mass;
  FaceGradient g;
  FaceGradient* gp = gradient ? &g : nullptr;
  if (method == SumMethod::Grid)
    varifold_detail::grid_distance(*T.grid_->target, faces, b.ss, b.st, gp);
  else if (impl_->reference())
    varifold_detail::reference_distance(s, T.samples_, options_.sigma, options_.kernel,
                                        impl_->cutoff(method), b.ss, b.st, gp);
  else
    impl_->engine(truncating(method)).distance(s, *T.device_, b.ss, b.st, gp);
  check_finite(b.ss, "<S,S> of the source mesh");
  check_finite(b.st, "<S,T> of the source and target meshes");
  if (gradient) {
    check_finite(g, "varifold source mesh");
    if (clustering(method)) g = varifold_detail::cluster_pullback(faces, clusters, cs, g);
    *gradient = face_samples_pullback(S, g.dc, g.dn, g.da);
  }
  return b;
}

double VarifoldKernel::distance(const Mesh& S, const Target& T, Vertices* gradient) const {
  return breakdown(S, T, gradient).distance();
}

VarifoldBreakdown VarifoldKernel::breakdown(const Mesh& S, const Mesh& T) const {
  return breakdown(S, *prepare_target(T), nullptr);
}

double VarifoldKernel::distance(const Mesh& S, const Mesh& T) const { return breakdown(S, T).distance(); }

double VarifoldKernel::inner(const Mesh& S, const Mesh& T) const {
  validate_for_kernel(S, options_, "varifold source mesh");
  validate_for_kernel(T, options_, "varifold target mesh");
  if (options_.sum_method == SumMethod::Grid ||
      (options_.sum_method == SumMethod::Auto && !options_.truncate && T.num_faces() >= kDenseBelowFaces)) {
    // Auto and Grid decide on the prepared target (the grid's <T,T> is part of the decision).
    const auto target = prepare_target(T);
    if (target->sum_method() == SumMethod::Grid) {
      double ss = 0.0, st = 0.0;
      varifold_detail::grid_distance(*target->grid_->target, face_samples(S), ss, st, nullptr);
      check_finite(st, "<S,T> of the source and target meshes");
      return st;
    }
  }
  FaceSamples s = face_samples(S), t = face_samples(T);
  varifold_detail::FaceClustering tc;
  if (clustering(options_.sum_method)) tc = varifold_detail::cluster_faces(t, impl_->cell());
  const SumMethod method = resolve_sum_method(options_, t.size(), centroid_diagonal(t), tc.count);
  if (clustering(method)) {
    // Both sides clustered afresh (no optimisation runs through inner()).
    s = varifold_detail::aggregate_clusters(s, varifold_detail::cluster_faces(s, impl_->cell()),
                                            options_.kernel).samples;
    t = varifold_detail::aggregate_clusters(t, tc, options_.kernel).samples;
  }
  double value;
  if (impl_->reference()) {
    value = varifold_detail::reference_inner(s, t, options_.sigma, options_.kernel, impl_->cutoff(method));
  } else {
    // A target without <T,T>: only its layout is needed.
    auto& engine = impl_->engine(truncating(method));
    value = engine.inner(s, *engine.layout(t));
  }
  check_finite(value, "<S,T> of the source and target meshes");
  return value;
}

}  // namespace baresa
