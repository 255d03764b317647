#include <baresa/model/train_split_recipe.hpp>
#include <cstdio>

namespace baresa {

BodyTrainingData TrainSplitRecipe::data() const {
  BodyTrainingData d;
  d.identities = identities;
  d.seed = seed;
  d.motions = "train";
  d.fps = fps;
  d.shape_identities = shape_identities;
  return d;
}

TrainingOptions TrainSplitRecipe::options() const {
  TrainingOptions o;
  o.pose_dims = pose_dims;
  o.shape_dims = shape_dims;
  o.progress = false;
  return o;
}

std::string TrainSplitRecipe::description() const {
  char text[160];
  std::snprintf(text, sizeof text, "%d identities x the train split at %g fps, %d shape identities, %d + %d dimensions",
                identities, fps, shape_identities, pose_dims, shape_dims);
  return text;
}

}  // namespace baresa
