#pragma once
// The global search of a registration: which body and which heading the latent stages start
// from. A scan in a pose far from the template's A-pose, or turned away from it, has several
// basins; a local descent from the template finds the nearest, often a wrong pose or the body
// seen from behind. The search:
//
//   1. a pose bank: the template and the model's start codes (codes of training frames)
//      thinned by farthest-point sampling in the code metric (the bases are G-orthonormal at
//      the template, so |α − β| is the straight latent path's length), each with the mean
//      shape (the scan's shape is unknown; shape is fitted by the stages);
//   2. every bank body against the scan at every heading of a grid about the vertical (the
//      rotation about the model's up axis through the body's centroid, centroids matched),
//      ranked by D_σ/<T,T> at a coarse σ with clustered sums: cheap, and at σ ≈ 0.2 m a raised
//      arm, a bent trunk or a lifted leg already weighs;
//   3. the best distinct (body, heading) pairs (a pair within 45° of a better one with the same
//      body is a duplicate), and with the pose fit the best body at every grid heading, get a
//      continuous fit of the heading and translation (L-BFGS on the same objective, rotations
//      restricted to the vertical axis), then optionally of their pose code and motion together
//      (pose_fit_iterations), and are re-ranked;
//   4. the registration runs the first stages from the best `keep` of them and goes on from the
//      one whose objective is lowest at a finer σ (registration.cpp).
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/model/latent_model.hpp>
#include <string>
#include <vector>

namespace baresa {

struct PoseBankEntry {
  std::string label;    // "template" or "training code K"
  Eigen::VectorXd code;  // n + m entries, shape part zero
};

// The template and up to size − 1 start codes chosen by farthest-point sampling on their pose
// parts (deterministic: the first pick is the code farthest from the template).
std::vector<PoseBankEntry> pose_bank(const LatentModel& model, int size);

struct BasinSearchOptions {
  int bank = 64;          // bodies (0 or 1: the template only)
  int headings = 12;      // grid headings about the vertical (1: only the given frame)
  double sigma = 0.2;     // metres, varifold kernel, clustered sums
  int fits = 8;           // pairs given the continuous heading and translation fit
  int fit_iterations = 15;
  // After the heading and translation fit, L-BFGS iterations of a joint fit of the pair's pose
  // code and motion (0: none): D/<T,T> + pose_fit_prior · C(α) over α's pose part (shape
  // zero) and the motion, C the code prior (code_prior.hpp; none: w = 0). The candidate keeps
  // the fitted code and is ranked by its D/<T,T>.
  int pose_fit_iterations = 0;
  double pose_fit_prior = 1e-4;
  bool pose_fit_start = true;  // the candidate starts from the fitted code and motion (else only ranked by them)
  bool rotate = true;     // false: no heading search, translation fit only
  bool move = true;       // false: the scan stays where `frame` puts it (ranking only)
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();  // the model's vertical
  // A single-view scan's camera direction in the framed scan's coordinates (unit; zero: the
  // scan surrounds the body). Non-zero: each body at each heading is compared by the faces that
  // camera sees of it (faces_seen_by_view, scan/scan_view.hpp), centroids of those faces matched.
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  ComputeOptions compute;
  bool progress = true;
};

struct BasinCandidate {
  std::string label;             // the bank body's
  Eigen::VectorXd code;
  SimilarityTransform scan_to_model;  // the scan as given onto the body (composed with the frame)
  double heading_degrees = 0.0;  // turn about the vertical relative to the given frame
  double coarse = 0.0;           // D/<T,T> at the grid heading
  double fitted = 0.0;           // after the continuous fit (and the pose fit, when asked)
  double rigid_fitted = 0.0;     // after the heading and translation fit alone
};

struct BasinSearchResult {
  std::vector<BasinCandidate> candidates;  // fitted pairs, best (lowest fitted) first
  int bank_size = 0;
  int headings = 0;
  int frames = 1;               // frames searched (2: the pre-alignment's and the upright one)
  int pose_fit_iterations = 0;  // the pose fit's iterations per pair (0: none ran)
  int evaluations = 0;
  double sigma = 0.0;
  double seconds = 0.0;
};

// The turn about `up` (unit) of rotation R, in degrees (−180, 180]: the angle of R's action on a
// horizontal direction.
double heading_about(const Eigen::Matrix3d& R, const Eigen::Vector3d& up);

// The kernel the search ranks with: the varifold at options.sigma, clustered sums with cells of
// σ/4, on options.compute.
VarifoldOptions search_kernel_options(const BasinSearchOptions& options);

// `frame` maps the scan into the model's frame up to the heading (its vertical along `up`).
BasinSearchResult search_basin(const LatentModel& model, const Mesh& scan, const SimilarityTransform& frame,
                               const BasinSearchOptions& options);

}  // namespace baresa
