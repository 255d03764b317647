#pragma once
// The latent model the MakeHuman registration and sequence tests share, trained once per test
// binary: the low-resolution template (1,558 vertices), 4 identities (seed 11) performing the
// train split at 6 fps, 10 shape identities, 40 pose + 8 shape dimensions (seconds to train).
#include <baresa/model/train_split_recipe.hpp>
#include <baresa/synth/body_source.hpp>

#include "test_support.hpp"

namespace baresa::test {

// The fixture's recipe: 4 identities (seed 11) at 6 fps, 10 shape identities, `pose_dims` pose
// directions.
inline TrainSplitRecipe low_res_recipe(int pose_dims) {
  TrainSplitRecipe recipe;
  recipe.identities = 4;
  recipe.seed = 11;
  recipe.fps = 6.0;
  recipe.shape_identities = 10;
  recipe.pose_dims = pose_dims;
  return recipe;
}

inline const LatentModel& trained_low_res_model() {
  static const LatentModel model = [] {
    const synth::BodySource body = synth::open_body(makehuman_dir(), true);
    const TrainSplitRecipe recipe = low_res_recipe(40);
    return train_latent_model(body, recipe.data(), recipe.options());
  }();
  return model;
}

}  // namespace baresa::test
