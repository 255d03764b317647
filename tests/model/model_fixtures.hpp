#pragma once
// Shared fixtures of the model tests: the low-resolution mannequin and one small model
// trained on it in memory (built once per process).
#include <baresa/model/training.hpp>
#include <baresa/synth/body_source.hpp>

namespace baresa::model_test {

constexpr int kResolution = 1200;

inline const synth::BodySource& mannequin() {
  static const synth::BodySource b = synth::open_body("mannequin", false, kResolution);
  return b;
}

// A small training recipe: 2 identities x the train split (20 frames each: 190 frame pairs),
// 150 of them drawn as pose samples,
// n pose and m shape dimensions, geodesics with 3 points and at most 15 iterations.
inline TrainingOptions small_options(int n = 20, int m = 3) {
  TrainingOptions o;
  o.pose_dims = n;
  o.shape_dims = m;
  o.max_samples = 150;
  o.seed = 5;
  o.geodesic.lbfgs.max_iterations = 15;
  o.choose_metric = false;  // the paper's weights: quick, and what these tests' figures assume
  o.progress = false;
  return o;
}

inline BodyTrainingData small_data() {
  BodyTrainingData d;
  d.identities = 2;
  d.seed = 1;
  d.motions = "train";
  d.frames = 20;
  d.shape_identities = 4;
  d.shape_seed = 2;
  return d;
}

// Exact equality of two matrices (a bool, so doctest does not print whole matrices).
inline bool identical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

struct Trained {
  LatentModel model;
  TrainingReport report;
};

inline const Trained& small_model() {
  static const Trained t = [] {
    Trained r;
    r.model = train_latent_model(mannequin(), small_data(), small_options(), &r.report);
    return r;
  }();
  return t;
}

}  // namespace baresa::model_test
