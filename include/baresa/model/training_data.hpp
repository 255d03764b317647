#pragma once
// Registered training data for latent models: motion sequences and identities, all in the
// template's connectivity. Sequences are read lazily, a few frames at a time, so training
// never holds a whole data set in memory:
//
//   InMemorySequences     vectors of vertex arrays given by the caller
//   open_sequence_folders folders written by `baresa synth sequences` (their manifest.json)
//   open_dfaust_hdf5      an HDF5 file in the layout of the Dynamic FAUST registrations: one
//                         dataset per "<subject>_<sequence>" of shape (V, 3, frames), float32
//                         (float64 read too), plus "faces" (F, 3) integers
//   BodySequences         shaped bodies performing motions, posed on demand (synth code)
//
// Sequences are ordered by name ("<identity>_<motion>"; for several folders, folder by folder),
// so the same data gives the same training samples whatever its container.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/synth/body_source.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace baresa {

class SequenceSet {
 public:
  virtual ~SequenceSet() = default;
  virtual int num_sequences() const = 0;
  virtual std::string name(int s) const = 0;
  virtual int num_frames(int s) const = 0;
  // Frames `which` (sorted, distinct, in range) of sequence s.
  virtual std::vector<Vertices> frames(int s, const std::vector<int>& which) const = 0;
  // One line for provenance ("folders: a, b", "hdf5: FILE", ...).
  virtual std::string description() const = 0;
};

class InMemorySequences final : public SequenceSet {
 public:
  // names: empty (then "seq0000", ...) or one per sequence.
  explicit InMemorySequences(std::vector<std::vector<Vertices>> sequences,
                             std::vector<std::string> names = {});
  int num_sequences() const override { return static_cast<int>(seqs_.size()); }
  std::string name(int s) const override { return names_.at(s); }
  int num_frames(int s) const override { return static_cast<int>(seqs_.at(s).size()); }
  std::vector<Vertices> frames(int s, const std::vector<int>& which) const override;
  std::string description() const override { return "in-memory sequences"; }

 private:
  std::vector<std::vector<Vertices>> seqs_;
  std::vector<std::string> names_;
};

// `baresa synth sequences` folders. Every mesh must have the template's connectivity (its
// vertex count is checked on opening against the manifest, faces when a frame is read).
// Throws InputError naming the file.
std::unique_ptr<SequenceSet> open_sequence_folders(const std::vector<std::string>& dirs,
                                                   const Mesh& template_mesh);
// The template a `synth sequences` folder holds (manifest "template").
Mesh read_sequence_folder_template(const std::string& dir);

// A `baresa synth identities` folder: its meshes in manifest order (each checked against the
// template's connectivity).
std::vector<Vertices> read_identity_folder(const std::string& dir, const Mesh& template_mesh);

// True when this build reads HDF5 files.
bool have_hdf5();
// DFAUST-layout file; every dataset's shape is checked against the template's vertex count
// (and "faces", when present, against the template's faces) before anything is read.
std::unique_ptr<SequenceSet> open_dfaust_hdf5(const std::string& path, const Mesh& template_mesh);

// Identities (shape coefficients) performing motions of a body, posed on demand; sequence
// "<idNNN>_<motion>" for every identity and motion, frames at the motion's rate.
class BodySequences final : public SequenceSet {
 public:
  BodySequences(const synth::BodySource& body, std::vector<Eigen::VectorXd> shapes,
                const std::vector<std::string>& motions, double fps = 60.0, int frames = 0);
  // The same with the motions given (e.g. the pose sampler's random motions beside the body's).
  BodySequences(const synth::BodySource& body, std::vector<Eigen::VectorXd> shapes,
                std::vector<synth::Motion> motions);
  int num_sequences() const override { return static_cast<int>(entries_.size()); }
  std::string name(int s) const override { return entries_.at(s).name; }
  int num_frames(int s) const override;
  std::vector<Vertices> frames(int s, const std::vector<int>& which) const override;
  std::string description() const override;

 private:
  struct Entry {
    std::string name;
    int identity, motion;
  };
  const synth::BodySource& body_;
  std::vector<Eigen::VectorXd> shapes_;
  std::vector<synth::Motion> motions_;
  std::vector<Entry> entries_;
  void index_entries();
};

// Template-connectivity positions of shaped bodies in the rest pose (the common pose of the
// shape basis) of `body`.
std::vector<Vertices> body_identities(const synth::BodySource& body, const std::vector<Eigen::VectorXd>& shapes);

// `count` shape coefficient vectors drawn with synth::sample_shape from DeterministicRandom(seed).
std::vector<Eigen::VectorXd> draw_shapes(const synth::BodySource& body, int count, std::uint64_t seed);

}  // namespace baresa
