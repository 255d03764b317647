#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/model/registration_search.hpp>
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

namespace {

// g x = R(q/|q|) (x − c_S) + c_T + t for p = (q, t): the motion rigid_motion_objective applies.
SimilarityTransform motion_of(const Eigen::VectorXd& p, const Eigen::Vector3d& cS, const Eigen::Vector3d& cT) {
  SimilarityTransform g;
  g.rotation = Eigen::Quaterniond(p[0], p[1], p[2], p[3]).normalized().toRotationMatrix();
  g.translation = cT + p.segment<3>(4) - g.rotation * cS;
  return g;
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
  const Eigen::Vector3d up = o.up.normalized();

  VarifoldOptions vo;
  vo.sigma = o.sigma;
  vo.kernel = OrientationKernel::Varifold;
  vo.sum_method = SumMethod::Clustered;
  // Clusters of side σ/4: D within about 0.15/κ² ≈ 1 % (varifold_kernel.cpp), a quarter of the
  // default's pairs; the candidates' distances differ by far more.
  vo.cluster_ratio = 4.0;
  vo.compute = o.compute;
  const VarifoldKernel kernel(vo);
  const Mesh framed{frame.apply(scan.V), scan.F};
  const auto T = kernel.prepare_target(framed);
  const Eigen::Vector3d cT = framed.V.colwise().mean().transpose();

  struct Pair {
    int body;
    double phi;
    double coarse;
  };
  std::vector<Mesh> bodies;
  std::vector<Eigen::Vector3d> centres;
  std::vector<Pair> pairs;
  // The motion's parameters at heading φ (centroids matched), or, for a scan that must not be
  // moved, the identity (t = c_S − c_T undoes the centroid matching).
  auto params = [&](double phi, const Eigen::Vector3d& cS) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(7);
    p[0] = std::cos(phi / 2);
    p.segment<3>(1) = std::sin(phi / 2) * up;
    if (!o.move) p.segment<3>(4) = cS - cT;
    return p;
  };
  for (std::size_t b = 0; b < bank.size(); ++b) {
    bodies.push_back(model.decode_mesh(bank[b].code));
    centres.push_back(bodies.back().V.colwise().mean().transpose());
    kernel.reset_source_clusters();  // the clusters of this body then turn with its faces
    for (int h = 0; h < headings; ++h) {
      const double phi = 2 * M_PI * h / headings;
      pairs.push_back({static_cast<int>(b), phi,
                       rigid_motion_objective(kernel, *T, bodies[b], centres[b], cT, params(phi, centres[b]), nullptr)});
      ++res.evaluations;
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.coarse < b.coarse; });
  // Distinct pairs: another body, or the same body more than 45° away from every kept heading.
  std::vector<Pair> kept;
  for (const Pair& p : pairs) {
    if (static_cast<int>(kept.size()) >= std::max(1, o.fits)) break;
    bool duplicate = false;
    for (const Pair& k : kept) {
      const double dphi = std::abs(std::remainder(p.phi - k.phi, 2 * M_PI));
      duplicate = duplicate || (k.body == p.body && dphi < M_PI / 4 + 1e-9);
    }
    if (!duplicate) kept.push_back(p);
  }
  LbfgsOptions lo;
  lo.max_iterations = o.fit_iterations;
  lo.relative_gradient_tolerance = 1e-6;
  lo.initial_step_length = 1e-2;
  for (const Pair& k : kept) {
    const Mesh& S = bodies[static_cast<std::size_t>(k.body)];
    const Eigen::Vector3d& cS = centres[static_cast<std::size_t>(k.body)];
    Eigen::VectorXd p = params(k.phi, cS);
    double fitted = k.coarse;
    if (o.move && o.fit_iterations > 0) {
      kernel.reset_source_clusters();  // one assignment for the whole fit: a smooth objective
      const LbfgsReport r = minimize_lbfgs(
          [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
            const double d = rigid_motion_objective(kernel, *T, S, cS, cT, x, &g);
            // Rotations about the vertical only (the quaternion's vector part stays along it);
            // without a heading search no rotation at all.
            g.segment<3>(1) = o.rotate ? Eigen::Vector3d(up * up.dot(g.segment<3>(1))) : Eigen::Vector3d::Zero();
            return d;
          },
          p, lo);
      fitted = r.value;
      res.evaluations += r.evaluations;
    }
    BasinCandidate c;
    c.label = bank[static_cast<std::size_t>(k.body)].label;
    c.code = bank[static_cast<std::size_t>(k.body)].code;
    // g maps the body onto the framed scan; the scan goes onto the body by g⁻¹ ∘ frame.
    c.scan_to_model = motion_of(p, cS, cT).inverse().after(frame);
    const Eigen::Matrix3d R = motion_of(p, cS, cT).rotation;
    // The turn about the vertical: the angle of R's action on a horizontal direction.
    const Eigen::Vector3d h = up.unitOrthogonal(), hr = R * h;
    c.heading_degrees = std::atan2(up.dot(h.cross(hr)), h.dot(hr)) * 180.0 / M_PI;
    c.coarse = k.coarse;
    c.fitted = fitted;
    res.candidates.push_back(c);
  }
  std::sort(res.candidates.begin(), res.candidates.end(),
            [](const BasinCandidate& a, const BasinCandidate& b) { return a.fitted < b.fitted; });
  // Two grid headings of one body may fit to the same heading: keep the better one.
  std::vector<BasinCandidate> distinct;
  for (const BasinCandidate& c : res.candidates) {
    bool duplicate = false;
    for (const BasinCandidate& d : distinct)
      duplicate = duplicate || (d.label == c.label && std::abs(std::remainder(c.heading_degrees - d.heading_degrees,
                                                                              360.0)) < 20.0);
    if (!duplicate) distinct.push_back(c);
  }
  res.candidates = distinct;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.progress) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "search: %d bodies x %d headings at sigma %.3g m, %zu fitted, best %s at %.0f deg "
                                   "(D/<T,T> %.4g), %.1f s",
                  res.bank_size, headings, o.sigma, res.candidates.size(),
                  res.candidates.empty() ? "-" : res.candidates.front().label.c_str(),
                  res.candidates.empty() ? 0.0 : res.candidates.front().heading_degrees,
                  res.candidates.empty() ? 0.0 : res.candidates.front().fitted, res.seconds);
    progress(buf);
  }
  return res;
}

}  // namespace baresa
