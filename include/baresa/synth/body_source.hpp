#pragma once
// A body model together with where its motions come from: "mannequin" (built in, procedural
// motions) or a MakeHuman-format directory (shipped motions). What the `baresa synth` CLI
// and the tests open.
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace baresa {
class DeterministicRandom;
}

namespace baresa::synth {

struct BodySource {
  BodyModel model;
  std::string spec;  // "mannequin" or the directory
  bool mannequin = true;

  std::vector<std::string> motion_names() const;
  // "train" | "test" (the body's split: mannequin_motion_split or motions/index.json),
  // "all" (or empty: motion_names()), or a comma-separated list of names (each checked).
  std::vector<std::string> motion_selection(const std::string& spec) const;
  // The named motion at `fps` for `frames` frames (0: its whole length). Unknown names throw
  // InputError listing the known ones.
  Motion motion(const std::string& name, double fps = 60.0, int frames = 0) const;
};

// spec "mannequin" builds the mannequin at `resolution` vertices; anything else is read as a
// MakeHuman-format directory (low_resolution: template_low connectivity via its binding).
BodySource open_body(const std::string& spec, bool low_resolution = false, int resolution = 2500);

// Shape coefficients c_k ~ N(0, 1) (Box-Muller on std::mt19937_64, bitwise reproducible),
// clamped to [-limit, limit].
Eigen::VectorXd sample_shape(DeterministicRandom& rng, int num_shapes, double limit = 2.5);

}  // namespace baresa::synth
