#pragma once
// The latent model the MakeHuman registration and sequence tests share, trained once per test
// binary: the low-resolution template (1,558 vertices), 4 identities (seed 11) performing the
// train split at 6 fps, 10 shape identities, 40 pose + 8 shape dimensions (seconds to train).
#include <baresa/model/training.hpp>
#include <baresa/synth/body_source.hpp>

#include "test_support.hpp"

namespace baresa::test {

inline const LatentModel& trained_low_res_model() {
  static const LatentModel model = [] {
    const synth::BodySource body = synth::open_body(makehuman_dir(), true);
    BodyTrainingData data;
    data.identities = 4;
    data.seed = 11;
    data.motions = "train";
    data.fps = 6.0;
    data.shape_identities = 10;
    TrainingOptions to;
    to.pose_dims = 40;
    to.shape_dims = 8;
    to.progress = false;
    return train_latent_model(body, data, to);
  }();
  return model;
}

}  // namespace baresa::test
