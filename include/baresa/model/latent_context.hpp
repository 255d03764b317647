#pragma once
// What every latent path problem of one model shares (docs/theory.md §5): the H2 metric on the
// template's connectivity and the latent preconditioner (Bᵀ (P ⊗ I₃) B)⁻¹ at the template
// (match/path_preconditioner.hpp). Building them costs a kernel compilation and a sparse
// factorisation, so a batch of scans builds one context and passes it to every problem.
#include <baresa/core/backend.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/latent_model.hpp>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

struct LatentContext {
  std::shared_ptr<const H2Metric> metric;
  LinearOperator preconditioner;
  // Bᵀ (P ⊗ I₃) B (the metric's latent Gram at the template, ≈ I for G-orthonormal bases) and
  // Bᵀ (M ⊗ I₃) B (M the template's lumped mass: the L2 norm of a code's displacement), k x k;
  // empty without preconditioning. The registration's data-aware preconditioner uses both.
  Eigen::MatrixXd metric_gram;
  Eigen::MatrixXd mass_gram;
  double template_area = 0.0;  // Σ of the lumped masses (0 without preconditioning)
  std::string device;      // H2Metric::device_description()
  ComputeOptions compute;  // what runs the path energy (after the fp64 decision)
};

// h2_compute runs the path energy (fp64 on OpenCL by default; falls back to fp32 on devices
// without doubles, as match() does).
LatentContext make_latent_context(const LatentModel& model,
                                  ComputeOptions h2_compute = {Backend::OpenCL, Precision::Float64, ""},
                                  bool precondition = true);

// Names of the built-in latent retrieval schedules (the first is the default) and lookup:
// a built-in latent name, any match schedule name (match/schedule.hpp) or a JSON file.
const std::vector<std::string>& latent_schedule_names();
Schedule load_latent_schedule(const std::string& name_or_path);

}  // namespace baresa
