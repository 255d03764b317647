#pragma once
// Plain double-precision evaluation of the split H2 metric (docs/theory.md §1-2): the oracle the
// OpenCL kernels are tested against, and the Backend::Reference path of H2Metric.
#include <baresa/h2/h2_metric.hpp>
#include <baresa/h2/mesh_connectivity.hpp>

namespace baresa::h2ref {

// G_q(h,k) term by term, written literally after docs/theory.md §2 (2x2 matrices X, Y, g⁻¹, their
// symmetric and antisymmetric parts, lumped masses, cotangent stiffness).
H2Terms terms(const Faces& F, const VertexFaceIncidence& incidence, const H2Parameters& p,
              const Vertices& q, const Vertices& h, const Vertices& k);

// G_q(h,h) with its gradients: grad_q = ∂/∂q G_q(h,h), grad_h = ∂/∂h G_q(h,h) = 2 G_q(h,·).
// Hand-derived adjoint of the polynomial form G_f = ½ Q(g, αᵀξ, (e1×e2)ᵀξ) |e1×e2|⁻³ of the
// face terms and of the cotangent/mass construction. Either gradient pointer may be null.
double energy_and_gradients(const Faces& F, const VertexFaceIncidence& incidence,
                            const H2Parameters& p, const Vertices& q, const Vertices& h,
                            H2Terms* terms, Vertices* grad_q, Vertices* grad_h);

}  // namespace baresa::h2ref
