// H2Metric: the Reference backend calls h2ref (plain double C++); the OpenCL backend runs
// kernels/h2_metric.cl over all segments of a path at once (see that file for the passes).
#include <baresa/core/mesh_checks.hpp>
#include <baresa/h2/h2_metric.hpp>

#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/h2/h2_reference.hpp>
#include <baresa/h2/mesh_connectivity.hpp>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace baresa {
namespace {

constexpr int kBlock = 64;  // rows per partial energy sum on the device

int blocks(int rows) { return (rows + kBlock - 1) / kBlock; }

// One fixed work-group size (each new local size costs PoCL a compile); ranges are padded
// to whole groups (the runtime's own choice for 26,756 faces is a group of 4).
constexpr size_t kLocal = 64;
size_t padded(size_t n) { return (n + kLocal - 1) / kLocal * kLocal; }
// Faces per work-item in the face kernels (vector lanes, kernels/h2_metric.cl LANES).
constexpr size_t kLanes = 8;
size_t padded_faces(size_t n) {
  const size_t g = kLocal * kLanes;
  return (n + g - 1) / g * g;
}

void check_shape(const Vertices& X, Eigen::Index nV, const char* what) {
  if (X.rows() != nV)
    throw InputError(std::string("H2Metric: ") + what + " has " + std::to_string(X.rows()) +
                     " vertices, the metric's connectivity has " + std::to_string(nV));
}

// Unweighted sums of one segment: A·shear, A·stretch, A·bending, A·rotation, Σ M|h|², Σ|Wh|²/M.
struct RawTerms {
  double v[6] = {0, 0, 0, 0, 0, 0};
};

H2Terms weighted(const RawTerms& r, const H2Parameters& p) {
  H2Terms t;
  t.a1 = p.a1 * r.v[0];
  t.b1 = p.b1 * r.v[1];
  t.c1 = p.c1 * r.v[2];
  t.d1 = p.d1 * r.v[3];
  t.a0 = p.a0 * r.v[4];
  t.a2 = p.a2 * r.v[5];
  return t;
}

}  // namespace

namespace h2_detail {

// ---------------------------------------------------------------------------------------------
// OpenCL state: kernels and buffers, grown to the largest number of segments seen so far.
struct ClState {
  enum class Mode { Energy, PathGradient, SegmentGradients };

  cl::Context& ctx;
  bool fp64;
  size_t real_bytes;
  int nV, nF;
  int nFp;  // faces padded to whole work-groups (the extra faces repeat face 0)
  int nVp;  // vertices padded likewise (per-vertex device arrays are [s][k][nVp])
  int K;    // largest valence: rows of the ELL incidence
  cl::Kernel k_forward, k_vertex, k_energy, k_backward, k_path, k_segments, k_sums;
  cl::Buffer faces, ell;
  int capacity = 0;  // segments the per-segment buffers hold
  cl::Buffer mid, mid_lo, del, del_lo;                  // inputs (lo: fp32 only)
  cl::Buffer area, corner_w, vert_energy, vert_adj;      // forward pass, vertex adjoints
  cl::Buffer face_energy, corner_grad, seg_grad, out;    // face terms, gradients
  cl::Buffer face_sums, vert_sums;                       // partial energy sums
  std::vector<float> stage_f;
  std::vector<double> stage_d;

  // Host inputs of the next run, in double: S x nV x 3 each (mid already centred), and the
  // gradient output (kept to avoid reallocating per call).
  std::vector<double> mid_host, del_host, out_host;

  static int max_valence(const VertexFaceIncidence& inc) {
    int k = 1;
    for (Eigen::Index v = 0; v < inc.num_vertices(); ++v) k = std::max(k, inc.valence(v));
    return k;
  }

  static const cl::Program& program(cl::Context& ctx, bool fp64) {
    const std::string lanes = "-DLANES=" + std::to_string(kLanes);
    return ctx.embedded_program("h2_metric", fp64 ? "-DREAL_DOUBLE " + lanes : lanes);
  }

  ClState(cl::Context& c, bool use_fp64, const Faces& F, const VertexFaceIncidence& inc,
          int num_vertices)
      : ctx(c),
        fp64(use_fp64),
        real_bytes(use_fp64 ? sizeof(double) : sizeof(float)),
        nV(num_vertices),
        nF(static_cast<int>(F.rows())),
        nFp(static_cast<int>(padded_faces(F.rows()))),
        nVp(static_cast<int>(padded_faces(num_vertices))),
        K(max_valence(inc)),
        k_forward(program(c, use_fp64).kernel("h2_face_forward")),
        k_vertex(program(c, use_fp64).kernel("h2_vertex_adjoint")),
        k_energy(program(c, use_fp64).kernel("h2_face_energy")),
        k_backward(program(c, use_fp64).kernel("h2_face_backward")),
        k_path(program(c, use_fp64).kernel("h2_combine_path")),
        k_segments(program(c, use_fp64).kernel("h2_gather_segments")),
        k_sums(program(c, use_fp64).kernel("h2_block_sums")),
        faces(c, sizeof(int) * 3 * padded_faces(F.rows()), CL_MEM_READ_ONLY),
        ell(c, sizeof(int) * static_cast<size_t>(K) * nVp, CL_MEM_READ_ONLY) {
    // Structure of arrays, faces[c][f]; padding faces repeat face 0.
    std::vector<int> fp(3 * static_cast<size_t>(nFp));
    for (int f = 0; f < nFp; ++f)
      for (int c = 0; c < 3; ++c) fp[static_cast<size_t>(c) * nFp + f] = F(f < nF ? f : 0, c);
    faces.write(fp);
    // ELL incidence, ell[k][v]: the k-th corner of vertex v (sorted by face), -1 past it.
    std::vector<int> e(static_cast<size_t>(K) * nVp, -1);
    for (int v = 0; v < nV; ++v)
      for (int k = 0; k < inc.valence(v); ++k)
        e[static_cast<size_t>(k) * nVp + v] = inc.corner[inc.offset[v] + k];
    ell.write(e);
  }

  void reserve(int S) {
    if (S <= capacity) return;
    const size_t r = real_bytes;
    const size_t sv = static_cast<size_t>(S) * nV, sf = static_cast<size_t>(S) * nFp;
    const size_t svp = static_cast<size_t>(S) * nVp;
    mid = cl::Buffer(ctx, r * 3 * sv, CL_MEM_READ_ONLY);
    del = cl::Buffer(ctx, r * 3 * sv, CL_MEM_READ_ONLY);
    if (!fp64) {  // low parts of the split fp32 inputs
      mid_lo = cl::Buffer(ctx, r * 3 * sv, CL_MEM_READ_ONLY);
      del_lo = cl::Buffer(ctx, r * 3 * sv, CL_MEM_READ_ONLY);
    }
    area = cl::Buffer(ctx, r * sf);
    corner_w = cl::Buffer(ctx, r * 9 * sf);
    vert_energy = cl::Buffer(ctx, r * 2 * svp);
    vert_adj = cl::Buffer(ctx, r * 8 * svp);
    face_energy = cl::Buffer(ctx, r * 4 * sf);
    corner_grad = cl::Buffer(ctx, r * 18 * sf);
    seg_grad = cl::Buffer(ctx, r * 6 * svp);  // per segment and vertex: (∂G/∂q, ∂G/∂h)
    out = cl::Buffer(ctx, r * 3 * (sv + nV));  // path gradient, (S+1) x nV x 3
    face_sums = cl::Buffer(ctx, r * 4 * S * blocks(nF));
    vert_sums = cl::Buffer(ctx, r * 2 * S * blocks(nV));
    capacity = S;
  }

  template <class T>
  void set_real(cl::Kernel& k, cl_uint i, double v) {
    k.set_arg(i, static_cast<T>(v));
  }

  // x (n3 values) onto the device through stage: fp64 the values into hi; fp32 hi = (float)x
  // and lo = (float)(x - hi).
  template <class T>
  void upload(std::vector<T>& stage, size_t n3, const std::vector<double>& x, cl::Buffer& hi, cl::Buffer& lo) {
    for (size_t i = 0; i < n3; ++i) stage[i] = static_cast<T>(x[i]);
    hi.write(stage.data(), n3 * sizeof(T));
    if (fp64) return;
    for (size_t i = 0; i < n3; ++i) stage[n3 + i] = static_cast<T>(x[i] - stage[i]);
    lo.write(stage.data() + n3, n3 * sizeof(T));
  }

  // The terms of each of S segments: a fixed-order double reduction of the device's partial
  // sums (fb face blocks of 4 terms, vb vertex blocks of 2).
  template <class T>
  void reduce_partial_sums(int S, int fb, int vb, std::vector<RawTerms>& raw) {
    std::vector<T> fs(static_cast<size_t>(4) * S * fb), vs(static_cast<size_t>(2) * S * vb);
    face_sums.read(fs);
    vert_sums.read(vs);
    raw.assign(S, RawTerms{});
    for (int s = 0; s < S; ++s) {
      for (int b = 0; b < fb; ++b)
        for (int c = 0; c < 4; ++c) raw[s].v[c] += fs[(static_cast<size_t>(s) * fb + b) * 4 + c];
      for (int b = 0; b < vb; ++b)
        for (int c = 0; c < 2; ++c)
          raw[s].v[4 + c] += vs[(static_cast<size_t>(s) * vb + b) * 2 + c];
    }
  }

  // Runs S segments from mid_host/del_host. Fills raw (per segment) and, by mode, out_host
  // (double): PathGradient N x nV x 3 with N = S + 1, SegmentGradients [s][k][nVp], k < 6.
  template <class T>
  void run_typed(int S, Mode mode, const H2Parameters& p, std::vector<RawTerms>& raw,
                 std::vector<double>* out_host) {
    reserve(S);
    std::vector<T>& stage = stage_vec<T>();
    const size_t n3 = static_cast<size_t>(S) * nV * 3;
    // fp64: the values; fp32: hi = (float)x followed by lo = (float)(x - hi).
    stage.resize(fp64 ? n3 : 2 * n3);
    upload(stage, n3, mid_host, mid, mid_lo);
    upload(stage, n3, del_host, del, del_lo);
    const cl::Buffer& mlo = fp64 ? mid : mid_lo;  // unused by the fp64 kernels
    const cl::Buffer& dlo = fp64 ? del : del_lo;

    const size_t gS = static_cast<size_t>(S);
    k_forward.set_args(faces, mid, mlo, del, dlo, nV, nFp, area, corner_w);
    ctx.run(k_forward, {nFp / kLanes, gS}, {kLocal, 1});

    const size_t vgroups = static_cast<size_t>(nVp) / kLanes;
    k_vertex.set_args(ell, K, del, area, corner_w, nV, nVp, nFp);
    set_real<T>(k_vertex, 8, p.a0);
    set_real<T>(k_vertex, 9, p.a2);
    k_vertex.set_arg(10, vert_energy);
    k_vertex.set_arg(11, vert_adj);
    ctx.run(k_vertex, {vgroups, gS}, {kLocal, 1});

    // The face terms, with or without their adjoint.
    cl::Kernel& kf = mode == Mode::Energy ? k_energy : k_backward;
    kf.set_args(faces, mid, mlo, del, dlo, vert_adj, nV, nVp, nFp);
    set_real<T>(kf, 9, p.a1);
    set_real<T>(kf, 10, p.b1);
    set_real<T>(kf, 11, p.c1);
    set_real<T>(kf, 12, p.d1);
    kf.set_arg(13, face_energy);
    kf.set_arg(14, corner_grad);
    ctx.run(kf, {nFp / kLanes, gS}, {kLocal, 1});

    const int fb = blocks(nF), vb = blocks(nV);
    k_sums.set_args(face_energy, nF, 4 * nFp, 1, nFp, 4, kBlock, fb, face_sums);
    ctx.run(k_sums, {padded(fb), gS}, {kLocal, 1});
    k_sums.set_args(vert_energy, nV, 2 * nVp, 1, nVp, 2, kBlock, vb, vert_sums);
    ctx.run(k_sums, {padded(vb), gS}, {kLocal, 1});

    size_t out_count = 0;
    cl::Buffer* result = &out;
    if (mode != Mode::Energy) {
      k_segments.set_args(ell, K, corner_grad, vert_adj, nVp, nFp, seg_grad);
      ctx.run(k_segments, {vgroups, gS}, {kLocal, 1});
    }
    if (mode == Mode::PathGradient) {
      const int N = S + 1;
      k_path.set_args(seg_grad, nV, nVp, N, out);
      ctx.run(k_path, {padded(nV), static_cast<size_t>(N)}, {kLocal, 1});
      out_count = static_cast<size_t>(N) * nV * 3;
    } else if (mode == Mode::SegmentGradients) {
      result = &seg_grad;  // [s][k][nVp]
      out_count = static_cast<size_t>(S) * nVp * 6;
    }

    reduce_partial_sums<T>(S, fb, vb, raw);
    if (out_host && out_count) {
      stage.resize(out_count);
      result->read(stage.data(), out_count * sizeof(T));
      out_host->resize(out_count);
      for (size_t i = 0; i < out_count; ++i) (*out_host)[i] = static_cast<double>(stage[i]);
    }
  }

  void run(int S, Mode mode, const H2Parameters& p, std::vector<RawTerms>& raw,
           std::vector<double>* out_host) {
    if (fp64)
      run_typed<double>(S, mode, p, raw, out_host);
    else
      run_typed<float>(S, mode, p, raw, out_host);
  }

  template <class T>
  std::vector<T>& stage_vec();
};

template <>
std::vector<float>& ClState::stage_vec<float>() {
  return stage_f;
}
template <>
std::vector<double>& ClState::stage_vec<double>() {
  return stage_d;
}

}  // namespace h2_detail

using h2_detail::ClState;

// ---------------------------------------------------------------------------------------------
struct H2Metric::Impl {
  Faces F;
  Eigen::Index nV;
  H2Parameters params;
  ComputeOptions compute;
  VertexFaceIncidence incidence;
  std::unique_ptr<ClState> cl;

  bool reference() const { return compute.backend == Backend::Reference; }

  ClState& device() {
    if (!cl) {
      cl::Context& ctx = cl::Context::get(compute.device);
      const bool fp64 = compute.precision == Precision::Float64;
      if (fp64 && !ctx.device().fp64)
        throw DeviceError("H2Metric: device '" + ctx.device().name +
                          "' has no fp64 support; use fp32 precision");
      cl = std::make_unique<ClState>(ctx, fp64, F, incidence, static_cast<int>(nV));
    }
    return *cl;
  }

  // Stages single-segment inputs (q, h) into the device state, centring q (G depends on q only
  // through edges, so a translation changes nothing but improves fp32 accuracy).
  void stage_segments(ClState& st, const std::vector<const Vertices*>& qs,
                      const std::vector<Vertices>& hs) {
    const size_t n3 = static_cast<size_t>(nV) * 3;
    st.mid_host.resize(qs.size() * n3);
    st.del_host.resize(qs.size() * n3);
    for (size_t s = 0; s < qs.size(); ++s) {
      const Eigen::RowVector3d center = qs[s]->colwise().mean();
      for (Eigen::Index v = 0; v < nV; ++v)
        for (int c = 0; c < 3; ++c) {
          st.mid_host[s * n3 + 3 * v + c] = (*qs[s])(v, c) - center(c);
          st.del_host[s * n3 + 3 * v + c] = hs[s](v, c);
        }
    }
  }
};

H2Parameters parse_h2_parameters(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw InputError(what + ": '" + item + "' is not a number (expected a0,a1,b1,c1,d1,a2)");
    }
  }
  if (values.size() != 6)
    throw InputError(what + ": expected six comma-separated numbers a0,a1,b1,c1,d1,a2, got '" +
                     text + "'");
  for (double v : values)
    if (v < 0) throw InputError(what + ": parameters must be non-negative, got '" + text + "'");
  return {values[0], values[1], values[2], values[3], values[4], values[5]};
}

H2Metric::H2Metric(const Faces& F, Eigen::Index num_vertices, H2Parameters params,
                   ComputeOptions compute)
    : impl_(std::make_unique<Impl>()) {
  if (F.rows() == 0) throw InputError("H2Metric: the mesh has no faces");
  impl_->F = F;
  impl_->nV = num_vertices;
  impl_->params = params;
  impl_->compute = std::move(compute);
  impl_->incidence = vertex_face_incidence(F, num_vertices);
}

H2Metric::~H2Metric() = default;
H2Metric::H2Metric(H2Metric&&) noexcept = default;
H2Metric& H2Metric::operator=(H2Metric&&) noexcept = default;

const H2Parameters& H2Metric::parameters() const { return impl_->params; }
void H2Metric::set_parameters(const H2Parameters& params) { impl_->params = params; }
const Faces& H2Metric::faces() const { return impl_->F; }
Eigen::Index H2Metric::num_vertices() const { return impl_->nV; }
const ComputeOptions& H2Metric::compute() const { return impl_->compute; }

std::string H2Metric::device_description() const {
  if (impl_->reference()) return "reference (C++ fp64)";
  const ClState& st = impl_->device();
  return st.ctx.device().name + (st.fp64 ? " (fp64)" : " (fp32)");
}

H2Terms H2Metric::terms(const Vertices& q, const Vertices& h, const Vertices& k) const {
  Impl& I = *impl_;
  check_shape(q, I.nV, "q");
  check_shape(h, I.nV, "h");
  check_shape(k, I.nV, "k");
  if (I.reference()) return h2ref::terms(I.F, I.incidence, I.params, q, h, k);
  ClState& st = I.device();
  std::vector<RawTerms> raw;
  if (&h == &k || h == k) {
    I.stage_segments(st, {&q}, {h});
    st.run(1, ClState::Mode::Energy, I.params, raw, nullptr);
    return weighted(raw[0], I.params);
  }
  // Polarisation: G(h,k) = (G(h+k,h+k) - G(h-k,h-k)) / 4, term by term.
  I.stage_segments(st, {&q, &q}, {h + k, h - k});
  st.run(2, ClState::Mode::Energy, I.params, raw, nullptr);
  RawTerms r;
  for (int i = 0; i < 6; ++i) r.v[i] = 0.25 * (raw[0].v[i] - raw[1].v[i]);
  return weighted(r, I.params);
}

double H2Metric::inner(const Vertices& q, const Vertices& h, const Vertices& k) const {
  return terms(q, h, k).total();
}

namespace {

// Every energy and gradient leaving the kernels is finite; otherwise an InputError naming the
// term and, where a face of a path point is degenerate (the usual cause), that face.
void check_finite_energy(const H2Metric::Impl& I, const std::vector<Vertices>& path,
                         const H2Terms& t, const std::vector<Vertices>* gradient) {
  const std::pair<const char*, double> terms[] = {
      {"a0 (L2)", t.a0},      {"a1 (shear)", t.a1},    {"b1 (stretch)", t.b1},
      {"c1 (bending)", t.c1}, {"d1 (rotation)", t.d1}, {"a2 (Laplacian)", t.a2}};
  std::string bad;
  for (const auto& [name, value] : terms)
    if (!std::isfinite(value)) {
      bad = std::string("term ") + name + " = " + std::to_string(value);
      break;
    }
  if (bad.empty() && gradient)
    for (size_t i = 0; i < gradient->size() && bad.empty(); ++i)
      for (Eigen::Index v = 0; v < (*gradient)[i].rows(); ++v)
        if (!(*gradient)[i].row(v).allFinite()) {
          bad = "gradient at path point " + std::to_string(i) + ", vertex " + std::to_string(v);
          break;
        }
  if (bad.empty()) return;
  std::string where;
  for (size_t i = 0; i < path.size() && where.empty(); ++i) {
    try {
      validate_nondegenerate(Mesh{path[i], I.F}, "path point " + std::to_string(i));
    } catch (const InputError& e) {
      where = std::string(": ") + e.what();
    }
  }
  throw InputError("H2 path energy is not finite (" + bad + ")" + where);
}

}  // namespace

double H2Metric::path_energy(const std::vector<Vertices>& path, std::vector<Vertices>* gradient,
                             H2Terms* terms_out) const {
  Impl& I = *impl_;
  const int N = static_cast<int>(path.size());
  if (N < 2) throw InputError("H2Metric::path_energy: a path needs at least 2 points");
  for (const auto& q : path) check_shape(q, I.nV, "a path point");
  const double factor = N - 1;
  H2Terms total;
  auto accumulate = [&](const H2Terms& t) {
    total.a0 += t.a0;
    total.a1 += t.a1;
    total.b1 += t.b1;
    total.c1 += t.c1;
    total.d1 += t.d1;
    total.a2 += t.a2;
  };

  if (I.reference()) {
    if (gradient) gradient->assign(N, Vertices::Zero(I.nV, 3));
    for (int s = 0; s + 1 < N; ++s) {
      const Vertices m = 0.5 * (path[s] + path[s + 1]);
      const Vertices d = path[s + 1] - path[s];
      H2Terms t;
      Vertices gq, gh;
      h2ref::energy_and_gradients(I.F, I.incidence, I.params, m, d, &t,
                                  gradient ? &gq : nullptr, gradient ? &gh : nullptr);
      accumulate(t);
      if (gradient) {
        (*gradient)[s] += factor * (0.5 * gq - gh);
        (*gradient)[s + 1] += factor * (0.5 * gq + gh);
      }
    }
  } else {
    ClState& st = I.device();
    const int S = N - 1;
    const size_t n3 = static_cast<size_t>(I.nV) * 3;
    if (!st.fp64)
      for (int i = 0; i < N; ++i)
        validate_precision(path[i], Precision::Float32, "H2 path point " + std::to_string(i));
    st.mid_host.resize(S * n3);
    st.del_host.resize(S * n3);
    const Eigen::RowVector3d center = path[0].colwise().mean();
    for (int s = 0; s < S; ++s) {
      const double* a = path[s].data();
      const double* b = path[s + 1].data();
      double* m = st.mid_host.data() + s * n3;
      double* d = st.del_host.data() + s * n3;
      for (size_t i = 0; i < n3; ++i) {
        m[i] = 0.5 * (a[i] + b[i]) - center(static_cast<int>(i % 3));
        d[i] = b[i] - a[i];
      }
    }
    std::vector<RawTerms> raw;
    std::vector<double>& grad = st.out_host;
    st.run(S, gradient ? ClState::Mode::PathGradient : ClState::Mode::Energy, I.params, raw,
           gradient ? &grad : nullptr);
    for (int s = 0; s < S; ++s) accumulate(weighted(raw[s], I.params));
    if (gradient) {
      gradient->resize(N);
      for (int i = 0; i < N; ++i) {
        (*gradient)[i].resize(I.nV, 3);
        std::copy(grad.begin() + i * n3, grad.begin() + (i + 1) * n3, (*gradient)[i].data());
      }
    }
  }
  check_finite_energy(I, path, total, gradient);
  // Time factor N - 1 (Riemann sum with dt = 1/(N-1)).
  total.a0 *= factor;
  total.a1 *= factor;
  total.b1 *= factor;
  total.c1 *= factor;
  total.d1 *= factor;
  total.a2 *= factor;
  if (terms_out) *terms_out = total;
  return total.total();
}

namespace {
// ∂/∂q G_q(h,h) (which = 0) or ∂/∂h G_q(h,h) (which = 1).
Vertices segment_gradient(H2Metric::Impl& I, const Vertices& q, const Vertices& h, int which);
}  // namespace

Vertices H2Metric::foot_point_gradient(const Vertices& q, const Vertices& h) const {
  check_shape(q, impl_->nV, "q");
  check_shape(h, impl_->nV, "h");
  return segment_gradient(*impl_, q, h, 0);
}

Vertices H2Metric::flat(const Vertices& q, const Vertices& h) const {
  check_shape(q, impl_->nV, "q");
  check_shape(h, impl_->nV, "h");
  return 0.5 * segment_gradient(*impl_, q, h, 1);
}

namespace {
Vertices segment_gradient(H2Metric::Impl& I, const Vertices& q, const Vertices& h, int which) {
  if (I.reference()) {
    Vertices g;
    h2ref::energy_and_gradients(I.F, I.incidence, I.params, q, h, nullptr,
                                which == 0 ? &g : nullptr, which == 1 ? &g : nullptr);
    return g;
  }
  ClState& st = I.device();
  I.stage_segments(st, {&q}, {h});
  std::vector<RawTerms> raw;
  std::vector<double> out;
  st.run(1, ClState::Mode::SegmentGradients, I.params, raw, &out);
  Vertices g(I.nV, 3);
  for (Eigen::Index v = 0; v < I.nV; ++v)
    for (int c = 0; c < 3; ++c) g(v, c) = out[static_cast<size_t>(3 * which + c) * st.nVp + v];
  return g;
}
}  // namespace

}  // namespace baresa
