#pragma once
// A motion: per-frame poses (local joint rotations + root translation) at a frame rate.
#include <baresa/synth/skinning.hpp>
#include <string>
#include <vector>

namespace baresa::synth {

struct Motion {
  std::string name;
  double fps = 60.0;
  std::vector<Pose> frames;

  int num_frames() const { return static_cast<int>(frames.size()); }
  double duration() const { return frames.size() / fps; }
};

// Samples the motion at times i / fps (i = 0 .. frames-1; frames <= 0: the whole duration)
// by linear interpolation of the rotation vectors and translations between the two nearest
// frames (the stored rotations are unwrapped in time, so this stays close to the true
// interpolating rotation). Times past the end repeat the last frame. Exact copy when fps
// equals the motion's rate.
Motion resample(const Motion& motion, double fps, int frames = 0);

}  // namespace baresa::synth
