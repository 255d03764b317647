#include <Eigen/Eigenvalues>
#include <baresa/core/error.hpp>
#include <baresa/model/direct_bases.hpp>
#include <baresa/synth/skinning.hpp>
#include <cmath>
#include <string>

namespace baresa {

LatentModel direct_latent_model(const synth::BodyModel& body, const std::vector<synth::Motion>& motions,
                                const DirectBasisOptions& options) {
  body.check();
  if (body.output) throw InputError(body.name + ": direct bases need a body without an output binding");
  const Eigen::Index nV = body.rest.V.rows();
  const Eigen::VectorXd mean_shape = Eigen::VectorXd::Zero(body.num_shapes());

  // Differences of consecutive frames, every sequence prefixed with the rest pose.
  std::vector<Eigen::VectorXd> diffs;
  for (const auto& m : motions) {
    Vertices prev = body.rest.V;
    for (const auto& pose : m.frames) {
      const Vertices q = synth::pose_body(body, mean_shape, pose).mesh.V;
      Eigen::VectorXd d(3 * nV);
      for (Eigen::Index i = 0; i < nV; ++i)
        for (int c = 0; c < 3; ++c) d[3 * i + c] = q(i, c) - prev(i, c);
      if (d.norm() > 0) diffs.push_back(std::move(d));
      prev = q;
    }
  }
  const int K = static_cast<int>(diffs.size());
  if (K == 0) throw InputError("direct bases: no frames with motion");
  if (options.pose_dims < 0 || options.pose_dims > K)
    throw InputError("direct bases: pose_dims " + std::to_string(options.pose_dims) + " out of 0.." +
                     std::to_string(K) + " (difference samples)");
  if (options.shape_dims < 0 || options.shape_dims > body.num_shapes())
    throw InputError("direct bases: shape_dims " + std::to_string(options.shape_dims) + " out of 0.." +
                     std::to_string(body.num_shapes()));

  // SVD through the K x K Gram matrix: DᵀD = W Λ Wᵀ, u_k = D w_k / s_k, s_k = sqrt(λ_k).
  Eigen::MatrixXd D(3 * nV, K);
  for (int k = 0; k < K; ++k) D.col(k) = diffs[k];
  const Eigen::MatrixXd gram = D.transpose() * D;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  Eigen::MatrixXd pose(3 * nV, options.pose_dims);
  std::vector<double> explained;
  const double total = eig.eigenvalues().sum();
  for (int j = 0; j < options.pose_dims; ++j) {
    const int k = K - 1 - j;  // eigenvalues ascending
    const double lambda = eig.eigenvalues()[k];
    if (!(lambda > 1e-12 * eig.eigenvalues()[K - 1]))
      throw InputError("direct bases: pose data has rank " + std::to_string(j) + " < pose_dims " +
                       std::to_string(options.pose_dims));
    // u_k s_k / sqrt(K) = D w_k / sqrt(K)
    pose.col(j) = D * eig.eigenvectors().col(k) / std::sqrt(static_cast<double>(K));
    explained.push_back(lambda / total);
  }
  Eigen::MatrixXd shape = body.shape_basis.leftCols(options.shape_dims);
  LatentModel model(body.rest, pose, shape, options.metric);
  model.pose_explained_variance = explained;
  model.notes.push_back("direct bases: Euclidean SVD of " + std::to_string(K) +
                        " frame differences (pose), the body's own shape basis (shape); not H2-trained");
  return model;
}

}  // namespace baresa
