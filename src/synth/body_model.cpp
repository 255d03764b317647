#include <baresa/core/error.hpp>
#include <baresa/synth/body_model.hpp>
#include <cmath>
#include <string>

namespace baresa::synth {

int Skeleton::find(const std::string& name) const {
  for (size_t j = 0; j < names.size(); ++j)
    if (names[j] == name) return static_cast<int>(j);
  return -1;
}

int Skeleton::index(const std::string& name) const {
  const int j = find(name);
  if (j < 0) throw InputError("skeleton: no joint named '" + name + "'");
  return j;
}

Vertices SurfaceBinding::apply(const Vertices& X, const Faces& template_faces) const {
  Vertices out(faces.size(), 3);
  for (Eigen::Index p = 0; p < faces.size(); ++p) {
    const int f = faces[p];
    const Eigen::Vector3d x0 = X.row(template_faces(f, 0)).transpose();
    const Eigen::Vector3d x1 = X.row(template_faces(f, 1)).transpose();
    const Eigen::Vector3d x2 = X.row(template_faces(f, 2)).transpose();
    Eigen::Vector3d n = (x1 - x0).cross(x2 - x0);
    const double len = n.norm();
    n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    out.row(p) = (bary(p, 0) * x0 + bary(p, 1) * x1 + bary(p, 2) * x2 + offset[p] * n).transpose();
  }
  return out;
}

namespace {
void check_coefficients(const BodyModel& m, const Eigen::VectorXd& c) {
  if (c.size() != m.num_shapes())
    throw InputError(m.name + ": " + std::to_string(c.size()) + " shape coefficients given, the model has " +
                     std::to_string(m.num_shapes()));
}
}  // namespace

Vertices BodyModel::shaped_vertices(const Eigen::VectorXd& c) const {
  check_coefficients(*this, c);
  Vertices V = rest.V;
  if (c.size() > 0) {
    const Eigen::VectorXd d = shape_basis * c;
    V += Eigen::Map<const Vertices>(d.data(), rest.V.rows(), 3);
  }
  return V;
}

JointArray BodyModel::shaped_joints(const Eigen::VectorXd& c) const {
  check_coefficients(*this, c);
  JointArray J = skeleton.rest_joints;
  if (c.size() > 0) {
    const Eigen::VectorXd d = joint_shape_basis * c;
    J += Eigen::Map<const JointArray>(d.data(), J.rows(), 3);
  }
  return J;
}

Mesh BodyModel::output_mesh(const Vertices& template_positions) const {
  Mesh m;
  if (output) {
    m.V = output->apply(template_positions, rest.F);
    m.F = output->output_faces;
  } else {
    m.V = template_positions;
    m.F = rest.F;
  }
  return m;
}

void BodyModel::check() const {
  const auto nV = rest.V.rows();
  const int nJ = num_joints();
  auto fail = [&](const std::string& what) { throw InputError(name + ": " + what); };
  if (nV == 0 || rest.F.rows() == 0) fail("empty template");
  if (shape_basis.rows() != 3 * nV) fail("shape basis has " + std::to_string(shape_basis.rows()) + " rows, expected 3 x vertices");
  if (joint_shape_basis.rows() != 3 * nJ || joint_shape_basis.cols() != shape_basis.cols())
    fail("joint shape basis has the wrong size");
  if (static_cast<int>(shape_names.size()) != num_shapes()) fail("shape names do not match the basis");
  if (static_cast<int>(skeleton.parents.size()) != nJ || skeleton.rest_joints.rows() != nJ)
    fail("skeleton sizes disagree");
  for (int j = 0; j < nJ; ++j) {
    const int p = skeleton.parents[j];
    if ((j == 0) != (p < 0) || p >= j) fail("joint " + skeleton.names[j] + " has a parent that does not precede it");
  }
  if (weights.rows() != nV || weights.cols() != nJ) fail("weights have the wrong size");
  for (Eigen::Index i = 0; i < nV; ++i) {
    double s = 0;
    for (SkinWeights::InnerIterator it(weights, i); it; ++it) {
      if (!(it.value() >= 0)) fail("negative weight at vertex " + std::to_string(i));
      s += it.value();
    }
    if (std::abs(s - 1.0) > 1e-5) fail("weights of vertex " + std::to_string(i) + " sum to " + std::to_string(s));
  }
  if (output) {
    for (Eigen::Index p = 0; p < output->faces.size(); ++p)
      if (output->faces[p] < 0 || output->faces[p] >= rest.F.rows()) fail("binding face out of range");
    if (output->bary.rows() != output->faces.size() || output->offset.size() != output->faces.size())
      fail("binding arrays disagree in length");
    if (output->output_faces.size() > 0 && (output->output_faces.minCoeff() < 0 || output->output_faces.maxCoeff() >= output->faces.size()))
      fail("output faces out of range");
  }
}

PosedBody pose_body(const BodyModel& model, const Eigen::VectorXd& c, const Pose& pose) {
  const Vertices V = model.shaped_vertices(c);
  const JointArray J = model.shaped_joints(c);
  const auto G = global_transforms(model.skeleton.parents, J, pose);
  PosedBody out;
  out.mesh = model.output_mesh(skin(V, model.weights, G));
  out.joints = posed_joints(G, J);
  return out;
}

}  // namespace baresa::synth
