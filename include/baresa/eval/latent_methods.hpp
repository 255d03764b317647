#pragma once
// Sequence methods in the latent space of a BaRe-ESA model (MATH.md §5), for Tables 2 and 4.
// The end frames are registered meshes (template connectivity), so their codes are the
// least-squares codes LatentModel::encode gives.
//   latent_linear_method:   α_k = α_0 + t_k (α_1 - α_0), decoded (the paper's linear model);
//   latent_geodesic_method: the latent boundary value problem, minimising the H2 path energy
//                           of F(α_0..α_{N-1}) with α_0, α_{N-1} fixed (geodesic() with the
//                           model's affine parametrization); interpolation only.
#include <baresa/eval/protocol.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/latent_model.hpp>
#include <memory>

namespace baresa::eval {

SequenceMethod latent_linear_method(std::shared_ptr<const LatentModel> model,
                                    const std::string& name = "linear model (latent)");
SequenceMethod latent_geodesic_method(std::shared_ptr<const LatentModel> model,
                                      const EvalProtocol& protocol, const std::string& device = {},
                                      const std::string& name = "BaRe-ESA");

}  // namespace baresa::eval
