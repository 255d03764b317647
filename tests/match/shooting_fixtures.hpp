#pragma once
// A small LatentModel built directly from a skinned body (the built-in mannequin or the
// MakeHuman model), for the shooting tests and bench/shoot_bench.cpp, without the model
// helper's training: the shape basis is the body's shape basis (first `shape_dims` modes)
// orthonormalised (thin QR, Euclidean over all coordinates); the pose basis is the leading
// left singular vectors of the posed mean-shape frames minus the rest mesh (frame
// differences), over every `stride`-th frame of the given motions, with the shape span
// projected out first so pose and shape stay complementary. Header-only.
#include <Eigen/Dense>
#include <baresa/model/latent_model.hpp>
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <vector>

namespace baresa::shoot_test {

inline Eigen::MatrixXd orthonormal_columns(const Eigen::MatrixXd& A) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  return qr.householderQ() * Eigen::MatrixXd::Identity(A.rows(), A.cols());
}

inline LatentModel body_latent_model(const synth::BodyModel& body,
                                     const std::vector<synth::Motion>& motions, int pose_dims,
                                     int shape_dims, int stride = 4, H2Parameters metric = {}) {
  // Everything on the body's output connectivity (MakeHuman low resolution: template_low).
  const synth::Pose rest_p = synth::rest_pose(body.num_joints());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(body.num_shapes());
  const Mesh rest = pose_body(body, zero, rest_p).mesh;
  const Eigen::Index rows = 3 * rest.V.rows();
  const Eigen::VectorXd rest_flat = Eigen::Map<const Eigen::VectorXd>(rest.V.data(), rows);
  // Shape modes carried to the output mesh: central differences over c_k = ±1 (exact for a
  // body without output binding).
  Eigen::MatrixXd shape(rows, shape_dims);
  for (int k = 0; k < shape_dims; ++k) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(body.num_shapes(), k);
    const Vertices a = pose_body(body, e, rest_p).mesh.V, b = pose_body(body, -e, rest_p).mesh.V;
    shape.col(k) = 0.5 * (Eigen::Map<const Eigen::VectorXd>(a.data(), rows) -
                          Eigen::Map<const Eigen::VectorXd>(b.data(), rows));
  }
  const Eigen::MatrixXd S = orthonormal_columns(shape);
  std::vector<Eigen::VectorXd> diffs;
  for (const auto& m : motions)
    for (int f = 0; f < m.num_frames(); f += stride) {
      synth::Pose p = m.frames[f];
      const Vertices v = pose_body(body, zero, p).mesh.V;
      diffs.push_back(Eigen::Map<const Eigen::VectorXd>(v.data(), rows) - rest_flat);
    }
  Eigen::MatrixXd D(rows, static_cast<Eigen::Index>(diffs.size()));
  for (std::size_t i = 0; i < diffs.size(); ++i) D.col(static_cast<Eigen::Index>(i)) = diffs[i];
  D -= S * (S.transpose() * D);
  Eigen::BDCSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeThinU);
  const Eigen::MatrixXd Pb = svd.matrixU().leftCols(pose_dims);
  return LatentModel(rest, Pb, S, metric);
}

}  // namespace baresa::shoot_test
