#pragma once
// The recipe of the small latent models of the demo, the benches and the tests: a few
// identities performing the body's train split at a reduced frame rate, the shape basis from
// H2 geodesics to a few more identities, few pose and shape directions (seconds to minutes to
// train). Everything else is BodyTrainingData's and TrainingOptions' defaults.
#include <baresa/model/training.hpp>
#include <cstdint>
#include <string>

namespace baresa {

struct TrainSplitRecipe {
  int identities = 3;         // performing the train split, drawn from `seed`
  double fps = 8.0;           // frame rate the motions are sampled at
  int shape_identities = 8;   // the shape basis: H2 geodesics to these
  int pose_dims = 24, shape_dims = 8;
  std::uint64_t seed = 1;

  BodyTrainingData data() const;
  TrainingOptions options() const;  // quiet (progress off)
  // "3 identities x the train split at 8 fps, 16 shape identities, 40 + 12 dimensions".
  std::string description() const;
};

}  // namespace baresa
