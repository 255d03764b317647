#include <baresa/core/error.hpp>
#include <baresa/model/latent_shooting.hpp>

namespace baresa {

std::shared_ptr<const H2Metric> latent_metric(const LatentModel& model, ComputeOptions compute) {
  compute.precision = Precision::Float64;
  return std::make_shared<H2Metric>(model.faces(), model.num_vertices(), model.metric(), compute);
}

LatentModel with_translations(const LatentModel& model) {
  const Eigen::Index nV = model.num_vertices();
  if (nV < 1) throw InputError("with_translations: a model without vertices");
  Eigen::MatrixXd pose(3 * nV, model.pose_dims() + 3);
  pose.leftCols(model.pose_dims()) = model.pose_basis();
  pose.rightCols(3).setZero();
  for (Eigen::Index i = 0; i < nV; ++i)
    for (int c = 0; c < 3; ++c) pose(3 * i + c, model.pose_dims() + c) = 1.0;  // t_c moves every vertex by 1 m
  LatentModel out(model.template_mesh(), std::move(pose), model.shape_basis(), model.metric());
  out.notes = model.notes;
  out.notes.push_back("pose basis extended by the three rigid translations (last three pose entries, metres)");
  out.provenance_json = model.provenance_json;
  return out;
}

ShootingResult shoot(const LatentModel& model, const Eigen::VectorXd& alpha0,
                     const Eigen::VectorXd& alpha1, int K, const ShootingOptions& options,
                     std::shared_ptr<const H2Metric> metric) {
  model.decode(alpha0);  // size checks with the model's message
  model.decode(alpha1);
  if (!metric) metric = latent_metric(model);
  return shoot(metric, model.parametrization(), alpha0, alpha1, K, options);
}

ShootingResult shoot_velocity(const LatentModel& model, const Eigen::VectorXd& alpha0,
                              const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options,
                              std::shared_ptr<const H2Metric> metric) {
  model.decode(alpha0);
  if (!metric) metric = latent_metric(model);
  return shoot_velocity(metric, model.parametrization(), alpha0, velocity, K, options);
}

PlacedFrames placed_shot_frames(const LatentModel& model, const PathCodes& codes,
                                const SimilarityTransform& a_scan_to_model,
                                const SimilarityTransform& b_scan_to_model) {
  if (codes.empty()) throw InputError("placed_shot_frames: no codes");
  PlacedFrames out;
  out.placements = codes.size() == 1 ? std::vector<SimilarityTransform>{a_scan_to_model.inverse()}
                                     : extrapolated_placements(a_scan_to_model.inverse(), b_scan_to_model.inverse(),
                                                               static_cast<int>(codes.size()) - 1);
  std::vector<Vertices> decoded;
  for (const auto& c : codes) decoded.push_back(model.decode(c));
  out.frames = place_frames(decoded, out.placements);
  return out;
}

}  // namespace baresa
