#pragma once
// The built-in procedural mannequin (1500 vertices) posed by its own motions: the data-free
// stand-in for the shared MakeHuman body in the match tests.
#include <baresa/synth/mannequin.hpp>
#include <string>

namespace baresa::match_test {

inline const synth::BodyModel& mannequin() {
  static const synth::BodyModel model = synth::make_mannequin({1500});
  return model;
}

// The mannequin in frame `frame` of a built-in motion, template connectivity.
inline Mesh mannequin_posed(const std::string& motion, int frame) {
  const auto& model = mannequin();
  const synth::Motion m = synth::mannequin_motion(model, motion, 60.0, frame + 1);
  const Eigen::VectorXd c = Eigen::VectorXd::Zero(model.shape_basis.cols());
  return synth::pose_body(model, c, m.frames[static_cast<size_t>(frame)]).mesh;
}

}  // namespace baresa::match_test
