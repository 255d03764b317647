#pragma once
// Small latent models for the model tests, built without training (model/direct_bases.hpp):
// the built-in mannequin at low resolution, pose basis from an SVD of frame differences of
// the training motions, shape basis from the mannequin's own 12 shape modes.
#include <baresa/core/progress.hpp>
#include <baresa/model/direct_bases.hpp>
#include <baresa/synth/mannequin.hpp>
#include <fstream>
#include <string>
#include <vector>

namespace baresa::test {

// Motions the fixture model never sees (held-out poses): the mannequin's test split.
inline const std::vector<std::string>& held_out_motions() {
  static const std::vector<std::string> m = synth::mannequin_motion_split("test");
  return m;
}

inline const synth::BodyModel& fixture_body() {
  static const synth::BodyModel body = synth::make_mannequin({1500});
  return body;
}

inline std::vector<synth::Motion> fixture_motions(const std::vector<std::string>& names, int frames) {
  std::vector<synth::Motion> out;
  for (const auto& n : names) {
    const double fps = frames / synth::mannequin_motion_duration(n);
    out.push_back(synth::mannequin_motion(fixture_body(), n, fps, frames));
  }
  return out;
}

// 1500-vertex mannequin, 20 pose dims from the 5 train motions x 16 frames, 12 shape dims.
inline const LatentModel& fixture_model() {
  static const LatentModel model = [] {
    std::vector<std::string> train;
    for (const auto& n : synth::mannequin_motion_names()) {
      bool held = false;
      for (const auto& h : held_out_motions()) held = held || h == n;
      if (!held) train.push_back(n);
    }
    DirectBasisOptions o;
    o.pose_dims = 20;
    o.shape_dims = 12;
    return direct_latent_model(fixture_body(), fixture_motions(train, 16), o);
  }();
  return model;
}

// The fixture model saved as the folder DIR/model, for the CLI tests; returns its path.
inline std::string save_fixture_model(const std::string& dir) {
  const std::string path = dir + "/model";
  fixture_model().save(path);
  return path;
}

// DIR/tiny.json: a schedule of one short stage (current, σ 0.1, λ 1e3, 3 iterations, N 3),
// for CLI tests that check what a command writes, not how well it fits; returns its path.
inline std::string write_tiny_schedule(const std::string& dir) {
  const std::string path = dir + "/tiny.json";
  std::ofstream(path) << R"({"name": "tiny", "stages": [
        {"sigma": 0.1, "lambda": 1e3, "kernel": "current", "iterations": 3, "points": 3}]})";
  return path;
}

}  // namespace baresa::test
