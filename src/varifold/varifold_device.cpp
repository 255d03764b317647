// The OpenCL side of VarifoldKernel: lays faces out for kernels/varifold_{cpu,gpu}.cl, runs
// them and reduces their rows on the host in double, in a fixed order.
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <cmath>

#include "varifold/varifold_detail.hpp"

namespace baresa {

// A prepared target on the device: its frame, order, sources and block boxes.
struct VarifoldKernel::Target::Device {
  varifold_detail::DeviceFrame frame;
  std::vector<int> order;
  cl::Buffer sources;
  int blocks = 0;
  std::vector<varifold_detail::Box> source_boxes;
};

}  // namespace baresa

namespace baresa::varifold_detail {
namespace {

constexpr int kGpuGroup = 64;
// Truncated evaluations whose interaction list keeps more than this fraction of all block
// pairs run the dense loop instead.
constexpr double kDenseFallback = 0.6;
constexpr float kNoWeight = -1000.0f;  // log2 of the weight of a padding or zero-area face

// log2 of a face's weight as the device holds it (fp32), and the area that weight stands for.
// The host multiplies rows by this area, not by the exact one: lanes and sources then carry
// the same measure, so D = |S - T|² of that measure stays a square near a match (exact
// areas on one side only would leave a first-order error of ~1e-8 relative).
// In fp64 the weight is not rounded (the device area is the exact one).
double device_log_weight(double a, const DeviceFrame& f) {
  if (!(a > 0.0)) return kNoWeight;
  const double w = std::log2(a / f.area_ref);
  return f.fp64 ? w : static_cast<double>(static_cast<float>(w));
}
double device_area(double a, const DeviceFrame& f) {
  return a > 0.0 ? (f.fp64 ? a : f.area_ref * std::exp2(device_log_weight(a, f))) : 0.0;
}

// Host arrays are double; they go to the device as float or double (the kernels' real type).
void upload(cl::Buffer& buffer, cl::Context& ctx, const std::vector<double>& v, bool fp64) {
  if (fp64) {
    buffer = cl::Buffer(ctx, v.size() * sizeof(double), CL_MEM_READ_ONLY);
    buffer.write(v);
  } else {
    const std::vector<float> f(v.begin(), v.end());
    buffer = cl::Buffer(ctx, f.size() * sizeof(float), CL_MEM_READ_ONLY);
    buffer.write(f);
  }
}

std::vector<double> pack_sources(const FaceSamples& X, const std::vector<int>& order,
                                 const DeviceFrame& f, int blocks, int jb) {
  std::vector<double> s(static_cast<size_t>(blocks) * jb * 8, 0.0);
  for (size_t p = 0; p < order.size(); ++p) {
    const int j = order[p];
    double* d = &s[p * 8];
    const Eigen::Vector3d c = (Eigen::Vector3d(X.centers.row(j)) - f.origin) * f.scale;
    for (int k = 0; k < 3; ++k) {
      d[k] = c[k];
      d[3 + k] = X.normals(j, k);
    }
    d[6] = device_log_weight(X.areas[j], f);
  }
  for (size_t p = order.size(); p < static_cast<size_t>(blocks) * jb; ++p)
    s[p * 8 + 6] = kNoWeight;
  return s;
}

int blocks_of(size_t n, int jb) { return static_cast<int>((n + jb - 1) / jb); }

double row(const std::vector<double>& out, int npad, int r, int p) {
  const size_t k = static_cast<size_t>(r) * static_cast<size_t>(npad) + static_cast<size_t>(p);
  return out[k] + out[k + static_cast<size_t>(npad)];
}

}  // namespace

DeviceEngine::DeviceEngine(const VarifoldOptions& options, VarifoldVariant variant)
    : options_(options), variant_(variant) {
  context_ = &cl::Context::get(options.compute.device);
  fp64_ = options.compute.precision == Precision::Float64;
  if (fp64_ && !context_->device().fp64)
    throw DeviceError("varifold: fp64 precision needs cl_khr_fp64, which device '" +
                      context_->device().name + "' lacks");
  const bool gpu = variant == VarifoldVariant::Gpu;
  group_ = gpu ? kGpuGroup : (fp64_ ? 8 : 16);
  program_ = gpu ? "varifold_gpu" : "varifold_cpu";
  // Truncated: smaller source blocks, whose tighter boxes leave fewer far pairs in kept blocks.
  jb_ = options.truncate ? kTruncatedSourceBlock : kSourceBlock;
  build_options_ = "-DJB=" + std::to_string(jb_) + " -DVARIFOLD_CURRENT=" +
                   (options.kernel == OrientationKernel::Current ? "1" : "0");
  if (gpu) build_options_ += " -DGROUP=" + std::to_string(kGpuGroup);
  if (fp64_) build_options_ += " -DREAL_DOUBLE=1";
  context_->embedded_program(program_, build_options_);  // build now: errors surface here
}

DeviceEngine::~DeviceEngine() = default;

std::string DeviceEngine::device_name() const { return context_->device().name; }

LaneSet DeviceEngine::lanes(const FaceSamples& X, const std::vector<int>& order,
                            const DeviceFrame& f) const {
  LaneSet L;
  L.n = static_cast<int>(order.size());
  L.npad = (L.n + group_ - 1) / group_ * group_;
  L.data.assign(static_cast<size_t>(L.npad) * 6, 0.0);
  for (int p = 0; p < L.n; ++p) {
    const int i = order[static_cast<size_t>(p)];
    const Eigen::Vector3d c = (Eigen::Vector3d(X.centers.row(i)) - f.origin) * f.scale;
    for (int k = 0; k < 3; ++k) {
      L.data[static_cast<size_t>(k) * L.npad + p] = c[k];
      L.data[static_cast<size_t>(3 + k) * L.npad + p] = X.normals(i, k);
    }
  }
  if (options_.truncate) L.group_boxes = block_boxes(X.centers, order, group_);
  return L;
}

std::vector<double> DeviceEngine::launch(bool gradient, const LaneSet& L, const cl::Buffer& a,
                                        int blocks_a, const cl::Buffer& b, int blocks_b,
                                        const std::vector<Box>& source_boxes) const {
  cl::Context& ctx = *context_;
  const int rows = gradient ? 16 : 4;
  const int groups = L.npad / group_;
  cl::Buffer lanes;
  upload(lanes, ctx, L.data, fp64_);
  const size_t real_bytes = fp64_ ? sizeof(double) : sizeof(float);
  cl::Buffer out(ctx, static_cast<size_t>(rows) * L.npad * real_bytes, CL_MEM_WRITE_ONLY);
  int dense = options_.truncate ? 0 : 1;
  std::vector<int> begin{0, 0}, blocks{0};
  if (!dense) {
    const double r =
        options_.truncation_radius > 0 ? options_.truncation_radius : default_truncation_radius();
    InteractionList list = interaction_list(L.group_boxes, source_boxes, r * options_.sigma);
    // When the list keeps most block pairs (σ large against the surfaces), the dense loop is
    // faster than the listed one: sum every pair (more pairs than the cutoff asks for are
    // allowed; the choice depends on the geometry only, so results stay reproducible).
    if (static_cast<double>(list.blocks.size()) >
        kDenseFallback * static_cast<double>(groups) * static_cast<double>(blocks_a + blocks_b)) {
      dense = 1;
    } else {
      begin = std::move(list.begin);
      blocks = std::move(list.blocks);
      if (blocks.empty()) blocks.push_back(0);
    }
  }
  cl::Buffer list_begin(ctx, begin.size() * sizeof(int), CL_MEM_READ_ONLY);
  cl::Buffer list(ctx, blocks.size() * sizeof(int), CL_MEM_READ_ONLY);
  list_begin.write(begin);
  list.write(blocks);
  cl::Kernel k = ctx.embedded_program(program_, build_options_)
                     .kernel(gradient ? "varifold_gradient" : "varifold_energy");
  const cl_int npad = L.npad, nba = blocks_a, dn = dense, nb = blocks_a + blocks_b;
  k.set_args(lanes, npad, a, nba, b, list_begin, list, dn, nb, out);
  if (variant_ == VarifoldVariant::Gpu)
    ctx.run(k, {static_cast<size_t>(L.npad)}, {static_cast<size_t>(group_)});
  else
    ctx.run(k, {static_cast<size_t>(groups)}, {1});
  std::vector<double> result(static_cast<size_t>(rows) * L.npad);
  if (fp64_) {
    out.read(result);
  } else {
    std::vector<float> r(result.size());
    out.read(r);
    std::copy(r.begin(), r.end(), result.begin());
  }
  return result;
}

std::shared_ptr<VarifoldKernel::Target::Device> DeviceEngine::layout(const FaceSamples& T) const {
  auto d = std::make_shared<VarifoldKernel::Target::Device>();
  // Frame: T's bounding-box centre (coordinates near 0 keep fp32 differences exact to
  // ~1e-7 of the extent), σ folded into the scale, mean area rounded to a power of two.
  const Eigen::Vector3d lo = T.centers.colwise().minCoeff(), hi = T.centers.colwise().maxCoeff();
  d->frame.origin = 0.5 * (lo + hi);
  d->frame.scale = std::sqrt(1.0 / std::log(2.0)) / options_.sigma;
  const double mean_area = T.areas.mean();
  d->frame.area_ref = mean_area > 0.0 ? std::exp2(std::round(std::log2(mean_area))) : 1.0;
  d->frame.fp64 = fp64_;
  d->order = bisection_order(T.centers, std::max(group_, jb_));
  d->blocks = blocks_of(d->order.size(), jb_);
  upload(d->sources, *context_, pack_sources(T, d->order, d->frame, d->blocks, jb_), fp64_);
  if (options_.truncate) d->source_boxes = block_boxes(T.centers, d->order, jb_);
  return d;
}

std::shared_ptr<VarifoldKernel::Target::Device> DeviceEngine::prepare(const FaceSamples& T,
                                                                      double& tt) const {
  auto d = layout(T);
  const LaneSet L = lanes(T, d->order, d->frame);
  const std::vector<double> out =
      launch(false, L, d->sources, d->blocks, d->sources, 0, d->source_boxes);
  tt = 0.0;
  for (int p = 0; p < L.n; ++p)
    tt += device_area(T.areas[d->order[static_cast<size_t>(p)]], d->frame) * row(out, L.npad, 0, p);
  tt *= d->frame.area_ref;
  return d;
}

double DeviceEngine::inner(const FaceSamples& S, const VarifoldKernel::Target::Device& T) const {
  const std::vector<int> order = bisection_order(S.centers, std::max(group_, jb_));
  const LaneSet L = lanes(S, order, T.frame);
  // T's blocks as the only (positive) source set.
  const std::vector<double> out =
      launch(false, L, T.sources, T.blocks, T.sources, 0, T.source_boxes);
  double st = 0.0;
  for (int p = 0; p < L.n; ++p)
    st += device_area(S.areas[order[static_cast<size_t>(p)]], T.frame) * row(out, L.npad, 0, p);
  return st * T.frame.area_ref;
}

void DeviceEngine::distance(const FaceSamples& S, const VarifoldKernel::Target::Device& T,
                            double& ss, double& st, FaceGradient* grad) const {
  const std::vector<int> order = bisection_order(S.centers, std::max(group_, jb_));
  const DeviceFrame& f = T.frame;
  const LaneSet L = lanes(S, order, f);
  const int blocks_s = blocks_of(order.size(), jb_);
  cl::Buffer sources;
  upload(sources, *context_, pack_sources(S, order, f, blocks_s, jb_), fp64_);
  std::vector<Box> boxes;
  if (options_.truncate) {
    boxes = block_boxes(S.centers, order, jb_);
    boxes.insert(boxes.end(), T.source_boxes.begin(), T.source_boxes.end());
  }
  // Sources: S counted +, T counted -, in one pass per i (the rows of D's gradient).
  const std::vector<double> out =
      launch(grad != nullptr, L, sources, blocks_s, T.sources, T.blocks, boxes);
  ss = 0.0;
  st = 0.0;
  for (int p = 0; p < L.n; ++p) {
    const double a = device_area(S.areas[order[static_cast<size_t>(p)]], f);
    ss += a * row(out, L.npad, 0, p);
    st += a * row(out, L.npad, 2, p);
  }
  ss *= f.area_ref;
  st *= f.area_ref;
  if (!grad) return;
  const Eigen::Index n = S.size();
  grad->dc.resize(n, 3);
  grad->dn.resize(n, 3);
  grad->da.resize(n);
  const double s2 = options_.sigma * options_.sigma;
  const double orient_factor = options_.kernel == OrientationKernel::Varifold ? 2.0 : 1.0;
  for (int p = 0; p < L.n; ++p) {
    const int i = order[static_cast<size_t>(p)];
    const double a = device_area(S.areas[i], f);
    grad->da[i] = 2.0 * f.area_ref * (row(out, L.npad, 0, p) - row(out, L.npad, 2, p));
    const double kc = -4.0 * a * f.area_ref / (s2 * f.scale);
    const double kn = 2.0 * a * f.area_ref * orient_factor;
    for (int k = 0; k < 3; ++k) {
      grad->dc(i, k) = kc * row(out, L.npad, 4 + 2 * k, p);
      grad->dn(i, k) = kn * row(out, L.npad, 10 + 2 * k, p);
    }
  }
}

}  // namespace baresa::varifold_detail
