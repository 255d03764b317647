#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/stage.hpp>
#include <baresa/model/sequence_registration.hpp>
#include "model/view_rounds.hpp"
#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

namespace baresa {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}


// One frame while it is not final.
struct Frame {
  int index = 0;
  std::string name, reason;
  std::optional<Mesh> scan;  // own frame
  ScanView view;             // how the scan covers the body (its own frame)
  bool single_view = false;  // compared with the faces its camera sees (compared_as_single_view)
  Mesh scan_model;           // g T (model frame)
  SimilarityTransform g;
  std::optional<RigidAlignmentResult> alignment;
  Eigen::VectorXd code;
  bool has_code = false;
  PointTermFunction data;  // λ-free D/<T,T> at the last stage, on the current g
  double sigma = 0.0;
  SumMethod sum_method = SumMethod::Dense;
  bool searched = false, search_kept = false;
  std::string search_note;
  double start_sigma = 0.0;
  double predicted_data = 0.0;
  std::vector<StageReport> stages;
  std::vector<RegistrationStart> starts;
  std::string start_label = "prediction";
  std::optional<RegistrationRetry> retry;  // the frame's search's second search, when it ran
  double seconds = 0.0;
};

class Solver {
 public:
  Solver(const LatentModel& model, const SequenceOptions& options, const LatentContext& context)
      : model_(model), o_(options), ctx_(context), param_(model.parametrization()), n_(model.pose_dims()),
        m_(model.shape_dims()), k_(model.code_size()) {
    ro_ = o_.registration;
    if (ro_.schedule.stages.empty()) ro_.schedule = registration_schedule(model);
    mu_ = sequence_temporal_weight(o_);
    const Vertices& V = model.template_mesh().V;
    const Eigen::Vector3d e = V.colwise().maxCoeff() - V.colwise().minCoeff();
    Eigen::Index up = 0;
    e.maxCoeff(&up);
    Eigen::Vector3d rest = e;
    rest[up] = 0;
    if (e[up] > 1.2 * rest.maxCoeff()) up_ = Eigen::Vector3d::Unit(up);
    const Eigen::LLT<Eigen::MatrixXd> llt(ctx_.metric_gram);
    if (ctx_.metric_gram.size() > 0 && llt.info() == Eigen::Success) gram_llt_ = llt;
  }

  double mu() const { return mu_; }

  std::size_t last_stage() const { return ro_.schedule.stages.size() - 1; }

  // D/<T,T> of a frame's scan at its current alignment with the kernel of schedule stage `stage`.
  PointTermFunction data_term(const Frame& f, std::size_t stage, double* sigma, SumMethod* method) const {
    const Mesh moved{f.g.apply(f.scan->V), f.scan->F};
    const StageSetup s = setup(stage, moved);
    auto kernel = std::make_shared<const VarifoldKernel>(stage_varifold_options(s));
    if (sigma) *sigma = s.sigma;
    if (method) *method = s.sum_method != SumMethod::Auto ? s.sum_method : SumMethod::Dense;
    return normalised_distance_term(kernel, kernel->prepare_target(moved), data_faces(f));
  }

  // The body's faces a frame's data term compares with its scan: all of them, or for a
  // single-view frame those its camera sees of the body of its current code (the camera's
  // direction carried into the model frame by the frame's alignment), as register_scan does.
  Faces data_faces(const Frame& f) const {
    if (!f.single_view) return model_.faces();
    return faces_seen_by_view(Mesh{param_->decode(f.code), model_.faces()}, f.g.rotation * f.view.toward);
  }

  // The data term of a frame at its current alignment (last stage of the schedule).
  void set_data_term(Frame& f) const {
    f.scan_model = Mesh{f.g.apply(f.scan->V), f.scan->F};
    f.data = data_term(f, last_stage(), &f.sigma, &f.sum_method);
  }

  double lambda() const { return lambda_; }
  const Schedule& schedule() const { return ro_.schedule; }

  StageSetup setup(std::size_t stage, const Mesh& scan_model) const {
    const double diag = (scan_model.V.colwise().maxCoeff() - scan_model.V.colwise().minCoeff()).norm();
    StageSetup s;
    s.index = static_cast<int>(stage);
    s.count = static_cast<int>(ro_.schedule.stages.size());
    s.stage = ro_.schedule.stages[stage];
    s.stage.points = 2;
    s.sigma = ro_.schedule.sigma_metres(s.stage, diag);
    s.sum_method = ro_.sum_method != SumMethod::Auto ? ro_.sum_method : s.stage.sum_method;
    // A frame's coarser stages only bring it near: clustered sums there (the last stage, the
    // frames' data term, keeps the schedule's method).
    if (o_.coarse_clustered && stage + 1 < ro_.schedule.stages.size() && s.sum_method == SumMethod::Auto)
      s.sum_method = SumMethod::Clustered;
    s.truncate = ro_.truncate && 4.0 * s.sigma < 0.25 * diag;
    s.compute = ro_.varifold_compute;
    s.faces = model_.faces();
    return s;
  }

  // E(q_a, q_b) for one step and its gradient with respect to q_b (and q_a when asked).
  double step_energy(const Vertices& qa, const Vertices& qb, Vertices* ga, Vertices* gb) const {
    std::vector<Vertices> grad;
    const double e = ctx_.metric->path_energy({qa, qb}, (ga || gb) ? &grad : nullptr);
    if (ga) *ga = grad[0];
    if (gb) *gb = grad[1];
    return e;
  }

  // The objective over frames w[0..W-1] (their codes are unknowns as the layout says), with
  // `left` the fixed code before them (null: none). Layout: per frame its pose (n) or, with
  // free shape, its whole code; then the shared shape (m) when `shape_free`.
  struct Layout {
    int frames = 0;
    bool whole_codes = false;  // free shape: each frame's whole code
    bool shape_free = false;
    Eigen::Index per_frame = 0, size = 0;
  };
  Layout layout(int frames, bool shape_free) const {
    Layout l;
    l.frames = frames;
    l.whole_codes = o_.free_shape;
    l.shape_free = shape_free && !o_.free_shape && m_ > 0;
    l.per_frame = l.whole_codes ? k_ : n_;
    l.size = l.per_frame * frames + (l.shape_free ? m_ : 0);
    return l;
  }
  Eigen::VectorXd pack(const Layout& l, const std::vector<Frame*>& w) const {
    Eigen::VectorXd x(l.size);
    for (int j = 0; j < l.frames; ++j) x.segment(j * l.per_frame, l.per_frame) = w[j]->code.head(l.per_frame);
    if (l.shape_free) x.tail(m_) = shape_;
    return x;
  }
  Eigen::VectorXd code_of(const Layout& l, const Eigen::VectorXd& x, int j) const {
    if (l.whole_codes) return x.segment(j * k_, k_);
    Eigen::VectorXd c(k_);
    c.head(n_) = x.segment(j * n_, n_);
    if (m_ > 0) c.tail(m_) = l.shape_free ? Eigen::VectorXd(x.tail(m_)) : shape_;
    return c;
  }
  void unpack(const Layout& l, const Eigen::VectorXd& x, const std::vector<Frame*>& w) {
    if (l.shape_free) shape_ = x.tail(m_);
    for (int j = 0; j < l.frames; ++j) w[j]->code = code_of(l, x, j);
  }

  struct Parts {
    double total = 0, data = 0, prior = 0, temporal = 0;
  };
  Parts objective(const Layout& l, const std::vector<Frame*>& w, const Eigen::VectorXd* left,
                  const Eigen::VectorXd& x, Eigen::VectorXd* g) const {
    Parts p;
    std::vector<Vertices> q;
    if (left) q.push_back(param_->decode(*left));
    const int off = left ? 1 : 0;
    for (int j = 0; j < l.frames; ++j) q.push_back(param_->decode(code_of(l, x, j)));
    std::vector<Vertices> vg(q.size(), Vertices::Zero(q[0].rows(), 3));
    const Vertices& mean = model_.template_mesh().V;
    for (int j = 0; j < l.frames; ++j) {
      const Frame& f = *w[j];
      if (!f.scan) continue;  // bridged: the temporal term alone
      Vertices gd, gp;
      const double d = f.data(q[off + j], g ? &gd : nullptr);
      const double e = step_energy(mean, q[off + j], nullptr, g ? &gp : nullptr);
      p.data += lambda() * d;
      p.prior += e;
      if (g) vg[off + j] += lambda() * gd + gp;
    }
    if (mu_ > 0 && q.size() >= 2) {
      // Σ_k E(q_k, q_{k+1}) = path_energy / (N − 1) (the path energy carries the time factor).
      std::vector<Vertices> pg;
      const double scale = mu_ / static_cast<double>(q.size() - 1);
      p.temporal = scale * ctx_.metric->path_energy(q, g ? &pg : nullptr);
      if (g)
        for (std::size_t i = 0; i < q.size(); ++i) vg[i] += scale * pg[i];
    }
    p.total = p.data + p.prior + p.temporal;
    if (g) {
      g->setZero(l.size);
      for (int j = 0; j < l.frames; ++j) {
        const Eigen::VectorXd gc = param_->pullback(vg[off + j]);
        g->segment(j * l.per_frame, l.per_frame) += gc.head(l.per_frame);
        if (l.shape_free) g->tail(m_) += gc.tail(m_);
      }
    }
    return p;
  }

  // Block-diagonal approximate inverse Hessian: per scanned frame the single-frame registration
  // model [2 G + λ c A]⁻¹ (latent_data_preconditioner with N = 2), per bridged frame (4 μ G)⁻¹
  // (two temporal neighbours); the shared shape averages the frames' blocks, H_ss ≈ W H_j,ss:
  // P = Sᵀ diag(H_j⁻¹) S with S g = [g_pose,j ; g_shape / W]_j (symmetric positive definite).
  LinearOperator preconditioner(const Layout& l, const std::vector<Frame*>& w) const {
    if (ctx_.metric_gram.size() == 0) return {};
    std::vector<LinearOperator> blocks;
    for (const Frame* f : w) {
      LinearOperator b;
      if (f->scan) {
        PathProblem problem;
        problem.parametrization = param_;
        problem.energy = path_energy_function(ctx_.metric);
        problem.start_fixed = true;
        problem.end_fixed = false;
        problem.end_term = f->data;
        problem.end_weight = lambda();
        const PathCodes path = {Eigen::VectorXd(Eigen::VectorXd::Zero(k_)), f->code};
        b = latent_data_preconditioner(ctx_, *param_, problem, path, lambda(), f->sigma);
      } else if (gram_llt_ && mu_ > 0) {
        const double s = 1.0 / (4.0 * mu_);
        const auto& llt = *gram_llt_;
        b = [llt, s](const Eigen::VectorXd& v) { return Eigen::VectorXd(s * llt.solve(v)); };
      }
      if (!b) return {};
      blocks.push_back(b);
    }
    const int W = l.frames;
    const Eigen::Index n = n_, m = m_, k = k_;
    return [l, blocks, W, n, m, k](const Eigen::VectorXd& g) {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(g.size());
      for (int j = 0; j < W; ++j) {
        Eigen::VectorXd full = Eigen::VectorXd::Zero(k);
        if (l.whole_codes) full = g.segment(j * k, k);
        else {
          full.head(n) = g.segment(j * n, n);
          if (l.shape_free) full.tail(m) = g.tail(m) / W;
        }
        const Eigen::VectorXd h = blocks[j](full);
        if (l.whole_codes) out.segment(j * k, k) = h;
        else {
          out.segment(j * n, n) = h.head(n);
          if (l.shape_free) out.tail(m) += h.tail(m) / W;
        }
      }
      return out;
    };
  }

  // Minimises the objective over the frames of w; returns the stage-like report.
  // `stage`: the schedule stage whose kernel and λ the data terms take (default: the last).
  StageReport solve(const std::vector<Frame*>& w, const Eigen::VectorXd* left, bool shape_free, int iterations,
                    const std::string& what, std::optional<std::size_t> stage_in = std::nullopt) {
    const auto t0 = Clock::now();
    const std::size_t stage = stage_in.value_or(last_stage());
    lambda_ = ro_.schedule.stages[stage].lambda;
    std::vector<PointTermFunction> kept;
    std::vector<double> kept_sigma;
    std::vector<SumMethod> kept_method;
    if (stage != last_stage())
      for (Frame* f : w) {
        kept.push_back(f->data);
        kept_sigma.push_back(f->sigma);
        kept_method.push_back(f->sum_method);
        if (f->scan) f->data = data_term(*f, stage, &f->sigma, &f->sum_method);
      }
    const Layout l = layout(static_cast<int>(w.size()), shape_free);
    Eigen::VectorXd x = pack(l, w);
    LbfgsOptions lo;
    lo.relative_gradient_tolerance = 1e-5;
    lo.function_tolerance = 1e-9;
    int evaluations = 0;
    const LbfgsObjective f = [&](const Eigen::VectorXd& y, Eigen::VectorXd& g) {
      ++evaluations;
      return objective(l, w, left, y, &g).total;
    };
    // With a single-view frame in the window the solve runs in rounds (view_rounds.hpp), its
    // seen faces chosen again from its code before each round after the first; otherwise one
    // solve.
    const bool rounds = std::any_of(w.begin(), w.end(), [](const Frame* x) { return x->scan && x->single_view; });
    LbfgsReport r;
    double initial = 0.0;
    const int spent = solve_in_view_rounds(iterations, rounds, [&](int k, bool first) {
      if (!first)
        for (Frame* fr : w)
          if (fr->scan && fr->single_view) fr->data = data_term(*fr, stage, &fr->sigma, &fr->sum_method);
      lo.max_iterations = k;
      const LinearOperator pre = preconditioner(l, w);
      r = minimize_lbfgs(f, x, lo, {}, pre);
      unpack(l, x, w);
      if (first) initial = r.initial_value;
      return r.iterations;
    });
    r.initial_value = initial;
    r.iterations = spent;
    const Parts p = objective(l, w, left, x, nullptr);
    if (o_.progress) {
      char buf[240];
      std::snprintf(buf, sizeof buf, "%s: %s of %zu frames from %d, sigma %.3g: F %.6e -> %.6e (data %.4e, prior %.4g, "
                    "temporal %.4g), %d it, %s, %.2f s", o_.label.c_str(), what.c_str(), w.size(), w.front()->index,
                    w.front()->sigma, r.initial_value, p.total, p.data / lambda_, p.prior, p.temporal, r.iterations,
                    r.stop_reason.c_str(), since(t0));
      progress(buf);
    }
    const double stage_sigma = w.front()->sigma;  // this stage's (the frames' own is restored below)
    const SumMethod stage_method = w.front()->sum_method;
    for (std::size_t i = 0; i < kept.size(); ++i)
      w[i]->data = kept[i], w[i]->sigma = kept_sigma[i], w[i]->sum_method = kept_method[i];
    // A single-view frame's last-stage term with the faces seen of the body it has now.
    for (Frame* fr : w)
      if (fr->scan && fr->single_view && (rounds || !kept.empty()))
        fr->data = data_term(*fr, last_stage(), &fr->sigma, &fr->sum_method);
    StageReport rep;
    rep.index = static_cast<int>(stage);
    rep.stage = ro_.schedule.stages[stage];
    rep.stage.points = 2;
    rep.stage.iterations = iterations;
    rep.sigma = stage_sigma;
    rep.sum_method = stage_method;
    rep.points = 2;
    rep.energy = p.prior + p.temporal;
    rep.end_data = p.data / lambda();
    rep.objective = p.total;
    rep.gradient_norm = r.gradient_norm;
    rep.iterations = r.iterations;
    rep.evaluations = evaluations;
    rep.stop_reason = what + ": " + r.stop_reason;
    rep.seconds = since(t0);
    return rep;
  }

  // The rigid refit of a frame's alignment to the body of its current code, from its g.
  void refit_alignment(Frame& f) const {
    const Mesh body{param_->decode(f.code), data_faces(f)};
    const Mesh moved{f.g.apply(f.scan->V), f.scan->F};
    RigidAlignmentOptions ao = ro_.alignment_options;
    ao.scale = ro_.alignment == PreAlignment::Similarity;
    ao.start_rotations = {Eigen::Matrix3d::Identity()};
    // An upright body turns about the template's vertical (its longest extent) only, as the
    // single-scan pre-alignment does: a free rotation refitted frame after frame drifts into a tilt.
    ao.axis = up_;
    ao.start_iterations = std::max(1, o_.rigid_iterations / 2);
    ao.iterations = o_.rigid_iterations;
    ao.sigma = ro_.refine_sigma > 0 ? ro_.refine_sigma : setup(ro_.schedule.stages.size() - 1, moved).sigma;
    ao.kernel = OrientationKernel::Current;
    ao.compute = ro_.varifold_compute;
    const double diag = (moved.V.colwise().maxCoeff() - moved.V.colwise().minCoeff()).norm();
    ao.truncate = ro_.truncate && 4.0 * ao.sigma < 0.25 * diag;
    ao.sum_method = ro_.sum_method;
    ao.progress = false;
    const RigidAlignmentResult r = rigid_align(body, moved, ao);
    f.g = r.target_to_source.after(f.g);
    f.alignment = r;
    f.alignment->target_to_source = f.g;
  }

  // The first stage of a frame's own solve: the finest stage whose σ is at least `motion` (the
  // largest vertex step of the last frame pair, metres: how far the prediction may be off), the
  // coarsest allowed the first with σ <= frame_sigma (the last stage when none is).
  std::size_t frame_first_stage(const Frame& f, double motion) const {
    const std::size_t last = last_stage();
    std::size_t first = last;
    for (std::size_t st = 0; st <= last; ++st)
      if (setup(st, f.scan_model).sigma <= o_.frame_sigma * (1 + 1e-9)) {
        first = st;
        break;
      }
    std::size_t start = first;
    while (start < last && setup(start + 1, f.scan_model).sigma >= motion) ++start;
    return start;
  }

  // A frame's own solve (the code before it fixed), coarse to fine from `first` to the last
  // stage, each with its σ and λ until converged or frame_iterations.
  void frame_solve(Frame& f, const Eigen::VectorXd& left, std::size_t first) {
    if (o_.frame_iterations <= 0) return;
    f.start_sigma = setup(first, f.scan_model).sigma;
    for (std::size_t st = first; st <= last_stage(); ++st)
      f.stages.push_back(solve({&f}, &left, false, o_.frame_iterations, "frame", st));
  }

  const Eigen::Vector3d& up() const { return up_; }

  // register's vertex-space refinement of the body of `code` onto `scan_model` (the scan in the
  // model frame): register_scan from that code in that frame with no latent iterations (one
  // stage of 0 iterations, no search, no alignment), so the code stays and only its refinement
  // runs.
  std::optional<RegistrationRefinement> refinement(const Mesh& scan_model, const Eigen::VectorXd& code) const {
    RegistrationOptions ro = ro_;
    ro.refine = true;
    if (ro.refine_schedule.stages.empty()) ro.refine_schedule = refinement_schedule(ro_.schedule);
    ro.schedule.stages = {ro_.schedule.stages.back()};
    ro.schedule.stages.back().iterations = 0;
    ro.points = 2;
    ro.alignment = PreAlignment::None;
    ro.refine_alignment = false;
    ro.starts = 0;
    BasinCandidate c;
    c.label = "sequence frame";
    c.code = code;
    ro.offered_starts = {c};
    ro.progress = o_.progress;
    ro.label = o_.label + " refinement";
    return register_scan(model_, scan_model, ro, &ctx_).refinement;
  }

  double frame_data(const Frame& f) const { return f.scan ? f.data(param_->decode(f.code), nullptr) : 0.0; }

  const LatentModel& model_;
  SequenceOptions o_;
  RegistrationOptions ro_;
  const LatentContext& ctx_;
  std::shared_ptr<const AffineParametrization> param_;
  Eigen::Index n_, m_, k_;
  double mu_ = 0.0;
  double lambda_ = 0.0;  // the data weight of the solve under way
  Eigen::Vector3d up_ = Eigen::Vector3d::Zero();  // the template's vertical (zero: not upright)
  std::optional<Eigen::LLT<Eigen::MatrixXd>> gram_llt_;
  Eigen::VectorXd shape_;
};

}  // namespace

void check_sequence_options(const SequenceOptions& options) {
  check_integer_range("sequence", "window", options.window, 1, 64);
  check_positive_at_most("sequence", "fps", options.fps, 1000);
  check_non_negative("sequence", "temporal_weight", options.temporal_weight);
  check_non_negative("sequence", "search_ratio", options.search_ratio);
  check_positive("sequence", "frame_sigma", options.frame_sigma);
  check_integer_at_least("sequence", "frame_iterations", options.frame_iterations, 0);
  check_integer_at_least("sequence", "window_iterations", options.window_iterations, 0);
  check_integer_at_least("sequence", "rigid_iterations", options.rigid_iterations, 0);
  check_registration_options(options.registration);
}

namespace {

// The inputs register_sequence checks before any work.
void check_sequence_inputs(const LatentModel& model, int count, const SequenceOptions& options,
                           const SequencePrefix& prefix) {
  if (count < 1) throw InputError("sequence: no frames");
  check_sequence_options(options);
  if (prefix.codes.size() != prefix.scan_to_model.size() || static_cast<int>(prefix.codes.size()) > count)
    throw InputError("sequence: the resumed frames do not fit the sequence");
  for (const auto& c : prefix.codes)
    if (c.size() != model.code_size()) throw InputError("sequence: a resumed code has the wrong size");
}

// One frame read and its scan validated (an invalid scan is dropped with the reason: bridged).
Frame read_frame(const SequenceReader& read, int k) {
  SequenceFrame in = read(k);
  Frame f;
  f.index = k;
  f.name = in.name;
  f.reason = in.problem;
  f.scan = std::move(in.scan);
  if (f.scan) {
    try {
      validate(*f.scan, f.name);
      if (f.scan->F.rows() == 0) throw InputError(f.name + ": no faces");
    } catch (const InputError& e) {
      f.scan.reset();
      f.reason = e.what();
    }
  }
  return f;
}

// The state of one register_sequence run: the frames made final (the prefix, then every frame
// that leaves the window) and the window of frames not final yet.
class SequenceRun {
 public:
  SequenceRun(const LatentModel& model, const SequenceOptions& options, const LatentContext& context,
              const SequencePrefix& prefix, const SequenceFrameDone& done, int count)
      : model_(model), options_(options), context_(context), done_(done), s_(model, options, context),
        param_(model.parametrization()), final_codes_(prefix.codes), final_g_(prefix.scan_to_model) {
    result_.mu = s_.mu();
    result_.device = context.device;
    result_.codes = Eigen::MatrixXd::Zero(count, model.code_size());
    for (std::size_t i = 0; i < final_codes_.size(); ++i) result_.codes.row(i) = final_codes_[i].transpose();
    shape_frozen_ = !final_codes_.empty();
    if (shape_frozen_) s_.shape_ = model.shape_part(final_codes_.front());
  }

  SequenceResult run(int count, const SequenceReader& read) {
    const int start = static_cast<int>(final_codes_.size());
    // Frames without a code yet (missing frames before the first scan): they take the first code.
    for (int k = start; k < count; ++k) {
      const auto tf = Clock::now();
      Frame f = read_frame(read, k);
      if (f.scan) {
        f.view = scan_view(*f.scan);
        f.single_view = compared_as_single_view(f.view, s_.ro_);
      }
      // The codes before k, most recent last (window, then final).
      std::vector<const Eigen::VectorXd*> before;
      for (auto it = window_.rbegin(); it != window_.rend() && before.size() < 2; ++it)
        if (it->has_code) before.push_back(&it->code);
      for (auto it = final_codes_.rbegin(); it != final_codes_.rend() && before.size() < 2; ++it)
        before.push_back(&*it);
      const SimilarityTransform* g_prev = nullptr;
      if (!window_.empty()) g_prev = &window_.back().g;
      else if (!final_g_.empty()) g_prev = &final_g_.back();

      if (!f.scan) bridge(f, before, g_prev);
      else if (before.empty()) register_first(f);
      else register_next(f, before, g_prev);
      if (f.scan && f.has_code) {
        data_history_.push_back(s_.frame_data(f));  // the level of the frames so far (the search test)
        prev_centroid_ = f.scan->V.colwise().mean().transpose();
      } else {
        prev_centroid_.reset();
      }
      f.seconds += since(tf);
      window_.push_back(std::move(f));
      solve_window();
      while (static_cast<int>(window_.size()) >= options_.window && !window_.empty() && window_.front().has_code)
        finalize_front();
    }
    if (final_codes_.empty() &&
        std::none_of(window_.begin(), window_.end(), [](const Frame& f) { return f.has_code; }))
      throw InputError("sequence: no frame has a readable scan");
    while (!window_.empty()) finalize_front();
    return std::move(result_);
  }

 private:
  void log(const std::string& line) const {
    if (options_.progress) progress(options_.label + ": " + line);
  }

  // A frame without a scan: the code before it extrapolated by the last step (pose part), the
  // alignment of the frame before it.
  void bridge(Frame& f, const std::vector<const Eigen::VectorXd*>& before, const SimilarityTransform* g_prev) {
    log("frame " + std::to_string(f.index) + " bridged: " + f.reason);
    if (!before.empty()) {
      f.code = *before[0];
      if (before.size() > 1) f.code.head(model_.pose_dims()) += before[0]->head(model_.pose_dims()) - before[1]->head(model_.pose_dims());
      f.has_code = true;
    }
    if (g_prev) f.g = *g_prev;
  }

  // The first scan: the single-scan registration with its global search.
  void register_first(Frame& f) {
    RegistrationOptions ro = s_.ro_;
    ro.progress = options_.progress;
    ro.label = options_.label + " frame " + std::to_string(f.index);
    const RegistrationResult r = register_scan(model_, *f.scan, ro, &context_);
    f.code = r.code;
    f.has_code = true;
    f.g = r.scan_to_model;
    f.alignment = r.alignment;
    if (f.alignment) f.alignment->target_to_source = f.g;
    f.stages = r.stages;
    f.starts = r.starts;
    f.start_label = r.start_label;
    f.retry = r.retry;
    f.searched = f.search_kept = true;
    if (!options_.free_shape && !shape_frozen_) s_.shape_ = model_.shape_part(r.code);
    s_.set_data_term(f);
    f.predicted_data = s_.frame_data(f);
    for (Frame& w : window_)  // missing frames before it take its code and alignment
      if (!w.has_code) w.code = f.code, w.has_code = true, w.g = f.g;
  }

  // Prediction: the previous code extrapolated by the last step (pose part), the shape shared;
  // the alignment keeps the scan where it lay on the previous body (same rotation; the
  // translation follows the body's centroid and the scan's). The previous code itself
  // (no motion) when its data term is lower: a jump in the last step is not doubled.
  void predict(Frame& f, const std::vector<const Eigen::VectorXd*>& before, const SimilarityTransform* g_prev) {
    const Eigen::Index n = model_.pose_dims();
    const SimilarityTransform g0 = g_prev ? *g_prev : SimilarityTransform{};
    const Eigen::Vector3d centroid = f.scan->V.colwise().mean().transpose();
    const Eigen::Vector3d body_prev = param_->decode(*before[0]).colwise().mean().transpose();
    auto placed = [&](const Eigen::VectorXd& code) {
      SimilarityTransform g = g0;
      if (prev_centroid_ && before.size() >= 1) {
        const Eigen::Vector3d body = param_->decode(code).colwise().mean().transpose();
        g.translation += body - body_prev - g.scale * g.rotation * (centroid - *prev_centroid_);
      }
      return g;
    };
    Eigen::VectorXd still = *before[0];
    if (!options_.free_shape && model_.shape_dims() > 0) still = model_.with_shape(still, s_.shape_);
    f.code = still;
    f.g = placed(still);
    f.has_code = true;
    s_.set_data_term(f);
    f.predicted_data = s_.frame_data(f);
    if (before.size() > 1) {
      Frame moving = f;
      moving.code.head(n) += before[0]->head(n) - before[1]->head(n);
      moving.g = placed(moving.code);
      s_.set_data_term(moving);
      const double d = s_.frame_data(moving);
      if (d <= f.predicted_data) {
        f = std::move(moving);
        f.predicted_data = d;
      }
    }
  }

  // A scan after the first: the prediction, the frame's own solve, the alignment refit and,
  // when its data term is off the level of the frames so far, the global search.
  void register_next(Frame& f, const std::vector<const Eigen::VectorXd*>& before, const SimilarityTransform* g_prev) {
    predict(f, before, g_prev);
    const Eigen::VectorXd predicted = f.code;
    const SimilarityTransform predicted_g = f.g;
    // The frame's own solve, the code before it fixed, from the stage its motion calls for.
    const Eigen::VectorXd left = *before[0];
    double motion = std::numeric_limits<double>::infinity();
    if (before.size() > 1)
      motion = (param_->decode(*before[0]) - param_->decode(*before[1])).rowwise().norm().maxCoeff();
    s_.frame_solve(f, left, s_.frame_first_stage(f, motion));
    // The alignment refitted to the solved body (about the vertical), kept when it turns the
    // scan by at most max_turn_degrees: the heading is the sequence's, not refitted per frame.
    if (s_.ro_.alignment != PreAlignment::None && options_.rigid_iterations > 0) {
      Frame refit = f;
      s_.refit_alignment(refit);
      const double turn = s_.up().squaredNorm() > 0 ? heading_difference_degrees(f.g, refit.g, s_.up()) : 0.0;
      s_.set_data_term(refit);
      if (std::abs(turn) <= options_.max_turn_degrees && s_.frame_data(refit) < s_.frame_data(f)) f = std::move(refit);
      else s_.set_data_term(f);
    }
    const double own_data = s_.frame_data(f);
    const double med = median(data_history_);
    if (options_.search_ratio > 0 && med > 0 && own_data > options_.search_ratio * med) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "frame %d: D/<T,T> %.4e > %.3g x median %.4e: global search", f.index,
                    own_data, options_.search_ratio, med);
      log(buf);
      search(f, g_prev, predicted, predicted_g, left);
    }
  }

  // Not at the level of the frames so far: the global search, the prediction offered as one of
  // its starts, then the last stage of the frame's own objective from its result; kept when it
  // keeps the sequence's heading and lowers the objective.
  void search(Frame& f, const SimilarityTransform* g_prev, const Eigen::VectorXd& predicted,
              const SimilarityTransform& predicted_g, const Eigen::VectorXd& left) {
    char buf[160];
    RegistrationOptions ro = s_.ro_;
    ro.progress = options_.progress;
    ro.label = options_.label + " frame " + std::to_string(f.index);
    BasinCandidate offered;
    offered.label = "prediction";
    offered.code = predicted;
    offered.scan_to_model = predicted_g;
    ro.offered_starts.push_back(offered);
    const RegistrationResult r = register_scan(model_, *f.scan, ro, &context_);
    f.searched = true;
    const double turn = heading_difference_degrees(g_prev ? *g_prev : f.g, r.scan_to_model, s_.up());
    if (s_.up().squaredNorm() > 0 && std::abs(turn) > 90.0) {
      std::snprintf(buf, sizeof buf, "the search turned the body %.0f deg from the sequence's heading", turn);
      f.search_note = buf;
      log("frame " + std::to_string(f.index) + ": " + f.search_note + ": not kept");
      return;
    }
    Frame c = f;
    c.code = options_.free_shape || model_.shape_dims() == 0 ? r.code : model_.with_shape(r.code, s_.shape_);
    c.g = r.scan_to_model;
    c.alignment = r.alignment;
    if (c.alignment) c.alignment->target_to_source = c.g;
    s_.set_data_term(c);
    c.stages = r.stages;
    s_.frame_solve(c, left, s_.last_stage());
    c.start_sigma = f.start_sigma;
    const double of = f.stages.empty() ? 0 : f.stages.back().objective;
    const double oc = c.stages.back().objective;
    if (oc < of || f.stages.empty()) {
      c.search_kept = true;
      c.starts = r.starts;
      c.start_label = r.start_label;
      c.retry = r.retry;
      f = std::move(c);
    } else {
      f.search_note = "the search's objective is not lower";
    }
  }

  // The joint solve of the window (codes before it fixed), once a frame has a scan.
  void solve_window() {
    bool any_scan = false;
    for (const Frame& w : window_) any_scan = any_scan || (w.has_code && w.scan);
    if (!(any_scan && options_.window_iterations > 0 && (window_.size() > 1 || !shape_frozen_))) return;
    std::vector<Frame*> w;
    for (Frame& x : window_)
      if (x.has_code) w.push_back(&x);
    const Eigen::VectorXd* left = final_codes_.empty() ? nullptr : &final_codes_.back();
    interpolate_bridged(w, left);
    const StageReport rep = s_.solve(w, left, !shape_frozen_, options_.window_iterations, "window");
    for (Frame* x : w) {
      x->seconds += rep.seconds / static_cast<double>(w.size());
      if (!x->stages.empty() && x->stages.back().stop_reason.rfind("window", 0) == 0) x->stages.back() = rep;
      else x->stages.push_back(rep);
    }
  }

  // A bridged frame with scanned frames on both sides starts from the straight interpolation of
  // their codes (its extrapolated start may lie far off); the path energy then places it.
  static void interpolate_bridged(const std::vector<Frame*>& w, const Eigen::VectorXd* left) {
    for (std::size_t j = 0; j < w.size(); ++j) {
      if (w[j]->scan) continue;
      int a = -1, b = -1;
      for (int i = static_cast<int>(j) - 1; i >= 0 && a < 0; --i)
        if (w[i]->scan) a = i;
      for (std::size_t i = j + 1; i < w.size() && b < 0; ++i)
        if (w[i]->scan) b = static_cast<int>(i);
      if (b < 0) continue;
      const Eigen::VectorXd& ca = a >= 0 ? w[a]->code : (left ? *left : w[b]->code);
      const double ia = a >= 0 ? w[a]->index : (left ? w[0]->index - 1.0 : w[b]->index);
      const double t = w[b]->index > ia ? (w[j]->index - ia) / (w[b]->index - ia) : 1.0;
      w[j]->code = (1.0 - t) * ca + t * w[b]->code;
    }
  }

  // The window's first frame made final: its result reported (done) and kept.
  void finalize_front() {
    Frame& f = window_.front();
    SequenceFrameResult fr = frame_result(f);
    final_codes_.push_back(f.code);
    final_g_.push_back(f.g);
    result_.codes.row(f.index) = f.code.transpose();
    if (!shape_frozen_) shape_frozen_ = true;  // the first window has solved the shape
    char buf[200];
    std::snprintf(buf, sizeof buf, "frame %d %s: D/<T,T> %.4e, E to previous %.4g, %.1f s%s", f.index,
                  fr.status.c_str(), fr.data, fr.energy_to_previous, fr.seconds,
                  f.searched ? (f.search_kept ? " (searched, kept)" : " (searched)") : "");
    log(buf);
    window_.pop_front();
    if (done_) done_(fr);
    result_.frames.push_back(std::move(fr));
  }

  // A final frame's result (before it joins the final frames).
  SequenceFrameResult frame_result(const Frame& f) const {
    SequenceFrameResult fr;
    fr.index = f.index;
    fr.name = f.name;
    fr.status = f.scan ? "registered" : "bridged";
    fr.reason = f.reason;
    fr.searched = f.searched;
    fr.search_kept = f.search_kept;
    fr.search_note = f.search_note;
    fr.start_sigma = f.start_sigma;
    if (!final_g_.empty() && s_.up().squaredNorm() > 0)
      fr.heading_degrees = heading_difference_degrees(final_g_.front(), f.g, s_.up());
    fr.predicted_data = f.predicted_data;
    fr.data = s_.frame_data(f);
    const Vertices q = param_->decode(f.code);
    if (!final_codes_.empty())
      fr.energy_to_previous = s_.step_energy(param_->decode(final_codes_.back()), q, nullptr, nullptr);
    fr.seconds = f.seconds;
    RegistrationResult& r = fr.registration;
    r.code = f.code;
    r.path = {Eigen::VectorXd::Zero(model_.code_size()), f.code};
    r.vertices = {model_.template_mesh().V, q};
    r.faces = model_.faces();
    r.scan_to_model = f.g;
    r.view = f.view;
    r.single_view = f.single_view;
    r.alignment = f.alignment;
    r.stages = f.stages;
    r.starts = f.starts;
    r.start_label = f.start_label;
    r.retry = f.retry;
    r.schedule_name = s_.schedule().name;
    r.energy = context_.metric->path_energy(r.vertices, nullptr, &r.terms);
    r.device = context_.device;
    r.seconds = f.seconds;
    if (f.scan) {
      r.scan = Mesh{f.g.apply(f.scan->V), f.scan->F};
      fr.scan = *f.scan;
      // How much of the frame's scan its body leaves unexplained (register_scan's check).
      check_unexplained(options_.registration, r);
      if (options_.refine) r.refinement = s_.refinement(r.scan, f.code);
    }
    return fr;
  }

  const LatentModel& model_;
  const SequenceOptions& options_;
  const LatentContext& context_;
  const SequenceFrameDone& done_;
  Solver s_;
  std::shared_ptr<const AffineParametrization> param_;
  SequenceResult result_;
  std::vector<Eigen::VectorXd> final_codes_;
  std::vector<SimilarityTransform> final_g_;
  bool shape_frozen_ = false;
  std::vector<double> data_history_;             // the data terms of registered frames (the search test)
  std::optional<Eigen::Vector3d> prev_centroid_;  // the previous frame's scan centroid (its own frame)
  std::deque<Frame> window_;                     // frames not final yet, in order
};

}  // namespace

SequenceResult register_sequence(const LatentModel& model, int count, const SequenceReader& read,
                                 const SequenceOptions& options, const LatentContext* context,
                                 const SequencePrefix& prefix, const SequenceFrameDone& done) {
  const auto t0 = Clock::now();
  check_sequence_inputs(model, count, options, prefix);
  LatentContext own;
  if (!context) {
    own = make_latent_context(model, options.registration.h2_compute);
    context = &own;
  }
  SequenceResult result = SequenceRun(model, options, *context, prefix, done, count).run(count, read);
  result.seconds = since(t0);
  return result;
}

double sequence_temporal_weight(const SequenceOptions& options) {
  return options.temporal_weight * (options.fps / 15.0) * (options.fps / 15.0);
}

double mean_second_difference(const Eigen::MatrixXd& codes) {
  if (codes.rows() < 3) return 0.0;
  double sum = 0;
  for (Eigen::Index k = 1; k + 1 < codes.rows(); ++k)
    sum += (codes.row(k + 1) - 2.0 * codes.row(k) + codes.row(k - 1)).norm();
  return sum / static_cast<double>(codes.rows() - 2);
}

double heading_difference_degrees(const SimilarityTransform& a, const SimilarityTransform& b,
                                  const Eigen::Vector3d& up_in) {
  const Eigen::Vector3d up = up_in.normalized();
  // A direction normal to `up`, turned by b·aᵀ and projected back on the plane normal to up.
  Eigen::Vector3d x = up.unitOrthogonal();
  const Eigen::Vector3d y = up.cross(x);
  const Eigen::Vector3d t = b.rotation * a.rotation.transpose() * x;
  return std::atan2(t.dot(y), t.dot(x)) * 180.0 / M_PI;
}

nlohmann::json sequence_frame_json(const SequenceFrameResult& f) {
  return {{"index", f.index},
                              {"name", f.name},
                              {"status", f.status},
                              {"reason", f.reason},
                              {"searched", f.searched},
                              {"search_kept", f.search_kept},
                              {"search_note", f.search_note},
                              {"start_sigma", f.start_sigma},
                              {"heading_degrees", f.heading_degrees},
                              {"data", f.data},
                              {"predicted_data", f.predicted_data},
                              {"energy_to_previous", f.energy_to_previous},
                              {"seconds", f.seconds}};
}

nlohmann::json bridged_frame_report_json(const LatentModel& model, const SequenceFrameResult& f) {
  const auto& g = f.registration.scan_to_model;
  nlohmann::json R = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
  const Eigen::VectorXd& c = f.registration.code;
  return {
      {"model_fingerprint", model.fingerprint()},
      {"units", "metres"},
      {"code", std::vector<double>(c.data(), c.data() + c.size())},
      {"pose_dims", model.pose_dims()},
      {"shape_dims", model.shape_dims()},
      {"alignment",
       {{"scan_to_model_rotation", R}, {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
        {"scale", g.scale}}},
      {"status", "bridged"},
      {"reason", f.reason}};
}

SimilarityTransform alignment_from_report(const std::string& text, const std::string& what) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);  // a result.json file's text
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": no readable alignment (" + e.what() + ")");
  }
  return alignment_from_report(doc, what);
}

SimilarityTransform alignment_from_report(const nlohmann::json& doc, const std::string& what) {
  SimilarityTransform g;
  try {
    const auto& a = doc.at("alignment");
    if (a.is_null()) return g;
    const auto& R = a.at("scan_to_model_rotation");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) g.rotation(i, j) = R.at(i).at(j).get<double>();
    for (int i = 0; i < 3; ++i) g.translation[i] = a.at("translation").at(i).get<double>();
    g.scale = a.at("scale").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": no readable alignment (" + e.what() + ")");
  }
  if (!g.rotation.allFinite() || !g.translation.allFinite() || !(g.scale > 0))
    throw InputError(what + ": the alignment is not finite");
  return g;
}

nlohmann::json sequence_summary_json(const std::vector<nlohmann::json>& frame_rows, const Eigen::MatrixXd& codes,
                                     const SequenceOptions& options) {
  nlohmann::json frames = nlohmann::json::array();
  int registered = 0, bridged = 0, searched = 0;
  for (const auto& r : frame_rows) {
    frames.push_back(r);
    registered += frames.back().value("status", "") == "registered";
    bridged += frames.back().value("status", "") == "bridged";
    searched += frames.back().value("searched", false);
  }
  return {{"frames", frames},
                              {"registered", registered},
                              {"bridged", bridged},
                              {"searched", searched},
                              {"fps", options.fps},
                              {"temporal_weight", options.temporal_weight},
                              {"mu", sequence_temporal_weight(options)},
                              {"window", options.window},
                              {"free_shape", options.free_shape},
                              {"mean_second_difference", mean_second_difference(codes)}};
}

std::string sequence_summary_csv(const std::vector<nlohmann::json>& frame_rows) {
  std::ostringstream csv;
  csv << "index,name,status,data,energy_to_previous,seconds,searched,reason\n";
  auto field = [](const std::string& s) {  // RFC 4180
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
    return q + "\"";
  };
  char buf[128];
  for (const nlohmann::json& f : frame_rows) {
    std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.3f,%d", f.value("data", 0.0), f.value("energy_to_previous", 0.0),
                  f.value("seconds", 0.0), f.value("searched", false) ? 1 : 0);
    csv << f.value("index", 0) << "," << field(f.value("name", "")) << "," << f.value("status", "") << "," << buf
        << "," << field(f.value("reason", "")) << "\n";
  }
  return csv.str();
}

}  // namespace baresa
