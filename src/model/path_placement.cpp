#include <baresa/core/error.hpp>
#include <baresa/model/path_placement.hpp>
#include <Eigen/Geometry>
#include <cmath>

namespace baresa {

SimilarityTransform screw_power(const SimilarityTransform& rigid, double tau) {
  const Eigen::AngleAxisd aa(rigid.rotation);
  const double theta = aa.angle();
  const Eigen::Vector3d k = aa.axis();
  const Eigen::Vector3d& t = rigid.translation;
  SimilarityTransform out;
  if (!(std::abs(theta) > 1e-12)) {  // a pure translation
    out.translation = tau * t;
    return out;
  }
  const Eigen::Vector3d t_par = k * k.dot(t), t_perp = t - t_par;
  out.rotation = Eigen::AngleAxisd(tau * theta, k).toRotationMatrix();
  // (I − R^τ) c with c the axis point (I − R) c = t⊥: t⊥ rotated by (τ−1)θ/2, scaled by
  // sin(τθ/2) / sin(θ/2) (path_placement.hpp).
  const double ratio = std::sin(0.5 * tau * theta) / std::sin(0.5 * theta);
  out.translation = tau * t_par + ratio * (Eigen::AngleAxisd(0.5 * (tau - 1.0) * theta, k) * t_perp);
  return out;
}

SimilarityTransform placement_at(const SimilarityTransform& a, const SimilarityTransform& b, double tau) {
  SimilarityTransform ea = a, eb = b;
  ea.scale = eb.scale = 1.0;
  const SimilarityTransform relative = eb.after(ea.inverse());  // E_b E_a⁻¹
  SimilarityTransform e = screw_power(relative, tau).after(ea);
  SimilarityTransform s;
  s.scale = a.scale * std::pow(b.scale / a.scale, tau);
  return e.after(s);
}

std::vector<SimilarityTransform> interpolated_placements(const SimilarityTransform& a, const SimilarityTransform& b,
                                                         int K) {
  if (K < 1) throw InputError("interpolated_placements: needs at least one frame");
  std::vector<SimilarityTransform> out;
  for (int k = 0; k < K; ++k) out.push_back(K == 1 ? a : placement_at(a, b, static_cast<double>(k) / (K - 1)));
  if (K >= 2) out.back() = b;  // exactly the end's placement
  return out;
}

std::vector<SimilarityTransform> extrapolated_placements(const SimilarityTransform& a, const SimilarityTransform& b,
                                                         int K) {
  if (K < 1) throw InputError("extrapolated_placements: needs at least one step");
  std::vector<SimilarityTransform> out;
  for (int k = 0; k <= K; ++k) out.push_back(k == 0 ? a : k == 1 ? b : placement_at(a, b, static_cast<double>(k)));
  return out;
}

std::vector<Vertices> place_frames(const std::vector<Vertices>& frames,
                                   const std::vector<SimilarityTransform>& placements) {
  if (frames.size() != placements.size())
    throw InputError("place_frames: " + std::to_string(frames.size()) + " frames, " +
                     std::to_string(placements.size()) + " placements");
  std::vector<Vertices> out;
  out.reserve(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k)
    out.push_back(is_identity(placements[k]) ? frames[k] : placements[k].apply(frames[k]));
  return out;
}

bool is_identity(const SimilarityTransform& g) {
  return g.scale == 1.0 && g.translation.isZero(0.0) && g.rotation == Eigen::Matrix3d::Identity();
}

}  // namespace baresa
