#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/h2/h2_json.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/metric_choice.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <baresa/model/training.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

namespace baresa {

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The sequences of a set whose indices are listed, in that order.
class SequenceSubset final : public SequenceSet {
 public:
  SequenceSubset(const SequenceSet& all, std::vector<int> indices) : all_(all), idx_(std::move(indices)) {}
  int num_sequences() const override { return static_cast<int>(idx_.size()); }
  std::string name(int s) const override { return all_.name(idx_.at(s)); }
  int num_frames(int s) const override { return all_.num_frames(idx_.at(s)); }
  std::vector<Vertices> frames(int s, const std::vector<int>& which) const override {
    return all_.frames(idx_.at(s), which);
  }
  std::string description() const override { return all_.description() + " (subset)"; }

 private:
  const SequenceSet& all_;
  std::vector<int> idx_;
};

double mean_vertex_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }

struct Window {
  std::vector<Vertices> frames;  // W + 1
};

}  // namespace

std::string sequence_motion(const std::string& name) {
  const auto u = name.find('_');
  return u == std::string::npos ? name : name.substr(u + 1);
}

H2Terms metric_term_scales(const Mesh& tmpl, const Eigen::MatrixXd& samples) {
  const Eigen::Index nV = tmpl.V.rows();
  if (samples.rows() != 3 * nV || samples.cols() == 0)
    throw InputError("metric term scales: samples must be (3V) x K with K >= 1");
  const H2Metric unit(tmpl.F, nV, H2Parameters{1, 1, 1, 1, 1, 1}, {Backend::Reference, Precision::Float64, ""});
  const Eigen::Index K = samples.cols(), n = std::min<Eigen::Index>(K, 64);
  H2Terms s;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index c = n == 1 ? 0 : i * (K - 1) / (n - 1);
    const Vertices v = unflatten(samples.col(c));
    const H2Terms t = unit.terms(tmpl.V, v, v);
    s.a0 += t.a0 / n, s.a1 += t.a1 / n, s.b1 += t.b1 / n, s.c1 += t.c1 / n, s.d1 += t.d1 / n, s.a2 += t.a2 / n;
  }
  return s;
}

std::vector<MetricCandidate> metric_candidates(const H2Terms& s) {
  for (double v : {s.a0, s.a1, s.b1, s.c1, s.d1, s.a2})
    if (!(v > 0) || !std::isfinite(v)) throw InputError("metric candidates: every term scale must be positive");
  // a_t = γ_t s_a0 / s_t: term t carries γ_t times a0's share of a typical velocity's energy.
  auto weights = [&](double strain, double bend_rotate, double laplacian) {
    H2Parameters p;
    p.a0 = 1.0;
    p.a1 = 0.5 * strain * s.a0 / s.a1;
    p.b1 = 0.5 * strain * s.a0 / s.b1;
    p.c1 = bend_rotate * s.a0 / s.c1;
    p.d1 = bend_rotate * s.a0 / s.d1;
    p.a2 = laplacian * s.a0 / s.a2;
    return p;
  };
  std::vector<MetricCandidate> c;
  c.push_back({"paper weights (1, 1000, 100, 1, 1, 1)", H2Parameters{}});
  for (double strain : {0.1, 0.3, 1.0, 3.0, 10.0}) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "strain %g x a0", strain);
    c.push_back({buf, weights(strain, 0.0, 0.0)});
  }
  c.push_back({"strain 1 x a0, bending and rotation 0.1 x a0 each", weights(1.0, 0.1, 0.0)});
  c.push_back({"strain 1 x a0, Laplacian 0.01 x a0", weights(1.0, 0.0, 0.01)});
  return c;
}

nlohmann::json MetricChoice::json() const {
  nlohmann::json j;
  if (!skipped.empty()) {
    j["skipped"] = skipped;
    return j;
  }
  j["criterion"] =
      "mean vertex error of the latent geodesic between the least-squares codes of the ends of validation windows "
      "(training motions left out of the fit), against the true frames between them";
  j["chosen"] = {{"label", chosen.label}, {"params", h2_parameters_json(chosen.params)}};
  j["line_error"] = line_error;
  j["term_scales"] = h2_terms_json(term_scales);
  j["fit_motions"] = fit_motions;
  j["validation_motions"] = validation_motions;
  j["windows"] = windows;
  j["window_frames"] = options.window + 1;
  j["stride"] = options.stride;
  j["selection_samples"] = options.selection_samples;
  j["iterations"] = options.iterations;
  nlohmann::json sc = nlohmann::json::array();
  for (const auto& s : scores)
    sc.push_back({{"label", s.candidate.label}, {"params", h2_parameters_json(s.candidate.params)},
                  {"geodesic_error", s.geodesic_error}, {"wins", s.wins}, {"seconds", s.seconds}});
  j["candidates"] = sc;
  j["seconds"] = seconds;
  return j;
}

namespace {

void say(const MetricChoiceOptions& o, const std::string& s) {
  if (o.progress) progress("train: metric: " + s);
}

// Motions, sorted by name; every fourth from the second is left out of the fit. Fills the
// choice's motion lists, `fit` and `validation` (sequence indices); returns the number of motions.
std::size_t split_motions(const SequenceSet& seqs, MetricChoice& choice, std::vector<int>& fit,
                          std::vector<int>& validation) {
  std::map<std::string, std::vector<int>> by_motion;
  for (int s = 0; s < seqs.num_sequences(); ++s) by_motion[sequence_motion(seqs.name(s))].push_back(s);
  int m = 0;
  for (const auto& [motion, list] : by_motion) {
    const bool held = by_motion.size() >= 3 && m % 4 == 1;
    (held ? choice.validation_motions : choice.fit_motions).push_back(motion);
    for (int s : list) (held ? validation : fit).push_back(s);
    ++m;
  }
  return by_motion.size();
}

// Selection bases under the mass-weighted L2 metric (a0 only): the pose basis P of the fit
// sequences' frame differences and the shape basis H of the identities; sets the term scales.
void selection_bases(const Mesh& tmpl, const SequenceSet& fit_set, const std::vector<Vertices>& identities,
                     int pose_dims, int shape_dims, std::uint64_t seed, const MetricChoiceOptions& o,
                     MetricChoice& choice, Eigen::MatrixXd& P, Eigen::MatrixXd& H) {
  const Eigen::Index nV = tmpl.V.rows();
  const H2Metric l2(tmpl.F, nV, H2Parameters{1, 0, 0, 0, 0, 0}, {Backend::Reference, Precision::Float64, ""});
  Eigen::MatrixXd S = frame_difference_samples(fit_set, nV, o.selection_samples, seed, false);
  choice.term_scales = metric_term_scales(tmpl, S);
  TangentPcaOptions po;
  po.max_dims = pose_dims;
  po.progress = false;
  po.label = "train: metric: selection pose basis";
  P = tangent_pca(l2, tmpl.V, std::move(S), po).basis;
  H = Eigen::MatrixXd(3 * nV, 0);
  if (shape_dims > 0 && !identities.empty()) {
    Eigen::MatrixXd U(3 * nV, static_cast<Eigen::Index>(identities.size()));
    for (std::size_t i = 0; i < identities.size(); ++i) {
      const Vertices d = identities[i] - tmpl.V;
      U.col(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::VectorXd>(d.data(), 3 * nV);
    }
    TangentPcaOptions so = po;
    so.max_dims = shape_dims;
    so.orthogonal_to = &P;
    so.label = "train: metric: selection shape basis";
    H = tangent_pca(l2, tmpl.V, std::move(U), so).basis;
  }
}

// Validation windows, spread over the usable sequences.
std::vector<Window> validation_windows(const SequenceSet& seqs, const std::vector<int>& usable,
                                       const MetricChoiceOptions& o, Eigen::Index nV) {
  const int span = o.window * o.stride;
  std::vector<Window> windows;
  const int count = std::min<int>(o.max_windows, static_cast<int>(usable.size()) * o.windows_per_sequence);
  for (int w = 0; w < count; ++w) {
    const int seq = usable[static_cast<std::size_t>(w) * usable.size() / count];
    const int slot = w % o.windows_per_sequence;
    const int free_frames = seqs.num_frames(seq) - span;
    const int start = static_cast<int>((slot + 0.5) * free_frames / o.windows_per_sequence);
    std::vector<int> which;
    for (int k = 0; k <= o.window; ++k) which.push_back(start + k * o.stride);
    Window win{seqs.frames(seq, which)};
    for (const Vertices& f : win.frames)
      if (f.rows() != nV || !f.allFinite())
        throw InputError(seqs.description() + ": sequence " + seqs.name(seq) + " has a frame of the wrong size or non-finite");
    windows.push_back(std::move(win));
  }
  return windows;
}

// The straight line between the least-squares end codes of each window (the same for every
// candidate: same span): fills `ends`, the line's error per window, and adds their mean to
// line_error.
void line_errors(const LatentModel& base, const std::vector<Window>& windows, const MetricChoiceOptions& o,
                 std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& ends,
                 std::vector<double>& line_per_window, double& line_error) {
  for (const Window& win : windows) {
    const Eigen::VectorXd a = base.encode(win.frames.front()), b = base.encode(win.frames.back());
    ends.emplace_back(a, b);
    double e = 0;
    for (int k = 1; k < o.window; ++k) {
      const double t = double(k) / o.window;
      e += mean_vertex_error(base.decode((1 - t) * a + t * b), win.frames[k]);
    }
    line_per_window.push_back(e / (o.window - 1));
    line_error += line_per_window.back() / windows.size();
  }
}

// One candidate's score: the mean vertex error of its latent geodesics between the windows' end
// codes, and in how many windows it is below the straight line.
MetricScore score_candidate(const Mesh& tmpl, const Eigen::MatrixXd& P, const Eigen::MatrixXd& H,
                            const MetricCandidate& c, const std::vector<Window>& windows,
                            const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& ends,
                            const std::vector<double>& line_per_window, const MetricChoiceOptions& o) {
  const auto tc = Clock::now();
  const LatentModel model(tmpl, P, H, c.params);
  const LatentContext context = make_latent_context(model, o.h2_compute);
  MetricScore score{c, 0.0, 0, 0.0};
  for (std::size_t w = 0; w < windows.size(); ++w) {
    InterpolationOptions io;
    io.points = o.window + 1;
    io.iterations = o.iterations;
    io.progress = false;
    io.h2_compute = o.h2_compute;
    const InterpolationResult r = interpolate(model, {ends[w].first, std::nullopt, {}}, {ends[w].second, std::nullopt, {}},
                                              io, &context);
    double e = 0;
    for (int k = 1; k < o.window; ++k) e += mean_vertex_error(r.frames[k], windows[w].frames[k]);
    e /= (o.window - 1);
    score.geodesic_error += e / windows.size();
    score.wins += e < line_per_window[w];
  }
  score.seconds = since(tc);
  return score;
}

}  // namespace

MetricChoice choose_metric(const Mesh& tmpl, const SequenceSet& seqs, const std::vector<Vertices>& identities,
                           int pose_dims, int shape_dims, std::uint64_t seed, const MetricChoiceOptions& o) {
  const auto t0 = Clock::now();
  MetricChoice choice;
  choice.options = o;
  if (o.window < 2 || o.stride < 1 || o.max_windows < 1 || o.windows_per_sequence < 1 || o.selection_samples < 2)
    throw InputError("metric choice: window >= 2, stride >= 1, max_windows >= 1, windows_per_sequence >= 1 and "
                     "selection_samples >= 2 are required");
  const Eigen::Index nV = tmpl.V.rows();

  const int span = o.window * o.stride;
  std::vector<int> fit, validation;
  const std::size_t motions = split_motions(seqs, choice, fit, validation);
  std::vector<int> usable;
  for (int s : validation)
    if (seqs.num_frames(s) > span) usable.push_back(s);
  if (motions < 3) {
    choice.skipped = "fewer than 3 motions (" + std::to_string(motions) + "): none can be left out to validate";
  } else if (usable.empty()) {
    choice.skipped = "no validation sequence is longer than a window (" + std::to_string(span + 1) + " frames)";
  } else if (pose_dims < 1) {
    choice.skipped = "no pose basis is trained";
  }
  if (!choice.skipped.empty()) {
    say(o, "skipped: " + choice.skipped);
    return choice;
  }

  Eigen::MatrixXd P, H;
  selection_bases(tmpl, SequenceSubset(seqs, fit), identities, pose_dims, shape_dims, seed, o, choice, P, H);
  const std::vector<Window> windows = validation_windows(seqs, usable, o, nV);
  choice.windows = static_cast<int>(windows.size());
  const std::vector<MetricCandidate> candidates = o.candidates.empty() ? metric_candidates(choice.term_scales) : o.candidates;
  {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%zu candidates on %d windows of %d frames (stride %d) from %zu validation motions",
                  candidates.size(), choice.windows, o.window + 1, o.stride, choice.validation_motions.size());
    say(o, buf);
  }

  const LatentModel base(tmpl, P, H, H2Parameters{});
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> ends;
  std::vector<double> line_per_window;
  line_errors(base, windows, o, ends, line_per_window, choice.line_error);

  double best = std::numeric_limits<double>::infinity();
  for (const MetricCandidate& c : candidates) {
    const MetricScore score = score_candidate(tmpl, P, H, c, windows, ends, line_per_window, o);
    char buf[240];
    std::snprintf(buf, sizeof buf, "%s: geodesic %.2f mm (line %.2f mm), below the line in %d of %d windows, %.1f s",
                  c.label.c_str(), 1e3 * score.geodesic_error, 1e3 * choice.line_error, score.wins, choice.windows,
                  score.seconds);
    say(o, buf);
    if (score.geodesic_error < best) {
      best = score.geodesic_error;
      choice.chosen = c;
    }
    choice.scores.push_back(score);
  }
  say(o, "chose " + choice.chosen.label);
  choice.seconds = since(t0);
  return choice;
}

}  // namespace baresa
