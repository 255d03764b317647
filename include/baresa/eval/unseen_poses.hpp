#pragma once
// Poses that no training or test motion contains, for Table 1's "unseen pose" scans: one pose
// family per draw in turn (trunk flexion 45-90 deg, side bend 20-45 deg, twist 25-60 deg, arms
// overhead, arms crossed, squat, lunge, one leg raised), each with random secondary joints
// (neck, head, wrists) inside modest limits, on the shared MakeHuman skeleton (joint indices of
// skeleton.json, or the mannequin's joints of the same role, found by name; a role the skeleton
// lacks is left at rest). The same families and ranges as bench/unseen_pose_bench, deterministic
// from the stream it is given.
#include <baresa/core/deterministic_random.hpp>
#include <baresa/synth/skinning.hpp>
#include <string>
#include <vector>

namespace baresa::eval {

constexpr int kUnseenPoseFamilies = 8;

// A random pose of family `family` (0..7) within joint limits; `what` names it ("squat 82 deg").
synth::Pose unseen_pose(int family, const std::vector<std::string>& joint_names, DeterministicRandom& rng,
                        std::string* what);

}  // namespace baresa::eval
