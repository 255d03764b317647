#pragma once
// A latent model without H2 training, for tests, the demo and benchmarks when no trained model
// is at hand:
//   pose basis  = the leading left singular vectors of frame-to-frame differences of posed
//                 bodies (Euclidean SVD, each sequence starting from the rest pose so the
//                 template reaches every frame), scaled by the singular value / sqrt(samples)
//                 (a code entry of 1 is one standard deviation of the sampled differences);
//   shape basis = the first m columns of the body model's own shape basis (c_k ~ N(0, 1)).
// The template is the body's rest mesh (mean shape, rest pose). The trained model of
// model/training.hpp replaces the Euclidean SVD by tangent PCA under the H2 metric and the
// body's shape basis by geodesic initial velocities; this is the cheap stand-in.
#include <baresa/model/latent_model.hpp>
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <vector>

namespace baresa {

struct DirectBasisOptions {
  int pose_dims = 24;   // at most the number of difference samples
  int shape_dims = 12;  // at most the body's shape basis size
  H2Parameters metric;  // stored in the model (the metric its problems use)
};

// Throws InputError when there are no frames, or pose_dims / shape_dims are out of range.
LatentModel direct_latent_model(const synth::BodyModel& body, const std::vector<synth::Motion>& motions,
                                const DirectBasisOptions& options = {});

}  // namespace baresa
