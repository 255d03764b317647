#pragma once
// One interface for every skinned, shape-parametrised body (the built-in mannequin and the
// shared MakeHuman model):
//   v_i(c) = T_i + Σ_k c_k B[k, i]          shape (template T, basis B, K coefficients)
//   J_j(c) = J0_j + Σ_k c_k JB[k, j]        joints linear in the same coefficients
//   posed  = linear blend skinning of v(c) with weights w_ij (skinning.hpp)
// and optionally an output binding that re-expresses the posed template on another
// connectivity (MakeHuman's low-resolution proxy): p = b0 x_i0 + b1 x_i1 + b2 x_i2 + s n.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/synth/skinning.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa::synth {

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;  // parents[j] < j; -1 for the root (joint 0)
  JointArray rest_joints;    // J0, nJ x 3, metres

  int num_joints() const { return static_cast<int>(names.size()); }
  // Index of a joint by name; throws InputError when absent.
  int index(const std::string& name) const;
  // Index or -1.
  int find(const std::string& name) const;
};

// Every vertex p of an output mesh is bound to a face f of the template: barycentrics of its
// projection onto the face's plane plus a signed offset along the face's unit normal.
struct SurfaceBinding {
  Eigen::VectorXi faces;                                        // n, template face index
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> bary;  // n x 3, rows sum to 1
  Eigen::VectorXd offset;                                       // n, metres, > 0 outside
  Faces output_faces;                                           // connectivity of the output

  // Applies the binding to template-connectivity positions X (faces `template_faces`).
  Vertices apply(const Vertices& X, const Faces& template_faces) const;
};

struct BodyModel {
  std::string name;                      // "mannequin", "makehuman", "makehuman-low"
  Mesh rest;                             // template at c = 0, rest pose
  Eigen::MatrixXd shape_basis;           // (3 nV) x K; column k = B_k, entries (x0 y0 z0 x1 ...)
  std::vector<std::string> shape_names;  // K names (e.g. "stature" or "mode_0")
  Skeleton skeleton;
  Eigen::MatrixXd joint_shape_basis;     // (3 nJ) x K, same layout
  SkinWeights weights;                   // nV x nJ
  std::optional<SurfaceBinding> output;  // when set, meshes are produced on its connectivity

  int num_shapes() const { return static_cast<int>(shape_basis.cols()); }
  int num_joints() const { return skeleton.num_joints(); }

  // v(c) and J(c); c must have K entries (throws InputError otherwise).
  Vertices shaped_vertices(const Eigen::VectorXd& c) const;
  JointArray shaped_joints(const Eigen::VectorXd& c) const;

  // Connectivity of the meshes this model produces (the output binding's, or the template's).
  const Faces& output_faces() const { return output ? output->output_faces : rest.F; }
  // Template-connectivity positions -> output mesh.
  Mesh output_mesh(const Vertices& template_positions) const;

  // Throws InputError("<name>: ...") on inconsistent sizes, parent order, weights.
  void check() const;
};

struct PosedBody {
  Mesh mesh;          // output connectivity
  JointArray joints;  // posed joint positions
};

// Shape c, pose -> posed mesh and joints.
PosedBody pose_body(const BodyModel& model, const Eigen::VectorXd& c, const Pose& pose);

}  // namespace baresa::synth
