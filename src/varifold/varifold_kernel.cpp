#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>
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
    default: return "auto";
  }
}

SumMethod sum_method_from_string(const std::string& name) {
  if (name == "auto") return SumMethod::Auto;
  if (name == "dense") return SumMethod::Dense;
  if (name == "truncated") return SumMethod::Truncated;
  if (name == "clustered") return SumMethod::Clustered;
  if (name == "clustered+truncated" || name == "both") return SumMethod::ClusteredTruncated;
  throw UsageError("sum method: expected auto, dense, truncated, clustered or clustered+truncated, got '" +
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

namespace {

constexpr long long kDenseBelowFaces = 4000;

double truncation_r(const VarifoldOptions& o) {
  return o.truncation_radius > 0 ? o.truncation_radius : default_truncation_radius();
}
double cluster_kappa(const VarifoldOptions& o) {
  return o.cluster_ratio > 0 ? o.cluster_ratio : default_cluster_ratio();
}
bool truncating(SumMethod m) { return m == SumMethod::Truncated || m == SumMethod::ClusteredTruncated; }
bool clustering(SumMethod m) { return m == SumMethod::Clustered || m == SumMethod::ClusteredTruncated; }

double centroid_diagonal(const FaceSamples& s) {
  if (s.size() == 0) return 0.0;
  return (s.centers.colwise().maxCoeff() - s.centers.colwise().minCoeff()).norm();
}

}  // namespace

SumMethod resolve_sum_method(const VarifoldOptions& o, long long target_faces,
                             double target_diagonal, long long /*target_clusters*/) {
  if (o.method != SumMethod::Auto) return o.method;
  if (o.truncate) return SumMethod::Truncated;
  if (target_faces < kDenseBelowFaces) return SumMethod::Dense;
  // Auto never clusters: the monopole clusters miss the error targets at the speed-ups that
  // would justify them (cluster_bench: the current's D is off by 1e-2 to 2e-1 at κ = 4..16,
  // because a closed surface's current nearly cancels at coarse σ and what is left is exactly
  // the first-order term the centroids drop; the varifold needs κ >= 8 for ~1e-3, where its
  // three pseudo-faces per cluster leave little gain). Clustered stays available explicitly.
  const bool truncation_pays = truncation_r(o) * o.sigma < 0.25 * target_diagonal;
  return truncation_pays ? SumMethod::Truncated : SumMethod::Dense;
}

std::string sum_method_error_bound(SumMethod m, const VarifoldOptions& o) {
  char buf[256];
  const double kappa = cluster_kappa(o);
  std::string out;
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
    engine(o.truncate || truncating(o.method));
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
    return o.sigma == options.sigma && o.kernel == options.kernel && o.method == options.method &&
           o.truncate == options.truncate && o.truncation_radius == options.truncation_radius &&
           o.cluster_ratio == options.cluster_ratio &&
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

VarifoldKernel::VarifoldKernel(VarifoldOptions options) : options_(std::move(options)) {
  if (!(options_.sigma > 0.0) || !std::isfinite(options_.sigma))
    throw InputError("varifold: sigma must be a positive number, got " + std::to_string(options_.sigma));
  if (!(options_.truncation_radius >= 0.0) || !std::isfinite(options_.truncation_radius))
    throw InputError("varifold: truncation radius must be >= 0 (0: default)");
  if (!(options_.cluster_ratio >= 0.0) || !std::isfinite(options_.cluster_ratio))
    throw InputError("varifold: cluster ratio must be >= 0 (0: default)");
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

std::shared_ptr<const VarifoldKernel::Target> VarifoldKernel::prepare_target(const Mesh& T) const {
  validate_for_kernel(T, options_, "varifold target mesh");
  std::shared_ptr<Target> t(new Target());
  FaceSamples faces = face_samples(T);
  t->options_ = options_;
  t->faces_ = faces.size();
  varifold_detail::FaceClustering clusters;
  long long count = 0;
  if (clustering(options_.method) || options_.method == SumMethod::Auto) {
    clusters = varifold_detail::cluster_faces(faces, impl_->cell());
    count = clusters.count;
  }
  t->method_ = resolve_sum_method(options_, faces.size(), centroid_diagonal(faces), count);
  if (clustering(t->method_)) {
    t->clusters_ = count;
    t->samples_ = varifold_detail::aggregate_clusters(faces, clusters, options_.kernel).samples;
  } else {
    t->samples_ = std::move(faces);
  }
  if (impl_->reference()) {
    t->tt_ = varifold_detail::reference_inner(t->samples_, t->samples_, options_.sigma,
                                              options_.kernel, impl_->cutoff(t->method_));
  } else {
    t->device_ = impl_->engine(truncating(t->method_)).prepare(t->samples_, t->tt_);
  }
  check_finite(t->tt_, "<T,T> of the target mesh");
  return t;
}

VarifoldBreakdown VarifoldKernel::breakdown(const Mesh& S, const Target& T, Vertices* gradient) const {
  if (!impl_->same_options(T.options_))
    throw InputError("varifold: target prepared with other options (sigma, kernel, method, "
                     "backend, precision or device) than this kernel's");
  if (!impl_->reference() && !T.device_)
    throw InputError("varifold: target prepared by the reference backend, used with OpenCL");
  validate_for_kernel(S, options_, "varifold source mesh");
  const FaceSamples faces = face_samples(S);
  const SumMethod method = T.method_;
  varifold_detail::FaceClustering clusters;
  varifold_detail::ClusterSamples cs;
  if (clustering(method)) {
    clusters = impl_->source_clusters(faces);
    cs = varifold_detail::aggregate_clusters(faces, clusters, options_.kernel);
  }
  const FaceSamples& s = clustering(method) ? cs.samples : faces;
  VarifoldBreakdown b;
  b.tt = T.tt_;
  FaceGradient g;
  FaceGradient* gp = gradient ? &g : nullptr;
  if (impl_->reference())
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
  FaceSamples s = face_samples(S), t = face_samples(T);
  varifold_detail::FaceClustering tc;
  if (clustering(options_.method) || options_.method == SumMethod::Auto)
    tc = varifold_detail::cluster_faces(t, impl_->cell());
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
