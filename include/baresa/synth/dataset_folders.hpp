#pragma once
// Synthetic data sets with ground truth, each written into a folder with a manifest.json that
// lists every file (itself last), the body, the seed and what each file holds (docs/synth.md;
// the CLI's `baresa synth sequences | identities | scans | export`):
//  * sequences: identities (shape coefficients drawn from the seed) performing motions:
//    idNNN/MOTION/frame_FFFF.EXT with rotations.npy, root.npy, joints.npy; template, shapes.npy
//  * identities: identities in one pose: identity_NNN.EXT, shapes.npy, joints.npy
//  * scans: shaped bodies in random motion frames, each scanned (scan/scan.hpp) or taken on a
//    bound topology: scan_NNN.EXT with its ground-truth registration and correspondences
//  * export: the body model and its motions in the MakeHuman format
// A seed reproduces every file bit for bit. Each function writes into `dir`, an existing
// empty folder (an OutputFolder's staging folder: the caller puts it in place), checks its
// options before writing anything and returns the manifest's summary.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace baresa::synth {

struct DatasetOptions {
  std::string body = "mannequin";  // "mannequin" (built in) or a MakeHuman-format folder
  bool lowres = false;             // MakeHuman: meshes on template_low's connectivity
  int resolution = 2500;           // mannequin vertices
  std::uint64_t seed = 0;
  std::string format = "ply";  // mesh files: ply | obj
};

struct SequenceSetOptions {
  int count = 1;                // identities
  std::string motions = "all";  // all | train | test | none | a,b,... (BodySource::motion_selection)
  int random_motions = 0;       // random motions within the joint limits (MakeHuman bodies)
  double fps = 60.0;
  int frames = 0;  // frames per motion (0: the motion's own length)
};

struct IdentitySetOptions {
  int count = 1;
  std::string pose = "rest";  // "rest" or "MOTION[:FRAME]"
};

struct ScanSetOptions {
  int count = 1;
  std::string motions = "all";
  double noise_mm = 0.0;  // Gaussian noise along normals, millimetres
  int holes = 0;
  double hole_radius = 0.05;
  bool partial = false;
  int cameras = 4;
  double voxel = 0.01;
  std::string topology;  // "": iso-surface re-meshing; else a bound topology of the body folder
};

struct ExportOptions {
  std::string motions = "all";
  double fps = 60.0;
  int frames = 0;
};

struct DatasetSummary {
  std::vector<std::string> files;  // every file written, relative to dir, manifest.json last
  nlohmann::json summary;          // {"command", "count" or "motions", ...}: what was made
};

// The option ranges the writers below refuse before any work, as an InputError "synth: NAME
// must be ..., got V" (core/option_range.hpp): the mannequin's resolution 500..100000; count
// 1..100000 (identities, scans); random_motions 0..100000; fps > 0; frames 0..1000000 (0: the
// motion's own length); noise_mm >= 0; holes 0..max_scan_holes; hole_radius and voxel > 0;
// cameras 1..64.
void check_dataset_options(const DatasetOptions& body);
void check_sequence_set_options(const SequenceSetOptions& options);
void check_identity_set_options(const IdentitySetOptions& options);
void check_scan_set_options(const ScanSetOptions& options);
void check_export_options(const ExportOptions& options);

DatasetSummary write_sequence_set(const std::string& dir, const DatasetOptions& body, const SequenceSetOptions& options);
DatasetSummary write_identity_set(const std::string& dir, const DatasetOptions& body, const IdentitySetOptions& options);
DatasetSummary write_scan_set(const std::string& dir, const DatasetOptions& body, const ScanSetOptions& options);
DatasetSummary write_makehuman_export(const std::string& dir, const DatasetOptions& body, const ExportOptions& options);

// The bound topologies of a MakeHuman-format body folder: every "<prefix>.obj" beside a
// "<prefix>_binding_faces.npy", in the folder and in alt/, as "<prefix>" ("alt/male_generic").
std::vector<std::string> bound_topologies(const std::string& dir);

}  // namespace baresa::synth
