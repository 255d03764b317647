#pragma once
// Methods in the latent space of a BaRe-ESA model (docs/theory.md §5), for Tables 1, 2 and 4.
// Table 2's end frames are registered meshes (template connectivity), so their codes are the
// least-squares codes LatentModel::encode gives, and the ends are held fixed.
//   latent_registration_method: latent code retrieval of a scan (register_scan, the paper's
//                               Algorithm 1) with its vertex-space refinement: two rows, the
//                               latent fit and the refinement, mapped back onto the scan;
//   floor_method:               the model's floor (model_floor.hpp) on the scan's truth;
//   latent_scan_registrar:      the latent fit of a window scan (Table 2 from scans);
//   latent_linear_method:       α_k = α_0 + t_k (α_1 - α_0), decoded (the paper's linear model;
//                               t_k = k/(N-1) to interpolate, k to extrapolate);
//   latent_geodesic_method:     BaRe-ESA: interpolation by the latent boundary value problem
//                               (interpolate() of model/interpolation.hpp, fixed end codes),
//                               extrapolation by discrete geodesic shooting from the codes of
//                               the first two frames (model/latent_shooting.hpp).
#include <baresa/eval/protocol.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <memory>

namespace baresa::eval {

RegistrationMethod latent_registration_method(std::shared_ptr<const LatentModel> model,
                                              std::shared_ptr<const LatentContext> context,
                                              const EvalProtocol& protocol,
                                              const std::string& device = {},
                                              const std::string& name = "BaRe-ESA");
RegistrationMethod floor_method(std::shared_ptr<const LatentModel> model,
                                const std::string& name = "floor (projection of the truth)");
ScanRegistrar latent_scan_registrar(std::shared_ptr<const LatentModel> model,
                                    std::shared_ptr<const LatentContext> context,
                                    const EvalProtocol& protocol, const std::string& device = {});
SequenceMethod latent_linear_method(std::shared_ptr<const LatentModel> model,
                                    const std::string& name = "linear model (latent)");
SequenceMethod latent_geodesic_method(std::shared_ptr<const LatentModel> model,
                                      std::shared_ptr<const LatentContext> context,
                                      const EvalProtocol& protocol,
                                      const std::string& device = {},
                                      const std::string& name = "BaRe-ESA");

}  // namespace baresa::eval
