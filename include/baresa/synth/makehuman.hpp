#pragma once
// Loader for the CC0 MakeHuman body model in MakeHuman format (../shared/data/makehuman; its
// README.md is the format specification): template.obj, shape_basis.npy (K, nV, 3),
// joints_rest.npy, joint_shape_basis.npy, weights.npy, skeleton.json, motions/*.npy with
// motions/index.json, and bound alternative topologies (template_low.obj, alt/*.obj).
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/motion.hpp>
#include <string>
#include <vector>

namespace baresa::synth {

// True when `dir` holds the files a MakeHuman-format model needs.
bool is_makehuman_dir(const std::string& dir);

// The full-resolution model; with low_resolution its meshes come out on template_low.obj's
// connectivity (the binding applied to the shaped and posed template). Throws InputError
// naming the file on anything missing or malformed.
BodyModel load_makehuman(const std::string& dir, bool low_resolution = false);

// Binding of "<dir>/<prefix>.obj" (e.g. "template_low" or "alt/male_generic") to template.obj:
// <prefix>_binding_{faces,bary,offset}.npy, with the OBJ's faces as output connectivity.
SurfaceBinding load_makehuman_binding(const std::string& dir, const std::string& prefix,
                                      Eigen::Index template_faces);

// Names in motions/index.json, sorted by name.
std::vector<std::string> makehuman_motion_names(const std::string& dir);
// Motions of split "train" or "test": motions/index.json's "splits" entry (or, without it, the
// motions whose "split" field names it), sorted by name. InputError when the split is unknown.
std::vector<std::string> makehuman_motion_split(const std::string& dir, const std::string& split);
Motion load_makehuman_motion(const std::string& dir, const std::string& name, int num_joints);

// Writes a model (without output binding) and motions in the same format, so any model
// (the mannequin included) can be read back with load_makehuman and by other tools:
// template.obj, shape_basis.npy (K, nV, 3), joints_rest.npy, joint_shape_basis.npy,
// weights.npy (nV, nJ), skeleton.json, shape_names.json, motions/<name>.npy,
// motions/<name>_root.npy, motions/index.json. Arrays are float64 (the loader reads float32
// and float64), so a round trip is exact. Returns the paths written, relative to dir.
std::vector<std::string> save_makehuman_format(const BodyModel& model, const std::vector<Motion>& motions,
                                               const std::string& dir);

}  // namespace baresa::synth
