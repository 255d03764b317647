#pragma once
// The built-in procedural mannequin: a whole body (head with nose and chin, neck, torso with
// belly and buttocks, arms, mitten hands with thumbs, legs, feet) needing no external data.
//
// Construction: the body is the zero set of a smooth implicit function, the exponential
// soft-min f = -k log Σ exp(-d_p / k), k = 1.5 cm, of 34 primitives (round cones along the
// bones, ellipsoids) placed on a 19-joint skeleton, the torso parts first joined by a
// polynomial smooth-min of width 5 cm. It is polygonised by marching tetrahedra
// (closed 2-manifold by construction), decimated by link-condition edge collapses to the
// requested vertex count and relaxed on the surface. Skinning weights: w_b ∝
// exp(-max(d_b, 0)² / s²) with d_b the soft-min distance to the primitives attached to bone
// b (s = 2.5 cm), at most 4 bones per vertex. Shape: 12 parameters act on the body
// dimensions; mode k of the shape basis is the central difference (over c_k = ±0.5) of the
// template vertices carried by the bone-wise map of the changed skeleton and projected onto
// the changed implicit surface, so the connectivity never changes and c_k ~ N(0, 1) gives
// plausible bodies; the joints are linear in the dimensions, hence exactly linear in c.
// Conventions as the MakeHuman data: metres, +Y up, facing +Z, left = +X; A-pose rest
// (arms 45 degrees below horizontal); the soles are at y = 0 for every shape.
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <string>
#include <vector>

namespace baresa::synth {

struct MannequinOptions {
  int resolution = 2500;  // target number of vertices (about 1000 .. 40000)
};

BodyModel make_mannequin(const MannequinOptions& options = {});

// The implicit function of the mannequin's rest body for shape coefficients c (size 12 or
// empty = mean shape): f < 0 inside.
double mannequin_implicit(const Eigen::Vector3d& x, const Eigen::VectorXd& c = {});

// jumping_jacks, punching, knees, running_on_spot, shake_arms, chicken_wings, one_leg_jump, hips.
const std::vector<std::string>& mannequin_motion_names();
// The mannequin's fixed train/test split, the same as the MakeHuman data's for the shared
// names: train = jumping_jacks, punching, knees, running_on_spot, hips; test = shake_arms,
// chicken_wings, one_leg_jump. split is "train" or "test" (InputError otherwise).
std::vector<std::string> mannequin_motion_split(const std::string& split);
// Default length of a motion in seconds (same as the MakeHuman model's procedural motions).
double mannequin_motion_duration(const std::string& name);

// The motion sampled at `fps` for `frames` frames (0: its default duration). The root height
// per frame puts the lowest vertex of the posed mean shape on the floor (y = 0) plus a
// ballistic flight height for hops; `hips` plants the feet by two-bone leg IK instead.
// Throws InputError for an unknown name. `model` must be a mannequin (its joint names).
Motion mannequin_motion(const BodyModel& model, const std::string& name, double fps = 60.0, int frames = 0);

}  // namespace baresa::synth
