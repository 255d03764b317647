#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>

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
  throw UsageError("--kernel: expected 'varifold' or 'current', got '" + name + "'");
}

const char* to_string(VarifoldVariant v) {
  switch (v) {
    case VarifoldVariant::Cpu: return "cpu";
    case VarifoldVariant::Gpu: return "gpu";
    default: return "auto";
  }
}

double default_truncation_radius() {
  // A flat surface loses exp(-r²) of its Gaussian mass beyond r (∫_r^∞ e^{-ρ²} 2πρ dρ / π);
  // that is also the largest kernel value skipped. 1e-7: r = sqrt(ln 1e7) = 4.01.
  return std::sqrt(std::log(1e7));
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
    device = std::make_unique<DeviceEngine>(o, variant);
  }

  bool reference() const { return !device; }
  double cutoff() const {
    if (!options.truncate) return varifold_detail::kNoCutoff;
    const double r =
        options.truncation_radius > 0 ? options.truncation_radius : default_truncation_radius();
    return r * options.sigma;
  }
  // Targets are tied to the options that made them (σ, kernel, truncation, backend, device).
  bool same_options(const VarifoldOptions& o) const {
    return o.sigma == options.sigma && o.kernel == options.kernel &&
           o.truncate == options.truncate && o.truncation_radius == options.truncation_radius &&
           o.compute.backend == options.compute.backend && o.compute.device == options.compute.device &&
           o.compute.precision == options.compute.precision;
  }

  VarifoldOptions options;
  VarifoldVariant variant = VarifoldVariant::Cpu;
  std::unique_ptr<DeviceEngine> device;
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
  impl_ = std::make_unique<Impl>(options_);
}

VarifoldKernel::~VarifoldKernel() = default;

VarifoldVariant VarifoldKernel::variant() const { return impl_->variant; }

std::string VarifoldKernel::device_name() const {
  return impl_->reference() ? std::string("reference (double, CPU)") : impl_->device->device_name();
}

std::shared_ptr<const VarifoldKernel::Target> VarifoldKernel::prepare_target(const Mesh& T) const {
  validate_for_kernel(T, options_, "varifold target mesh");
  std::shared_ptr<Target> t(new Target());
  t->samples_ = face_samples(T);
  t->options_ = options_;
  if (impl_->reference()) {
    t->tt_ = varifold_detail::reference_inner(t->samples_, t->samples_, options_.sigma,
                                              options_.kernel, impl_->cutoff());
  } else {
    t->device_ = impl_->device->prepare(t->samples_, t->tt_);
  }
  check_finite(t->tt_, "<T,T> of the target mesh");
  return t;
}

VarifoldBreakdown VarifoldKernel::breakdown(const Mesh& S, const Target& T, Vertices* gradient) const {
  if (!impl_->same_options(T.options_))
    throw InputError("varifold: target prepared with other options (sigma, kernel, truncation, "
                     "backend, precision or device) than this kernel's");
  if (!impl_->reference() && !T.device_)
    throw InputError("varifold: target prepared by the reference backend, used with OpenCL");
  validate_for_kernel(S, options_, "varifold source mesh");
  const FaceSamples s = face_samples(S);
  VarifoldBreakdown b;
  b.tt = T.tt_;
  FaceGradient g;
  FaceGradient* gp = gradient ? &g : nullptr;
  if (impl_->reference())
    varifold_detail::reference_distance(s, T.samples_, options_.sigma, options_.kernel,
                                        impl_->cutoff(), b.ss, b.st, gp);
  else
    impl_->device->distance(s, *T.device_, b.ss, b.st, gp);
  check_finite(b.ss, "<S,S> of the source mesh");
  check_finite(b.st, "<S,T> of the source and target meshes");
  if (gradient) {
    check_finite(g, "varifold source mesh");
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
  const FaceSamples s = face_samples(S), t = face_samples(T);
  const double value =
      impl_->reference()
          ? varifold_detail::reference_inner(s, t, options_.sigma, options_.kernel, impl_->cutoff())
          // A target without <T,T>: only its layout is needed.
          : impl_->device->inner(s, *impl_->device->layout(t));
  check_finite(value, "<S,T> of the source and target meshes");
  return value;
}

}  // namespace baresa
