#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/model/code_prior.hpp>
#include <baresa/model/registration_search.hpp>
#include <baresa/scan/scan_view.hpp>
#include <baresa/varifold/varifold.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace baresa {

std::vector<PoseBankEntry> pose_bank(const LatentModel& model, int size) {
  std::vector<PoseBankEntry> bank = {{"template", Eigen::VectorXd::Zero(model.code_size())}};
  const Eigen::Index rows = model.start_codes.rows();
  if (size <= 1 || rows == 0) return bank;
  const Eigen::VectorXd zero_shape = Eigen::VectorXd::Zero(model.shape_dims());
  std::vector<Eigen::VectorXd> pose(static_cast<std::size_t>(rows));
  for (Eigen::Index i = 0; i < rows; ++i)
    pose[static_cast<std::size_t>(i)] = model.with_shape(model.start_codes.row(i).transpose(), zero_shape);
  // Farthest-point sampling: d[i] = distance of code i to the nearest code picked so far.
  std::vector<double> d(pose.size());
  for (std::size_t i = 0; i < pose.size(); ++i) d[i] = pose[i].norm();
  while (static_cast<int>(bank.size()) < size) {
    const std::size_t far = static_cast<std::size_t>(std::max_element(d.begin(), d.end()) - d.begin());
    if (!(d[far] > 0)) break;  // every code is already in the bank
    bank.push_back({"training code " + std::to_string(far), pose[far]});
    for (std::size_t i = 0; i < pose.size(); ++i) d[i] = std::min(d[i], (pose[i] - pose[far]).norm());
  }
  return bank;
}

double heading_about(const Eigen::Matrix3d& R, const Eigen::Vector3d& up) {
  const Eigen::Vector3d h = up.unitOrthogonal(), hr = R * h;
  return std::atan2(up.dot(h.cross(hr)), h.dot(hr)) * 180.0 / M_PI;
}

// Clusters of side σ/4: D within about 0.15/κ² ≈ 1 % (varifold_kernel.cpp), a quarter of the
// default's pairs; the candidates' distances differ by far more.
VarifoldOptions search_kernel_options(const BasinSearchOptions& o) {
  VarifoldOptions vo;
  vo.sigma = o.sigma;
  vo.kernel = OrientationKernel::Varifold;
  vo.sum_method = SumMethod::Clustered;
  vo.cluster_ratio = 4.0;
  vo.compute = o.compute;
  return vo;
}

namespace {

// g x = R(q/|q|) (x − c_S) + c_T + t for p = (q, t): the motion rigid_motion_objective applies.
SimilarityTransform motion_of(const Eigen::VectorXd& p, const Eigen::Vector3d& cS, const Eigen::Vector3d& cT) {
  SimilarityTransform g;
  g.rotation = Eigen::Quaterniond(p[0], p[1], p[2], p[3]).normalized().toRotationMatrix();
  g.translation = cT + p.segment<3>(4) - g.rotation * cS;
  return g;
}

// One body of the bank at one grid heading, and its coarse distance to the scan.
struct HeadingPair {
  int body;
  int heading;  // index on the grid
  double phi;
  double coarse;
};

// What every step of the search reads: the kernel and the framed scan's prepared target and
// centroid, the bank's bodies and their centroids.
struct SearchSetting {
  const LatentModel& model;
  const CodePrior* prior;  // the pose fit's regulariser (nullptr: none)
  const BasinSearchOptions& options;
  const VarifoldKernel& kernel;
  const VarifoldKernel::Target& target;
  Eigen::Vector3d cT;
  Eigen::Vector3d up;
  std::vector<Mesh> bodies;
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> edges;  // the bodies' mean edge lengths (single view: the seen faces' pixel)

  // The motion's parameters at heading φ (centroids matched), or, for a scan that must not be
  // moved, the identity (t = c_S − c_T undoes the centroid matching).
  Eigen::VectorXd params(double phi, const Eigen::Vector3d& cS) const {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(7);
    p[0] = std::cos(phi / 2);
    p.segment<3>(1) = std::sin(phi / 2) * up;
    if (!options.move) p.segment<3>(4) = cS - cT;
    return p;
  }
  // Body b as compared with the scan at heading φ: the whole body, or for a single-view scan
  // the faces its camera sees with the body turned by φ (the camera's direction turned back
  // into the body's frame), with those faces' vertex centroid.
  std::pair<Mesh, Eigen::Vector3d> compared(int b, double phi) const {
    const Mesh& body = bodies[static_cast<std::size_t>(b)];
    if (!(options.toward.norm() > 0)) return {body, centres[static_cast<std::size_t>(b)]};
    const Eigen::Matrix3d R = Eigen::AngleAxisd(phi, up).toRotationMatrix();
    Mesh seen{body.V, faces_seen_by_view(body, R.transpose() * options.toward, edges[static_cast<std::size_t>(b)])};
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    std::vector<bool> used(static_cast<std::size_t>(body.V.rows()), false);
    int count = 0;
    for (Eigen::Index f = 0; f < seen.F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (!used[static_cast<std::size_t>(seen.F(f, k))]) {
          used[static_cast<std::size_t>(seen.F(f, k))] = true;
          c += body.V.row(seen.F(f, k)).transpose();
          ++count;
        }
    return {std::move(seen), c / std::max(1, count)};
  }
};

// Every body of the bank at every grid heading, its coarse distance (decoded bodies and
// centroids kept in `s`), sorted by that distance.
std::vector<HeadingPair> coarse_pairs(const LatentModel& model, const std::vector<PoseBankEntry>& bank, int headings,
                                      SearchSetting& s, BasinSearchResult& res) {
  std::vector<HeadingPair> pairs;
  for (std::size_t b = 0; b < bank.size(); ++b) {
    s.bodies.push_back(model.decode_mesh(bank[b].code));
    s.centres.push_back(s.bodies.back().V.colwise().mean().transpose());
    s.edges.push_back(mean_edge_length(s.bodies.back()));
    s.kernel.reset_source_clusters();  // the clusters of this body then turn with its faces
    for (int h = 0; h < headings; ++h) {
      const double phi = 2 * M_PI * h / headings;
      const bool single_view = s.options.toward.norm() > 0;
      if (single_view) s.kernel.reset_source_clusters();  // other faces at each heading
      const auto [S, cS] = s.compared(static_cast<int>(b), phi);
      pairs.push_back({static_cast<int>(b), h, phi,
                       rigid_motion_objective(s.kernel, s.target, S, cS, s.cT, s.params(phi, cS), nullptr)});
      ++res.evaluations;
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const HeadingPair& a, const HeadingPair& b) { return a.coarse < b.coarse; });
  return pairs;
}

// Two pairs of one body within 45° of each other are one.
bool same_pair(const HeadingPair& a, const HeadingPair& b) {
  return a.body == b.body && std::abs(std::remainder(a.phi - b.phi, 2 * M_PI)) < M_PI / 4 + 1e-9;
}

// The best `fits` distinct pairs: another body, or the same body more than 45° away from every
// kept heading.
std::vector<HeadingPair> distinct_pairs(const std::vector<HeadingPair>& pairs, int fits) {
  std::vector<HeadingPair> kept;
  for (const HeadingPair& p : pairs) {
    if (static_cast<int>(kept.size()) >= std::max(1, fits)) break;
    if (std::none_of(kept.begin(), kept.end(), [&](const HeadingPair& k) { return same_pair(k, p); })) kept.push_back(p);
  }
  return kept;
}

// The joint fit of a pair's pose code α (shape part zero) and motion p from (code, p), in/out:
// min D(g_p(q̄ + K α), T)/<T,T> + w C(α) with the faces of S (a single view's stay those seen
// at the start) and its centroid cS held fixed. Returns the fitted D/<T,T>.
double fit_pose(const Mesh& S, const Eigen::Vector3d& cS, Eigen::VectorXd& code, Eigen::VectorXd& p,
                const SearchSetting& s, BasinSearchResult& res) {
  const BasinSearchOptions& o = s.options;
  const LatentModel& model = s.model;
  const int n = model.pose_dims();
  const Eigen::Index nv = S.V.rows();
  const double w = s.prior ? o.pose_fit_prior : 0.0;
  Eigen::VectorXd x(n + 7);
  x << code.head(n), p;
  LbfgsOptions lo;
  lo.max_iterations = o.pose_fit_iterations;
  lo.relative_gradient_tolerance = 1e-6;
  lo.initial_step_length = 1e-2;
  s.kernel.reset_source_clusters();
  const LbfgsReport r = minimize_lbfgs(
      [&](const Eigen::VectorXd& y, Eigen::VectorXd& g) {
        Eigen::VectorXd a = code;
        a.head(n) = y.head(n);
        const Mesh body{model.decode(a), S.F};
        Eigen::VectorXd gp;
        Vertices gv;
        const double data = rigid_motion_objective(s.kernel, s.target, body, cS, s.cT, y.tail(7), &gp, &gv);
        // Rotations as in the heading fit (a free rotation here turned two good low-resolution
        // scans around: docs/registration.md).
        gp.segment<3>(1) = o.rotate ? Eigen::Vector3d(s.up * s.up.dot(gp.segment<3>(1))) : Eigen::Vector3d::Zero();
        g.resize(y.size());
        g.head(n) = model.pose_basis().transpose() * Eigen::Map<const Eigen::VectorXd>(gv.data(), 3 * nv);
        g.tail(7) = gp;
        double f = data;
        if (w > 0) {
          Eigen::VectorXd gc;
          f += w * s.prior->value(a, &gc);
          g.head(n) += w * gc.head(n);
        }
        return f;
      },
      x, lo);
  res.evaluations += r.evaluations;
  code.head(n) = x.head(n);
  p = x.tail(7);
  // D at the end point (the last evaluation may have been a line-search trial elsewhere).
  const Mesh body{model.decode(code), S.F};
  return rigid_motion_objective(s.kernel, s.target, body, cS, s.cT, p, nullptr);
}

// A kept pair's rigid motion fitted (L-BFGS over rotations about the vertical and
// translations; none when the scan must not move), as a candidate of the search.
BasinCandidate fit_pair(const HeadingPair& k, const std::vector<PoseBankEntry>& bank, const SimilarityTransform& frame,
                        const SearchSetting& s, BasinSearchResult& res) {
  const BasinSearchOptions& o = s.options;
  LbfgsOptions lo;
  lo.max_iterations = o.fit_iterations;
  lo.relative_gradient_tolerance = 1e-6;
  lo.initial_step_length = 1e-2;
  const std::pair<Mesh, Eigen::Vector3d> compared = s.compared(k.body, k.phi);
  const Mesh& S = compared.first;
  const Eigen::Vector3d& cS = compared.second;
  const Eigen::Vector3d& cT = s.cT;
  const Eigen::Vector3d& up = s.up;
  Eigen::VectorXd p = s.params(k.phi, cS);
  double fitted = k.coarse;
  if (o.move && o.fit_iterations > 0) {
    s.kernel.reset_source_clusters();  // one assignment for the whole fit: a smooth objective
    const LbfgsReport r = minimize_lbfgs(
        [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
          const double d = rigid_motion_objective(s.kernel, s.target, S, cS, cT, x, &g);
          // Rotations about the vertical only (the quaternion's vector part stays along it);
          // without a heading search no rotation at all.
          g.segment<3>(1) = o.rotate ? Eigen::Vector3d(up * up.dot(g.segment<3>(1))) : Eigen::Vector3d::Zero();
          return d;
        },
        p, lo);
    fitted = r.value;
    res.evaluations += r.evaluations;
  }
  const double rigid_fitted = fitted;
  Eigen::VectorXd code = bank[static_cast<std::size_t>(k.body)].code;
  if (o.move && o.pose_fit_iterations > 0) {
    Eigen::VectorXd posed = code, moved = p;
    fitted = fit_pose(S, cS, posed, moved, s, res);
    if (o.pose_fit_start) code = posed, p = moved;
  }
  BasinCandidate c;
  c.label = bank[static_cast<std::size_t>(k.body)].label;
  c.code = code;
  c.rigid_fitted = rigid_fitted;
  // g maps the body onto the framed scan; the scan goes onto the body by g⁻¹ ∘ frame.
  c.scan_to_model = motion_of(p, cS, cT).inverse().after(frame);
  c.heading_degrees = heading_about(motion_of(p, cS, cT).rotation, up);
  c.coarse = k.coarse;
  c.fitted = fitted;
  return c;
}

// The candidates by fitted distance; two grid headings of one body may fit to the same
// heading: the better one is kept.
std::vector<BasinCandidate> distinct_candidates(std::vector<BasinCandidate> candidates) {
  std::sort(candidates.begin(), candidates.end(),
            [](const BasinCandidate& a, const BasinCandidate& b) { return a.fitted < b.fitted; });
  std::vector<BasinCandidate> distinct;
  for (const BasinCandidate& c : candidates) {
    bool duplicate = false;
    for (const BasinCandidate& d : distinct)
      duplicate = duplicate || (d.label == c.label && std::abs(std::remainder(c.heading_degrees - d.heading_degrees,
                                                                              360.0)) < 20.0);
    if (!duplicate) distinct.push_back(c);
  }
  return distinct;
}

void report_search(const BasinSearchResult& res, int headings, double sigma) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "search: %d bodies x %d headings at sigma %.3g m, %zu fitted, best %s at %.0f deg "
                                 "(D/<T,T> %.4g), %.1f s",
                res.bank_size, headings, sigma, res.candidates.size(),
                res.candidates.empty() ? "-" : res.candidates.front().label.c_str(),
                res.candidates.empty() ? 0.0 : res.candidates.front().heading_degrees,
                res.candidates.empty() ? 0.0 : res.candidates.front().fitted, res.seconds);
  progress(buf);
}

}  // namespace

BasinSearchResult search_basin(const LatentModel& model, const Mesh& scan, const SimilarityTransform& frame,
                               const BasinSearchOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(o.sigma > 0)) throw InputError("basin search: sigma must be positive");
  BasinSearchResult res;
  res.sigma = o.sigma;
  const std::vector<PoseBankEntry> bank = pose_bank(model, o.bank);
  res.bank_size = static_cast<int>(bank.size());
  const int headings = o.move && o.rotate ? std::max(1, o.headings) : 1;
  res.headings = headings;
  res.pose_fit_iterations = o.move ? o.pose_fit_iterations : 0;
  const Eigen::Vector3d up = o.up.normalized();

  const VarifoldKernel kernel(search_kernel_options(o));
  const Mesh framed{frame.apply(scan.V), scan.F};
  const auto T = kernel.prepare_target(framed);
  const Eigen::Vector3d cT = framed.V.colwise().mean().transpose();
  const std::optional<CodePrior> prior = code_prior(model);
  SearchSetting setting{model, prior ? &*prior : nullptr, o, kernel, *T, cT, up, {}, {}, {}};
  const std::vector<HeadingPair> pairs = coarse_pairs(model, bank, headings, setting, res);
  std::vector<HeadingPair> kept = distinct_pairs(pairs, o.fits);
  if (o.pose_fit_iterations > 0) {
    // With the pose fit, the best body at every grid heading as well: a body in another pose
    // at the right heading can rank below every standing body facing the wrong way.
    for (int h = 0; h < headings; ++h) {
      const auto at = std::find_if(pairs.begin(), pairs.end(), [&](const HeadingPair& q) { return q.heading == h; });
      if (at != pairs.end() && std::none_of(kept.begin(), kept.end(), [&](const HeadingPair& q) { return same_pair(q, *at); }))
        kept.push_back(*at);
    }
  }
  for (const HeadingPair& k : kept) res.candidates.push_back(fit_pair(k, bank, frame, setting, res));
  res.candidates = distinct_candidates(std::move(res.candidates));
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.progress) report_search(res, headings, o.sigma);
  return res;
}

}  // namespace baresa
