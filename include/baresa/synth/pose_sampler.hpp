#pragma once
// Random poses and random smooth motions of the shared MakeHuman rig (cmu_mb joint names)
// within the active ranges of motion of ../shared/design/JOINT_LIMITS.md (AAOS values).
//
// A pose is given by anatomical angles (radians, 0 = the anatomical neutral: standing, arms
// at the sides, palms forward), one per degree of freedom of `pose_dofs()`; `to_pose` turns
// them into the rig's local rotations. The frames come from the rig's rest geometry (the
// rest pose is an A-pose with the elbows and knees a little flexed): a limb's neutral is its
// rest bone direction turned onto the vertical; the elbow turns about the normal of the rest
// arm plane; swings of shoulder and hip are rotation vectors perpendicular to the neutral bone
// (flexion about -X, abduction about ±Z), twists turn about the neutral bone. World axes: +X
// the body's left, +Y up, +Z forwards.
//
// Sampling (`sample_angles`): every angle is drawn inside its range, never beyond it; the
// ranges are soft in that a per-pose amplitude a ~ U(0.25, 1) scales every draw, so the
// limits are reached rarely. Joints are coupled as people move them:
//   * shoulder and hip swings lie inside the ellipse of their flexion/extension and
//     abduction/adduction limits (one quadrant each);
//   * hip flexion beyond 80° needs a bent knee (hamstrings): flexion <= 80° + 40° min(1, knee/90°);
//   * elevation of the arm beyond 30° is shared with the clavicle joint (scapulohumeral
//     rhythm: the clavicle takes up to 20° of it, the glenohumeral joint the rest);
//   * the trunk may lean forward at the hips (root pitch p, up to 60°), the hips flexing with it so the
//     thighs stay near the vertical; in a squat (one pose in eight) knee, hip and ankle flex together;
//   * spine angles are spread evenly over LowerBack, Spine and Spine1, neck angles over Neck
//     and Neck1.
// Self-intersecting poses are rejected (`sample`): the posed low-resolution body is tested
// with SelfIntersection (self_intersection.hpp) between parts that do not share a joint.
//
// Motions (`motion`): key poses drawn as above, 0.6-1.4 s apart, every anatomical angle
// interpolated by a monotone cubic Hermite spline (Fritsch-Carlson: C1, never outside the two
// keys it joins, so every frame stays inside the limits), 60 fps; every third frame is checked
// for self-intersection and a key that makes its segment intersect is drawn again. The root
// height puts the lowest vertex of the mean body on the rest floor in every frame; the body
// keeps one heading per motion.
//
// Seeds: a pose or a motion is a function of one 64-bit stream number. pose_stream(S, i) and
// motion_stream(S, i) are splitmix64 of (S 2^25 + 2 i + domain), domain 1 for single poses and
// 0 for motions; splitmix64 is a bijection, so no single pose (the unseen-pose bench) ever
// shares its random numbers with a training motion, whatever the seeds (i < 2^24).
#include <Eigen/Core>
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <baresa/synth/self_intersection.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace baresa {
class DeterministicRandom;
}

namespace baresa::synth {

// One anatomical degree of freedom and its range (radians, lo <= 0 <= hi).
struct PoseDof {
  std::string name;  // e.g. "left_knee_flexion"
  double lo = 0, hi = 0;
};

// The degrees of freedom, in the order of an angle vector: the root's forward pitch, spine,
// neck, then per side (left, right) shoulder, elbow, forearm, wrist, hip, knee, ankle, toes.
const std::vector<PoseDof>& pose_dofs();
// Index of a degree of freedom by name (InputError when unknown).
int pose_dof(const std::string& name);

std::uint64_t pose_stream(std::uint64_t seed, std::uint64_t index);
std::uint64_t motion_stream(std::uint64_t seed, std::uint64_t index);

struct PoseSamplerOptions {
  int max_intersecting_pairs = 0;  // counted triangle pairs a pose may have (0: none)
  int max_tries = 200;             // draws per pose before giving up (InputError)
  double min_key_seconds = 0.6, max_key_seconds = 1.4;
  int check_every = 3;  // frames between self-intersection checks in a motion
};

struct SampledPose {
  Eigen::VectorXd angles;  // pose_dofs() order
  Pose pose;               // rig rotations; translation puts the mean body on the rest floor
  int tries = 1;           // draws until one did not intersect
  std::string description;  // the three largest angles relative to their range, e.g. "left knee flexion 112°, ..."
};

class PoseSampler {
 public:
  // `collision_body`: the rig with the mesh the self-intersection test runs on (the MakeHuman
  // model with the low-resolution output binding: load_makehuman(dir, true)). Throws
  // InputError when a cmu_mb joint is missing.
  explicit PoseSampler(BodyModel collision_body, PoseSamplerOptions options = {});
  // load_makehuman(dir, true).
  static PoseSampler open(const std::string& makehuman_dir, PoseSamplerOptions options = {});

  // Anatomical angles -> rig rotations (translation zero).
  Pose to_pose(const Eigen::VectorXd& angles) const;
  // Angles drawn within the limits and couplings (no intersection test).
  Eigen::VectorXd sample_angles(DeterministicRandom& rng) const;
  // Counted intersecting triangle pairs of the mean body in `pose` (stops at limit > 0).
  int intersections(const Pose& pose, int limit = 0) const;
  // A pose without self-intersection from stream `stream` (pose_stream); InputError after max_tries.
  SampledPose sample(std::uint64_t stream) const;
  // A random smooth motion of `keys` key poses (>= 2) at `fps` from stream `stream`
  // (motion_stream), named `name`.
  Motion motion(std::uint64_t stream, const std::string& name, int keys = 5, double fps = 60.0) const;
  // `count` motions "random_<seed>_<i>" from motion_stream(seed, i), i = 0..count-1.
  std::vector<Motion> motions(std::uint64_t seed, int count, double fps = 60.0) const;

  // Human-readable summary of angles (the three largest relative to their range).
  static std::string describe(const Eigen::VectorXd& angles);
  const BodyModel& body() const { return body_; }
  const SelfIntersection& self_intersection() const { return *collision_; }

 private:
  struct Frames;
  BodyModel body_;
  PoseSamplerOptions options_;
  std::shared_ptr<const Frames> frames_;
  std::shared_ptr<const SelfIntersection> collision_;
  double floor_y_ = 0;
  Pose grounded(Pose p) const;  // root height: lowest vertex of the mean body on floor_y_
};

}  // namespace baresa::synth
