#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/core/utc_time.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

namespace baresa {

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// k distinct indices of [0, n) drawn uniformly (partial Fisher-Yates), sorted.
std::vector<long long> draw_distinct(long long n, long long k, DeterministicRandom& rng) {
  std::vector<long long> idx(static_cast<std::size_t>(n));
  for (long long i = 0; i < n; ++i) idx[i] = i;
  if (k < n)
    for (long long i = 0; i < k; ++i) {
      const long long j = i + static_cast<long long>(rng.below(static_cast<std::uint64_t>(n - i)));
      std::swap(idx[i], idx[j]);
    }
  idx.resize(static_cast<std::size_t>(std::min(n, k)));
  std::sort(idx.begin(), idx.end());
  return idx;
}

// Codes of training frames (at most max_codes, spread over every sequence; frames drawn by
// DeterministicRandom) as the model's start codes, their median |α|² as its energy scale, and
// the default registration schedule calibrated to that scale (registration.hpp).
void calibrate_registration(LatentModel& model, const SequenceSet& seqs, std::uint64_t seed, bool verbose,
                            int max_codes = 256) {
  const int ns = seqs.num_sequences();
  if (ns == 0 || model.code_size() == 0) return;
  const int per = std::max(1, (max_codes + ns - 1) / ns);
  DeterministicRandom rng(seed ^ 0x5eedc0de5ULL);
  std::vector<Eigen::VectorXd> codes;
  for (int s = 0; s < ns && static_cast<int>(codes.size()) < max_codes; ++s) {
    const int nf = seqs.num_frames(s);
    if (nf <= 0) continue;
    std::vector<int> which;
    for (int k = 0; k < per; ++k) which.push_back(static_cast<int>(rng.below(static_cast<std::uint64_t>(nf))));
    std::sort(which.begin(), which.end());
    which.erase(std::unique(which.begin(), which.end()), which.end());
    for (const Vertices& f : seqs.frames(s, which)) {
      if (f.rows() != model.num_vertices() || !f.allFinite()) continue;
      if (static_cast<int>(codes.size()) < max_codes) codes.push_back(model.encode(f));
    }
  }
  if (codes.empty()) return;
  model.start_codes.resize(static_cast<Eigen::Index>(codes.size()), model.code_size());
  std::vector<double> sq;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    model.start_codes.row(static_cast<Eigen::Index>(i)) = codes[i].transpose();
    sq.push_back(codes[i].squaredNorm());
  }
  std::nth_element(sq.begin(), sq.begin() + sq.size() / 2, sq.end());
  model.energy_scale = sq[sq.size() / 2];
  const double edge = mean_edge_length(model.template_mesh());
  model.registration_schedule_json = to_json(calibrated_registration_schedule(model.energy_scale, edge));
  model.code_prior_weight = calibrated_code_prior_weight(edge);
  if (verbose) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "train: registration: %zu start codes, energy scale %.4g (median |code|^2)",
                  codes.size(), model.energy_scale);
    progress(buf);
  }
}

std::string truncation_note(const char* what, int kept, int rank, int asked, int samples) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s basis truncated to the data's numerical rank %d (asked %d; %d samples)", what,
                rank, asked, samples);
  (void)kept;
  return buf;
}

}  // namespace

Eigen::MatrixXd frame_difference_samples(const SequenceSet& seqs, Eigen::Index nV, int max_samples,
                                         std::uint64_t seed, bool verbose, TrainingReport* report) {
  TrainingReport local;
  TrainingReport& rep = report ? *report : local;
  std::vector<long long> offset(seqs.num_sequences() + 1, 0);
  for (int s = 0; s < seqs.num_sequences(); ++s) offset[s + 1] = offset[s] + std::max(0, seqs.num_frames(s) - 1);
  const long long pairs = offset.back();
  if (pairs == 0) throw InputError(seqs.description() + ": no pair of consecutive frames to train a pose basis");
  DeterministicRandom rng(seed);
  const auto chosen = draw_distinct(pairs, max_samples, rng);
  rep.pose_pairs = pairs;
  rep.pose_samples = static_cast<int>(chosen.size());
  if (verbose)
    progress("train: pose: " + std::to_string(chosen.size()) + " of " + std::to_string(pairs) +
             " frame pairs from " + std::to_string(seqs.num_sequences()) + " sequences (" + seqs.description() + ")");
  Eigen::MatrixXd S(3 * nV, static_cast<Eigen::Index>(chosen.size()));
  std::size_t c = 0;
  const auto t0 = Clock::now();
  auto last = t0;
  for (int s = 0; s < seqs.num_sequences() && c < chosen.size(); ++s) {
    std::vector<int> starts;
    while (c + starts.size() < chosen.size() && chosen[c + starts.size()] < offset[s + 1])
      starts.push_back(static_cast<int>(chosen[c + starts.size()] - offset[s]));
    if (starts.empty()) continue;
    std::vector<int> which;
    for (int t : starts) {
      if (which.empty() || which.back() < t) which.push_back(t);
      which.push_back(t + 1);
    }
    const std::vector<Vertices> fr = seqs.frames(s, which);
    for (std::size_t k = 0; k < fr.size(); ++k)
      if (fr[k].rows() != nV || !fr[k].allFinite())
        throw InputError(seqs.description() + ": sequence " + seqs.name(s) + " frame " + std::to_string(which[k]) +
                         (fr[k].rows() != nV ? " has " + std::to_string(fr[k].rows()) + " vertices, the template has " +
                                                   std::to_string(nV)
                                             : std::string(" has non-finite coordinates")));
    for (int t : starts) {
      const auto a = std::lower_bound(which.begin(), which.end(), t) - which.begin();
      const Vertices d = fr[a + 1] - fr[a];
      S.col(static_cast<Eigen::Index>(c++)) = Eigen::Map<const Eigen::VectorXd>(d.data(), 3 * nV);
    }
    if (verbose && since(last) > 5) {
      last = Clock::now();
      char buf[120];
      std::snprintf(buf, sizeof buf, "train: pose: %zu/%zu samples drawn, %.0f s", c, chosen.size(), since(t0));
      progress(buf);
    }
  }
  return S;
}

Eigen::MatrixXd geodesic_velocities(const Mesh& tmpl, const std::vector<Vertices>& identities,
                                    const TrainingOptions& o, TrainingReport* report) {
  const auto ts = Clock::now();
  const Eigen::Index nV = tmpl.V.rows();
  auto gmetric = std::make_shared<const H2Metric>(tmpl.F, nV, o.metric, o.geodesic_compute);
  Eigen::MatrixXd U(3 * nV, static_cast<Eigen::Index>(identities.size()));
  TrainingReport local;
  TrainingReport& rep = report ? *report : local;
  rep.identities = static_cast<int>(identities.size());
  rep.geodesic_energies.clear();
  rep.straight_energies.clear();
  for (std::size_t i = 0; i < identities.size(); ++i) {
    if (identities[i].rows() != nV)
      throw InputError("train: identity " + std::to_string(i) + " has " + std::to_string(identities[i].rows()) +
                       " vertices, the template has " + std::to_string(nV));
    GeodesicOptions g = o.geodesic;
    g.label = "train: shape geodesic " + std::to_string(i + 1);
    const GeodesicResult gr = geodesic(gmetric, tmpl.V, identities[i], g);
    const double N = static_cast<double>(gr.path.size());
    const Vertices u = (N - 1) * (gr.path[1] - gr.path[0]);
    U.col(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::VectorXd>(u.data(), 3 * nV);
    rep.geodesic_energies.push_back(gr.energy);
    rep.straight_energies.push_back(gr.straight_energy);
    if (o.progress) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "train: shape: geodesic %zu/%zu: energy %.6g (straight %.6g), %d iterations, %.1f s",
                    i + 1, identities.size(), gr.energy, gr.straight_energy,
                    gr.levels.empty() ? 0 : gr.levels.back().solve.lbfgs.iterations, since(ts));
      progress(buf);
    }
  }
  rep.geodesic_seconds = since(ts);
  return U;
}

int default_max_samples(Eigen::Index num_vertices) {
  const double bytes = 1.5 * 1024.0 * 1024.0 * 1024.0;
  const double per = 3.0 * static_cast<double>(std::max<Eigen::Index>(num_vertices, 1)) * sizeof(double);
  return static_cast<int>(std::max(1.0, std::min(2000.0, bytes / per)));
}

void check_training_options(const TrainingOptions& o) {
  check_integer_range("train", "pose_dims", o.pose_dims, 0, 100000);
  check_integer_range("train", "shape_dims", o.shape_dims, 0, 100000);
  if (o.pose_dims == 0 && o.shape_dims == 0) throw InputError("train: asked for neither pose nor shape dimensions");
  check_integer_range("train", "max_samples", o.max_samples, 0, 100000000);
  check_integer_range("train", "geodesic.lbfgs.max_iterations", o.geodesic.lbfgs.max_iterations, 1, 100000);
  for (const int points : o.geodesic.points) check_integer_range("train", "geodesic.points", points, 2, 1000);
}

namespace {

void say(const TrainingOptions& o, const std::string& s) {
  if (o.progress) progress(s);
}

// Pose basis: the tangent PCA of frame differences under the chosen metric; sets P and its
// explained variance, adds a note when it has fewer dimensions than asked.
void pose_basis(const Mesh& tmpl, const SequenceSet& seqs, const H2Metric& metric, const TrainingOptions& o,
                TrainingReport& rep, std::vector<std::string>& notes, Eigen::MatrixXd& P,
                std::vector<double>& pose_ev) {
  const Eigen::Index nV = tmpl.V.rows();
  const auto tp = Clock::now();
  const int K = o.max_samples > 0 ? o.max_samples : default_max_samples(nV);
  Eigen::MatrixXd S = frame_difference_samples(seqs, nV, K, o.seed, o.progress, &rep);
  TangentPcaOptions po;
  po.max_dims = o.pose_dims;
  po.rank_tolerance = o.rank_tolerance;
  po.progress = o.progress;
  po.label = "train: pose";
  TangentPcaResult r = tangent_pca(metric, tmpl.V, std::move(S), po);
  P = std::move(r.basis);
  pose_ev = r.explained_variance;
  rep.pose_rank = r.rank;
  if (P.cols() < o.pose_dims) {
    notes.push_back(truncation_note("pose", static_cast<int>(P.cols()), r.rank, o.pose_dims, r.samples));
    say(o, "train: note: " + notes.back());
  }
  rep.pose_seconds = since(tp);
}

// Shape basis: the tangent PCA of the initial velocities of the geodesics q̄ -> identity
// (G-orthogonal to the pose basis P when asked); sets H and its explained variance, with notes.
void shape_basis(const Mesh& tmpl, const std::vector<Vertices>& identities, const H2Metric& metric,
                 const H2Parameters& chosen_metric, const TrainingOptions& o, const Eigen::MatrixXd& P,
                 TrainingReport& rep, std::vector<std::string>& notes, Eigen::MatrixXd& H,
                 std::vector<double>& shape_ev) {
  const auto ts = Clock::now();
  TrainingOptions go = o;
  go.metric = chosen_metric;
  Eigen::MatrixXd U = geodesic_velocities(tmpl, identities, go, &rep);
  rep.geodesic_seconds = since(ts);
  TangentPcaOptions so;
  so.max_dims = o.shape_dims;
  so.rank_tolerance = o.rank_tolerance;
  so.progress = o.progress;
  so.label = "train: shape";
  if (o.shape_orthogonal_to_pose && P.cols() > 0) so.orthogonal_to = &P;
  rep.shape_velocities = U;
  TangentPcaResult r = tangent_pca(metric, tmpl.V, std::move(U), so);
  H = std::move(r.basis);
  shape_ev = r.explained_variance;
  rep.shape_rank = r.rank;
  if (so.orthogonal_to) {
    rep.shape_variance_in_pose_span = r.projected_out / (r.projected_out + r.total_variance);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "shape basis made G-orthogonal to the pose basis (%.4f of the geodesic velocities' second "
                  "moment lay in the pose span)",
                  rep.shape_variance_in_pose_span);
    notes.push_back(buf);
    say(o, std::string("train: note: ") + buf);
  }
  if (H.cols() < o.shape_dims) {
    notes.push_back(truncation_note("shape", static_cast<int>(H.cols()), r.rank, o.shape_dims, r.samples));
    say(o, "train: note: " + notes.back());
  }
  rep.shape_seconds = since(ts);
}

// The caller's provenance (o.provenance_json, JSON text; a value that is not an object is kept
// as its "note").
json caller_provenance(const TrainingOptions& o) {
  json prov;
  try {
    prov = json::parse(o.provenance_json.empty() ? "{}" : o.provenance_json);
  } catch (const std::exception& e) {
    throw InputError(std::string("train: provenance is not JSON (") + e.what() + ")");
  }
  if (!prov.is_object()) prov = json{{"note", prov}};
  return prov;
}

// The trained model's provenance: the caller's (`prov`) with the data, seeds, metric choice and
// training figures; sets rep.total_seconds (the time since t0).
json training_provenance(json prov, const SequenceSet& seqs, const std::vector<Vertices>& identities,
                         const TrainingOptions& o, TrainingReport& rep, Clock::time_point t0) {
  if (!prov.contains("date")) prov["date"] = utc_timestamp();
  if (!prov.contains("data")) prov["data"] = json::object();
  prov["data"]["sequences"] = seqs.description();
  prov["data"]["shape_identity_meshes"] = identities.size();
  prov["seeds"]["sampling"] = o.seed;
  if (rep.metric_choice) prov["metric_choice"] = rep.metric_choice->json();
  rep.total_seconds = since(t0);
  prov["training"] = {{"pose_pairs_available", rep.pose_pairs},
                      {"pose_samples", rep.pose_samples},
                      {"pose_rank", rep.pose_rank},
                      {"shape_rank", rep.shape_rank},
                      {"shape_orthogonal_to_pose", o.shape_orthogonal_to_pose},
                      {"shape_variance_in_pose_span", rep.shape_variance_in_pose_span},
                      {"rank_tolerance", o.rank_tolerance},
                      {"geodesic_points", o.geodesic.points},
                      {"geodesic_max_iterations", o.geodesic.lbfgs.max_iterations},
                      {"geodesic_energies", rep.geodesic_energies},
                      {"seconds", rep.total_seconds}};
  return prov;
}

// train_latent_model with the caller's provenance as a value.
LatentModel train_with_provenance(const Mesh& tmpl, const SequenceSet& seqs, const std::vector<Vertices>& identities,
                                  const TrainingOptions& o, TrainingReport* report_out, const json& provenance) {
  const auto t0 = Clock::now();
  validate(tmpl, "training template");
  const Eigen::Index nV = tmpl.V.rows();
  check_training_options(o);
  if (o.shape_dims > 0 && identities.empty()) throw InputError("train: a shape basis needs identities");
  for (std::size_t i = 0; i < identities.size(); ++i)
    if (identities[i].rows() != nV)
      throw InputError("train: identity " + std::to_string(i) + " has " + std::to_string(identities[i].rows()) +
                       " vertices, the template has " + std::to_string(nV));
  TrainingReport rep;
  H2Parameters chosen_metric = o.metric;
  if (o.choose_metric) {
    MetricChoiceOptions mo = o.metric_choice;
    mo.progress = mo.progress && o.progress;
    rep.metric_choice = choose_metric(tmpl, seqs, identities, o.pose_dims, o.shape_dims, o.seed, mo);
    if (rep.metric_choice->skipped.empty()) chosen_metric = rep.metric_choice->chosen.params;
  }
  const H2Metric metric(tmpl.F, nV, chosen_metric, o.pca_compute);
  std::vector<std::string> notes;

  Eigen::MatrixXd P(3 * nV, 0);
  std::vector<double> pose_ev;
  if (o.pose_dims > 0) pose_basis(tmpl, seqs, metric, o, rep, notes, P, pose_ev);
  Eigen::MatrixXd H(3 * nV, 0);
  std::vector<double> shape_ev;
  if (o.shape_dims > 0) shape_basis(tmpl, identities, metric, chosen_metric, o, P, rep, notes, H, shape_ev);

  LatentModel model(tmpl, std::move(P), std::move(H), chosen_metric);
  calibrate_registration(model, seqs, o.seed, o.progress);
  model.pose_explained_variance = pose_ev;
  model.shape_explained_variance = shape_ev;
  model.notes = notes;
  model.provenance_json = training_provenance(provenance, seqs, identities, o, rep, t0).dump();
  if (report_out) *report_out = rep;
  return model;
}

}  // namespace

LatentModel train_latent_model(const Mesh& tmpl, const SequenceSet& seqs, const std::vector<Vertices>& identities,
                               const TrainingOptions& o, TrainingReport* report_out) {
  return train_with_provenance(tmpl, seqs, identities, o, report_out, caller_provenance(o));
}

LatentModel train_latent_model(const Mesh& tmpl, const std::vector<std::vector<Vertices>>& sequences,
                               const std::vector<Vertices>& identities, const TrainingOptions& options,
                               TrainingReport* report) {
  const InMemorySequences seqs(sequences);
  return train_latent_model(tmpl, seqs, identities, options, report);
}

Mesh body_template(const synth::BodySource& body) { return body.model.output_mesh(body.model.rest.V); }

void check_body_training_data(const std::string& body, const BodyTrainingData& data) {
  check_integer_range("train", "identities", data.identities, 1, 100000);
  check_integer_range("train", "random_motions", data.random_motions, 0, 100000);
  check_positive("train", "fps", data.fps);
  check_integer_range("train", "frames", data.frames, 0, 1000000);
  check_integer_range("train", "shape_identities", data.shape_identities, 0, 100000);
  synth::BodySource names;  // the motion names without the body's mesh
  names.spec = body;
  names.mannequin = body == "mannequin";
  if (data.random_motions > 0 && names.mannequin)
    throw InputError("train: random motions need a MakeHuman-format body folder (the pose sampler works on its cmu_mb "
                     "rig), not the mannequin");
  if (data.motions != "none") names.motion_selection(data.motions);
  else if (data.random_motions == 0) throw InputError("train: no motions (motions none) and no random motions");
}

LatentModel train_latent_model(const synth::BodySource& body, const BodyTrainingData& data,
                               const TrainingOptions& options, TrainingReport* report) {
  check_training_options(options);
  check_body_training_data(body.spec, data);
  const auto motions = data.motions == "none" ? std::vector<std::string>{} : body.motion_selection(data.motions);
  const Mesh tmpl = body_template(body);
  if (options.progress)
    progress("train: body " + body.spec + ": " + std::to_string(data.identities) + " identities (seed " +
             std::to_string(data.seed) + ") x " + std::to_string(motions.size()) + " motions (" + data.motions + ")" +
             (data.random_motions > 0 ? " + " + std::to_string(data.random_motions) + " random motions (seed " +
                                            std::to_string(data.motion_seed) + ")"
                                      : std::string()));
  std::vector<synth::Motion> all;
  for (const auto& m : motions) all.push_back(body.motion(m, data.fps, data.frames));
  std::vector<std::string> random_names;
  if (data.random_motions > 0) {
    const auto tr = Clock::now();
    const synth::PoseSampler sampler = synth::PoseSampler::open(body.spec);
    for (auto& m : sampler.motions(data.motion_seed, data.random_motions, data.fps)) {
      random_names.push_back(m.name);
      all.push_back(data.frames > 0 ? synth::resample(m, data.fps, data.frames) : std::move(m));
    }
    if (options.progress) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "train: %d random motions drawn in %.1f s", data.random_motions, since(tr));
      progress(buf);
    }
  }
  const BodySequences seqs(body, draw_shapes(body, data.identities, data.seed), std::move(all));
  std::vector<Vertices> ids;
  int nshape = 0;
  if (options.shape_dims > 0) {
    nshape = data.shape_identities > 0 ? data.shape_identities : std::max(data.identities, options.shape_dims);
    ids = body_identities(body, draw_shapes(body, nshape, data.shape_seed));
  }
  json prov = caller_provenance(options);
  prov["data"] = {{"body", body.spec},
                  {"model", body.model.name},
                  {"identities", data.identities},
                  {"motions", motions},
                  {"motion_selection", data.motions},
                  {"random_motions", data.random_motions},
                  {"random_motion_names", random_names},
                  {"fps", data.fps},
                  {"frames", data.frames},
                  {"shape_identities", nshape}};
  prov["seeds"] = {{"identities", data.seed}, {"shape_identities", data.shape_seed}, {"random_motions", data.motion_seed}};
  return train_with_provenance(tmpl, seqs, ids, options, report, prov);
}

}  // namespace baresa
