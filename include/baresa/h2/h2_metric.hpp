#pragma once
// The split H2 metric of docs/theory.md §2 and the discrete path energy of docs/theory.md §3.
//
//   G_q(h,k) = a0 Σ_i M_i <h_i,k_i>
//            + Σ_f A_f [ a1 shear + b1 stretch + c1 bending + d1 rotation ]
//            + a2 Σ_i <(W h)_i, (W k)_i> / M_i
//   E(q_0..q_{N-1}) = (N-1) Σ_i G_{m_i}(Δ_i, Δ_i),  m_i = (q_i+q_{i+1})/2, Δ_i = q_{i+1}-q_i
//
// M_i are lumped barycentric masses, W the symmetric cotangent stiffness (both angles), all at
// the foot point; bending uses unit normals; nothing is clamped. One H2Metric serves one
// connectivity: it precomputes the vertex/face incidence once and, on the OpenCL backend,
// keeps its device buffers between calls (an H2Metric is therefore not safe to use from two
// threads at once). Gradients are hand-derived adjoints.
//
// Vertices with no incident face have zero mass and zero stiffness; they contribute nothing
// (their 0/0 Laplacian term is defined as 0).
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

struct H2Parameters {
  double a0 = 1, a1 = 1000, b1 = 100, c1 = 1, d1 = 1, a2 = 1;
};

// "a0,a1,b1,c1,d1,a2" -> parameters; throws InputError naming `what` on anything else.
H2Parameters parse_h2_parameters(const std::string& text, const std::string& what = "params");

// G split into its six terms; each term is already multiplied by its coefficient.
struct H2Terms {
  double a0 = 0, a1 = 0, b1 = 0, c1 = 0, d1 = 0, a2 = 0;
  double total() const { return a0 + a1 + b1 + c1 + d1 + a2; }
};

class H2Metric {
 public:
  H2Metric(const Faces& F, Eigen::Index num_vertices, H2Parameters params,
           ComputeOptions compute = {});
  ~H2Metric();
  H2Metric(H2Metric&&) noexcept;
  H2Metric& operator=(H2Metric&&) noexcept;

  // G_q(h,k) split into its six terms (symmetric, bilinear in h and k).
  H2Terms terms(const Vertices& q, const Vertices& h, const Vertices& k) const;
  // G_q(h,k).
  double inner(const Vertices& q, const Vertices& h, const Vertices& k) const;

  // E(q_0..q_{N-1}) of docs/theory.md §3 (N >= 2); optionally its gradient with respect to every q_i
  // (resized to the path's size) and its six terms (each multiplied by its coefficient,
  // time factor N-1 included; they sum to E).
  double path_energy(const std::vector<Vertices>& path, std::vector<Vertices>* gradient = nullptr,
                     H2Terms* terms = nullptr) const;

  // d/dq G_q(h,h) (h held fixed).
  Vertices foot_point_gradient(const Vertices& q, const Vertices& h) const;
  // h -> ∇_k G_q(h,k), i.e. the row vector G_q(h, ·); equals ½ ∇_h G_q(h,h).
  Vertices flat(const Vertices& q, const Vertices& h) const;

  const H2Parameters& parameters() const;
  void set_parameters(const H2Parameters& params);

  const Faces& faces() const;
  Eigen::Index num_vertices() const;
  const ComputeOptions& compute() const;
  // "reference (C++ fp64)" or "<OpenCL device name> (fp32|fp64)".
  std::string device_description() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baresa
