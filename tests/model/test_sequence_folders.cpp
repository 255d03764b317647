// register_sequence_folders: one sequence into the folder itself, several into DIR/<name>/ each,
// only the shard's, a sequence another process has claimed skipped.
#include <doctest/doctest.h>

#include <baresa/batch/batch.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/sequence_folder.hpp>
#include <baresa/scan/scan.hpp>
#include <filesystem>

#include "model/latent_fixtures.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace baresa;

TEST_CASE("register_sequence_folders: DIR/<name>/ per sequence, the shard's only, a claimed one skipped") {
  const std::string d = test::scratch_dir("sequence-folders");
  const LatentModel& model = test::fixture_model();
  ScanOptions scan;
  scan.voxel = 0.03;
  std::vector<std::string> inputs;
  for (const char* name : {"walk", "run", "jump"}) {  // one frame each
    const std::string seq = d + "/" + name;
    fs::create_directories(seq);
    write_mesh(seq + "/scan_000.ply", simulate_scan(model.decode_mesh(Eigen::VectorXd::Zero(model.code_size())), scan));
    inputs.push_back(seq);
  }
  SequenceOptions so;
  so.registration.schedule = parse_schedule(
      R"({"name": "tiny", "stages": [{"sigma": 0.1, "lambda": 1e2, "kernel": "varifold", "iterations": 2, "points": 2}]})",
      "tiny");
  so.registration.alignment = PreAlignment::None;
  so.registration.progress = so.progress = false;
  so.refine = false;
  SequenceFolderOptions fo;
  fo.png = false;
  const LatentContext context = make_latent_context(model, so.registration.h2_compute);
  const std::string out = d + "/out";

  std::string holder;
  fs::create_directories(out);
  auto claim = batch::Claim::acquire(out + "/jump.claim", &holder);
  REQUIRE(claim);
  // This process holds jump's claim; the run's own claim of it fails as another process's would.
  std::vector<std::string> heard;
  const auto runs = register_sequence_folders(model, context, inputs, out, batch::Shard{0, 1}, so, fo,
                                              [&](const SequenceRun& r) { heard.push_back(r.sequence); });
  REQUIRE(runs.size() == 3);
  CHECK(heard == inputs);
  CHECK(runs[0].out == out + "/walk");
  CHECK(runs[0].outcome.frames == 1);
  CHECK(fs::exists(out + "/walk/frame_0000/result.json"));
  CHECK(fs::exists(out + "/run/frame_0000/result.json"));
  CHECK(runs[2].claimed_by);
  CHECK_FALSE(fs::exists(out + "/jump"));

  // The second of two shards owns index 1 only; one sequence is written into the folder itself.
  const auto second = register_sequence_folders(model, context, inputs, d + "/shard", batch::Shard{1, 2}, so, fo);
  REQUIRE(second.size() == 1);
  CHECK(second[0].sequence == inputs[1]);
  const auto one = register_sequence_folders(model, context, {inputs[0]}, d + "/one", batch::Shard{0, 1}, so, fo);
  REQUIRE(one.size() == 1);
  CHECK(one[0].out == d + "/one");
  CHECK(fs::exists(d + "/one/frame_0000/result.json"));
  fs::remove_all(d);
}
