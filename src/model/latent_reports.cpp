#include <baresa/match/match_report.hpp>
#include <cmath>
#include <baresa/cl/compute_choice.hpp>
#include <baresa/h2/h2_json.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/scan/scan_view.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>

namespace baresa {

using nlohmann::json;

namespace {

json placement_json(const SimilarityTransform& g) {
  json R = json::array();
  for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
  return {{"rotation", R}, {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
          {"scale", g.scale}};
}

json placements_json(const std::vector<SimilarityTransform>& placements) {
  json out = json::array();
  for (const auto& g : placements) out.push_back(placement_json(g));
  return out;
}

json code_json(const Eigen::VectorXd& c) { return std::vector<double>(c.data(), c.data() + c.size()); }

void compute_keys(json& doc, const std::string& device, const ComputeOptions& compute) {
  doc["device"] = device;
  doc["backend"] = backend_key(compute);
  doc["precision"] = precision_key(compute);
}

// The registration's stages; the last stage repeated after the alignment refinement carries
// the same index.
json registration_stages_json(const RegistrationResult& r) {
  json stages = json::array();
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    json st = stage_report_json(r.stages[i]);
    st["role"] = static_cast<int>(i) == r.realigned_stage ? "repeat after the alignment refinement" : "schedule";
    stages.push_back(st);
  }
  return stages;
}

json starts_json(const RegistrationResult& r) {
  json starts = json::array();
  for (const auto& st : r.starts)
    starts.push_back({{"start", st.label}, {"heading_degrees", st.heading_degrees}, {"ranking", st.ranking},
                      {"objective", st.objective}, {"stage_objectives", st.stage_objectives}});
  return starts;
}

// The start that came second (null: none).
json runner_up_json(const RegistrationResult& r, const RegistrationOptions& options) {
  if (!r.runner_up) return nullptr;
  const auto& u = *r.runner_up;
  return {{"start", u.label},
          {"heading_degrees", u.heading_degrees},
          {"heading_difference_degrees", u.heading_difference},
          {"code_distance", u.code_distance},
          {"objective", u.objective},
          {"winner_objective", u.winner_objective},
          {"margin", u.margin},
          {"decision_margin", options.decision_margin},
          {"stage", u.stage},
          {"sigma", u.sigma}};
}

// The second search's registration (null: not run; RegistrationOptions::retry_unexplained).
json retry_json(const RegistrationResult& r) {
  if (!r.retry) return nullptr;
  const RegistrationRetry& t = *r.retry;
  return {{"bank", t.bank},
          {"start", t.label},
          {"heading_degrees", t.heading_degrees},
          {"objective", t.objective},
          {"winner_objective", t.winner_objective},
          {"unexplained_fraction", t.unexplained.fraction},
          {"winner_unexplained_fraction", t.winner_unexplained.fraction},
          {"taken", t.taken},
          {"seconds", t.seconds}};
}

// The global search (null: none ran).
json search_json(const RegistrationResult& r) {
  if (r.search.bank_size <= 0) return nullptr;
  json pairs = json::array();
  for (const auto& c : r.search.candidates)
    pairs.push_back({{"start", c.label}, {"heading_degrees", c.heading_degrees}, {"coarse", c.coarse},
                     {"rigid_fitted", c.rigid_fitted}, {"fitted", c.fitted}});
  return {{"bodies", r.search.bank_size}, {"headings", r.search.headings}, {"frames", r.search.frames},
          {"pose_fit_iterations", r.search.pose_fit_iterations}, {"sigma", r.search.sigma},
          {"kernel", "varifold"}, {"sum_method", "clustered"}, {"evaluations", r.search.evaluations},
          {"fitted", pairs}, {"kept", r.starts.size()}, {"seconds", r.search.seconds}};
}

// The vertex-space refinement, its fit measured against scan_m (the scan in the model's
// frame; null: none ran).
json refinement_json(const RegistrationResult& r, const RegistrationOptions& options, const Mesh& scan_m) {
  if (!r.refinement) return nullptr;
  const Mesh refined{r.refinement->vertices, r.faces};
  const FitMetrics rf = fit_metrics(refined, scan_m);
  const Eigen::VectorXd rd = distances_to_surface(refined.V, scan_m);
  json rstages = json::array();
  for (const auto& s : r.refinement->stages) rstages.push_back(stage_report_json(s));
  return {{"accepted", r.refinement->accepted}, {"reason", r.refinement->reason},
          {"metric", h2_parameters_json(r.refinement->metric)},
          {"latent_data", r.refinement->latent_data}, {"refined_data", r.refinement->refined_data},
          {"strain", r.refinement->strain}, {"max_strain", options.refine_max_strain},
          {"energy_from_latent", r.refinement->energy}, {"terms", h2_terms_json(r.refinement->terms)},
          {"varifold", rf.varifold}, {"sqrt_varifold", rf.sqrt_varifold}, {"chamfer", rf.chamfer},
          {"chamfer_squared", rf.chamfer_squared},
          {"mean_distance_to_scan", rd.size() ? rd.mean() : 0.0}, {"stages", rstages},
          {"seconds", r.refinement->seconds}};
}

// A single-view scan shows the side its camera saw: its fit measured against the faces of the
// registered body that camera sees (faces_seen_by_view with the camera's direction carried into
// the model frame), where the whole-body figures also charge the side the scan does not show
// (null for a whole scan).
json view_fit_json(const RegistrationResult& r, const Mesh& registered, const Mesh& scan_m) {
  if (!r.single_view) return nullptr;
  const Mesh seen{registered.V, faces_seen_by_view(registered, r.scan_to_model.rotation * r.view.toward)};
  const FitMetrics vf = fit_metrics(seen, scan_m);
  return {{"faces", seen.F.rows()},          {"varifold", vf.varifold}, {"sqrt_varifold", vf.sqrt_varifold},
          {"chamfer", vf.chamfer},           {"chamfer_squared", vf.chamfer_squared}};
}

// The pre-alignment (null: none ran).
json alignment_json(const RegistrationResult& r) {
  if (!r.alignment) return nullptr;
  const auto& g = r.scan_to_model;
  json R = json::array();
  for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
  return {{"scan_to_model_rotation", R},
          {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
          {"scale", g.scale},
          {"sigma", r.alignment->sigma},
          {"data_before", r.alignment->distance_before},
          {"data_after", r.alignment->distance_after},
          {"seconds", r.alignment_seconds}};
}

}  // namespace

std::string frame_label(const std::vector<SimilarityTransform>& placements) {
  for (const auto& g : placements)
    if (!is_identity(g)) return "inputs";
  return "model";
}

ComputeOptions shooting_compute(const std::string& device) {
  return choose_compute({Backend::OpenCL, Precision::Float64, device}, Fp64Fallback::Reference).compute;
}

json registration_report_json(const LatentModel& model, const RegistrationResult& r,
                              const RegistrationOptions& options, const LatentContext& context, const Mesh& scan) {
  // Every length in metres: the fit is measured in the model's frame (the scan mapped by
  // scan_to_model, its scale included), so a scan in millimetres reports the same Chamfer
  // distance as its copy in metres and σ = kFitSigma means metres.
  const Mesh scan_m{r.scan_to_model.apply(scan.V), scan.F};
  const Mesh registered{r.vertices.back(), r.faces};
  const FitMetrics fm = fit_metrics(registered, scan_m);
  const Eigen::VectorXd dist = distances_to_surface(registered.V, scan_m);
  const json stages = registration_stages_json(r);
  json doc;
  doc["model_fingerprint"] = model.fingerprint();
  doc["units"] = "metres";
  doc["metres_per_scan_unit"] = r.scan_to_model.scale;  // the scan's files keep the scan's units
  doc["code"] = code_json(r.code);
  doc["pose_dims"] = model.pose_dims();
  doc["shape_dims"] = model.shape_dims();
  doc["schedule"] = r.schedule_name;  // as run (the model's own unless one was given)
  doc["align"] = to_string(options.alignment);
  // How the scan covers the body (RegistrationOptions::view): a single-view scan was compared
  // with the faces its camera sees.
  doc["view"] = {{"mode", to_string(options.view)}, {"single", r.single_view}, {"openness", r.view.openness},
                 {"toward", {r.view.toward.x(), r.view.toward.y(), r.view.toward.z()}}};
  doc["points"] = r.path.size();
  doc["energy"] = r.energy;
  doc["code_prior_weight"] = r.code_prior_weight;
  doc["code_prior_stages"] = to_string(r.code_prior_stages);
  doc["terms"] = h2_terms_json(r.terms);
  doc["varifold"] = fm.varifold;
  doc["sqrt_varifold"] = fm.sqrt_varifold;
  doc["varifold_sigma"] = kFitSigma;
  doc["chamfer"] = fm.chamfer;
  doc["chamfer_squared"] = fm.chamfer_squared;
  doc["chamfer_samples"] = fm.samples;
  doc["mean_distance_to_scan"] = dist.size() ? dist.mean() : 0.0;
  doc["view_fit"] = view_fit_json(r, registered, scan_m);
  doc["unexplained"] = {{"distance", r.unexplained.distance}, {"fraction", r.unexplained.fraction},
                        {"samples", r.unexplained.samples}, {"warning_above", options.unexplained_warning}};
  doc["stages"] = stages;
  doc["start"] = r.start_label;
  doc["start_reason"] = r.start_reason;
  doc["starts"] = starts_json(r);
  doc["runner_up"] = runner_up_json(r, options);
  doc["retry"] = retry_json(r);
  doc["warnings"] = r.warnings;
  doc["search"] = search_json(r);
  doc["refinement"] = refinement_json(r, options, scan_m);
  doc["alignment"] = alignment_json(r);
  compute_keys(doc, r.device, context.compute);
  doc["seconds"] = r.seconds;
  return doc;
}

json interpolation_report_json(const LatentModel& model, const InterpolationResult& r,
                               const InterpolationOptions& o, const LatentContext& context) {
  json doc;
  doc["model_fingerprint"] = model.fingerprint();
  doc["units"] = "metres";
  doc["points"] = r.codes.size();
  doc["linear"] = o.linear;
  // The data term of scan ends as it ran (null without one).
  const bool data = r.data_term.lambda > 0;
  doc["sigma"] = data ? json(r.data_term.sigma) : json(nullptr);
  doc["lambda"] = data ? json(r.data_term.lambda) : json(nullptr);
  doc["data_kernel"] = data ? json(to_string(r.data_term.kernel)) : json(nullptr);
  doc["data_term_calibrated"] = data ? json(r.data_term.calibrated) : json(nullptr);
  doc["max_iterations"] = o.linear ? json(nullptr) : json(o.iterations);
  doc["energy"] = r.energy;
  doc["terms"] = h2_terms_json(r.terms);
  doc["straight_energy"] = r.straight_energy;
  // Frame k = placements[k] (model frame -> the scans' frame) applied to F(α_k).
  doc["frame"] = frame_label(r.placements);
  doc["placements"] = placements_json(r.placements);
  doc["data_start"] = r.start_data;
  doc["data_end"] = r.end_data;
  doc["iterations"] = r.iterations;
  doc["stop"] = r.stop_reason;
  compute_keys(doc, context.device, context.compute);
  doc["interpolation_seconds"] = r.seconds;
  return doc;
}

json shooting_report_json(const LatentModel& model, int steps, const ShootingResult* r, const ShootingOptions& options,
                          const H2Metric* metric, const ComputeOptions& compute,
                          const std::vector<SimilarityTransform>* placements) {
  json doc;
  doc["model_fingerprint"] = model.fingerprint();
  doc["method"] = r ? "bare-esa" : "linear";
  doc["steps"] = steps;
  doc["frames"] = r ? r->codes.size() : steps + 1;  // fewer when a step failed
  if (placements) {
    doc["frame"] = frame_label(*placements);
    doc["placements"] = placements_json(*placements);
  }
  // Whether every step converged; failure: why the path ends early (keep_partial).
  doc["converged"] = !r || r->converged();
  doc["failure"] = nullptr;
  if (r && r->failure)
    doc["failure"] = {{"step", r->failure->step}, {"kind", r->failure->kind},
                      {"input_fault", r->failure->input_fault}, {"message", r->failure->message},
                      {"residual", r->failure->residual}};
  if (!r || !metric) {
    doc["device"] = doc["backend"] = doc["precision"] = nullptr;
    return doc;
  }
  doc["substeps"] = options.substeps > 0 ? json(options.substeps) : json("automatic");
  doc["start_substeps"] = r->start_substeps;
  doc["jacobian"] = r->jacobian;
  doc["tolerance"] = options.tolerance;
  doc["max_iterations"] = options.max_iterations;
  compute_keys(doc, metric->device_description(), compute);
  json per_step = json::array();
  double total = 0;
  for (const auto& s : r->steps) {
    total += s.seconds;
    per_step.push_back({{"index", s.index},
                        {"residual", s.residual},
                        {"initial_residual", s.initial_residual},
                        {"momentum", s.scale},
                        {"relative_residual", s.relative_residual},
                        {"substeps", s.substeps},
                        {"refinements", s.refinements},
                        {"round_off_accepted", s.round_off},
                        {"iterations", s.iterations},
                        {"gradient_evaluations", s.evaluations},
                        {"jacobians", s.jacobians},
                        {"linear_iterations", s.linear_iterations},
                        {"step_length", s.step_length},
                        {"seconds", s.seconds}});
  }
  doc["shooting"] = per_step;
  doc["seconds_per_step"] = r->steps.empty() ? 0.0 : total / r->steps.size();
  return doc;
}

json transfer_report_json(const LatentModel& model, const PathCodes& codes, const Eigen::VectorXd& target_code) {
  json doc;
  doc["model_fingerprint"] = model.fingerprint();
  doc["frames"] = codes.size();
  doc["target_shape_code"] = code_json(model.shape_part(target_code));
  return doc;
}

json training_report_json(const LatentModel& model, const TrainingReport& rep, const TrainingOptions& options) {
  auto sum = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s;
  };
  json doc;
  doc["model_fingerprint"] = model.fingerprint();
  doc["units"] = "metres";
  doc["pose_dims"] = model.pose_dims();
  doc["shape_dims"] = model.shape_dims();
  doc["vertices"] = model.num_vertices();
  doc["pose_samples"] = rep.pose_samples;
  doc["pose_pairs_available"] = rep.pose_pairs;
  doc["pose_rank"] = rep.pose_rank;
  doc["shape_identities"] = rep.identities;
  doc["shape_rank"] = rep.shape_rank;
  doc["pose_explained"] = sum(model.pose_explained_variance);
  doc["shape_explained"] = sum(model.shape_explained_variance);
  doc["shape_variance_in_pose_span"] = rep.shape_variance_in_pose_span;
  doc["notes"] = model.notes;
  doc["pose_seconds"] = rep.pose_seconds;
  doc["shape_seconds"] = rep.shape_seconds;
  doc["geodesic_seconds"] = rep.geodesic_seconds;
  doc["metric"] = h2_parameters_json(model.metric());
  // How the metric was decided: "given", "chosen: <label>" or "kept (<why the choice was skipped>)".
  doc["metric_source"] = !rep.metric_choice ? std::string("given")
                         : rep.metric_choice->skipped.empty()
                             ? "chosen: " + rep.metric_choice->chosen.label
                             : "kept (" + rep.metric_choice->skipped + ")";
  // The device the geodesics ran on (the metric of the model on geodesic_compute; opening it
  // again reuses the context the training opened).
  doc["device"] =
      H2Metric(model.faces(), model.num_vertices(), model.metric(), options.geodesic_compute).device_description();
  doc["backend"] = backend_key(options.geodesic_compute);
  doc["precision"] = precision_key(options.geodesic_compute);
  return doc;
}

json model_info_json(const LatentModel& m, const std::string& path) {
  json prov = json::parse(m.provenance_json, nullptr, false);  // the text model.json holds
  if (prov.is_discarded()) prov = m.provenance_json;
  return {{"model", path},
          {"vertices", m.num_vertices()},
          {"faces", m.faces().rows()},
          {"pose_dims", m.pose_dims()},
          {"shape_dims", m.shape_dims()},
          {"code_size", m.code_size()},
          {"units", "metres"},
          {"fingerprint", m.fingerprint()},
          {"metric", h2_parameters_json(m.metric())},
          {"pose_explained_variance", m.pose_explained_variance},
          {"shape_explained_variance", m.shape_explained_variance},
          {"pose_explained", total_explained_variance(m.pose_explained_variance)},
          {"shape_explained", total_explained_variance(m.shape_explained_variance)},
          {"notes", m.notes},
          {"provenance", prov}};
}

}  // namespace baresa
