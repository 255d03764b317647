// temporary diagnosis (not committed)
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/latent_context.hpp>
#include <cstdio>
#include <baresa/eval/model_floor.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <cstdlib>
using namespace baresa;
static double err(const Vertices& a, const Vertices& b) { return 1e3 * (a - b).rowwise().norm().mean(); }
int main(int argc, char** argv) {
  const std::string dir = argv[1], s = argv[2];
  const double lam = argc > 3 ? std::atof(argv[3]) : 1.0;
  const int iters = argc > 4 ? std::atoi(argv[4]) : 0;
  const LatentModel model = LatentModel::load(dir + "/model");
  const Mesh scan = read_mesh(dir + "/scan_" + s + ".ply");
  const Mesh truth = read_mesh(dir + "/truth_" + s + ".obj");
  RegistrationOptions ro = default_registration_options(model);
  if (argc > 5) ro.schedule = load_latent_schedule(argv[5]);
  for (auto& st : ro.schedule.stages) { st.lambda *= lam; if (iters) st.iterations = iters; }
  ro.progress = false;
  if (std::getenv("ALIGN_NONE")) ro.alignment = PreAlignment::None;
  const LatentContext ctx = make_latent_context(model, ro.h2_compute);
  const Eigen::VectorXd best = model.encode(truth.V);
  std::printf("best %.2f mm  |code| %.2f\n", err(model.decode(best), truth.V), best.norm());
  auto show = [&](const char* what, const RegistrationResult& r) {
    std::printf("%-14s err %.2f mm  E %.1f  F_last %.1f  data %.4f  start %s |code-best| %.2f shape-part %.2f\n", what,
                err(r.registered_in_scan_frame().V, truth.V), r.energy, r.stages.back().objective,
                r.stages.back().end_data, r.start_label.c_str(), (r.code - best).norm(),
                (r.code - best).tail(model.shape_dims()).norm());
    const Mesh reg = r.registered_in_scan_frame();
    const FitMetrics ft = fit_metrics(reg, truth);
    std::printf("   chamfer to truth surface %.2f mm (best's %.2f)\n", 1e3 * ft.chamfer, 1e3 * fit_metrics(Mesh{model.decode(best), model.faces()}, truth).chamfer);
    {
      Eigen::Matrix3d R; Eigen::Vector3d t;
      eval::kabsch(reg.V, truth.V, &R, &t);
      Vertices al = (reg.V * R.transpose()).rowwise() + t.transpose();
      std::printf("   after Kabsch onto truth: %.2f mm (shift %.1f mm, angle %.2f deg)\n", err(al, truth.V), 1e3 * t.norm(), std::acos(std::min(1.0, (R.trace() - 1) / 2)) * 57.3);
      Eigen::VectorXd shape_only = best; shape_only.tail(model.shape_dims()) = r.code.tail(model.shape_dims());
      Eigen::VectorXd pose_only = best; pose_only.head(model.pose_dims()) = r.code.head(model.pose_dims());
      std::printf("   best with reg's shape: %.2f mm; best with reg's pose: %.2f mm\n", err(model.decode(shape_only), truth.V), err(model.decode(pose_only), truth.V));
      const Vertices regm = model.decode(r.code);
      std::printf("   decode(code) in model frame vs truth: %.2f mm\n", err(regm, truth.V));
    }
    for (auto& st : r.stages) std::printf("   sigma %.3f F %.1f E %.1f data %.4f it %d\n", st.sigma, st.objective, st.energy, st.end_data, st.iterations);
  };
  show("default", register_scan(model, scan, ro, &ctx));
  RegistrationOptions to = ro;
  BasinCandidate tc;
  tc.label = "truth's projection";
  tc.code = best;
  to.offered_starts = {tc};
  to.starts = 0;
  to.refine_alignment = false;
  show("truth start", register_scan(model, scan, to, &ctx));
}
