#pragma once
// One evaluation run, as `baresa eval` does it (docs/evaluation.md): held-out data from the
// protocol's seeds, the latent model (given, or trained on the train split and kept in
// OUT/model), Tables 1-4, transfer and generation, then OUT/report.md, report.json and
// figures/. Every cell is kept in OUT/cells as it finishes, so a run that is killed and run
// again with the same inputs reuses the cells whose inputs are unchanged.
#include <optional>
#include <string>
#include <vector>

namespace baresa::eval {

struct EvaluationRunOptions {
  std::string out;                       // the report folder
  bool quick = false;                    // the built-in mannequin's short protocol
  std::optional<std::string> data;       // a MakeHuman-format folder: the full protocol
  bool full_size = false;                // with data: the full template, not template_low
  std::optional<std::string> model;      // a trained model folder (none: trained by the run)
  int identities = 0;                    // held-out identities (0: the protocol's)
  long long samples = 0;                 // surface samples per mesh (0: the protocol's)
  int unseen = -1;                       // scans in unseen poses (-1: the protocol's)
  // An existing OUT that holds anything but an evaluation's cells is refused unless
  // overwrite, which also discards stored cells.
  bool overwrite = false;
  std::string device;                    // OpenCL device spec ("" the default)
  bool progress = true;
  std::string command;                   // the command line the report records ("": evaluation_command)
};

// The option ranges run_evaluation refuses before any work, as an InputError "eval: NAME must
// be ..., got V" (core/option_range.hpp): identities 0..10000, samples 0..100000000 (0: the
// protocol's), unseen -1..1000 (-1: the protocol's).
void check_evaluation_run_options(const EvaluationRunOptions& options);

// The `baresa eval` command line that runs these options (the report's "Regenerate with"):
// only the options that differ from the protocol's, the device quoted, --out last.
std::string evaluation_command(const EvaluationRunOptions& options);

struct EvaluationRunResult {
  std::vector<std::string> figures;  // relative to OUT
  std::vector<std::string> failed;   // the cells that failed (the report lists them first)
  std::vector<std::string> missing;  // what the report could not fill
  std::vector<std::string> stages;   // one line per stage with its seconds and cells
  int cells_computed = 0;
  int cells_reused = 0;
  double seconds = 0.0;
  std::string device;
};

// Checks every input and OUT before any work; throws InputError naming what is wrong.
EvaluationRunResult run_evaluation(const EvaluationRunOptions& options);

// OUT is an evaluation's folder or can become one: OUT/cells is resumed; any other non-empty
// folder is refused unless `overwrite`, which empties it. Creates OUT.
void claim_evaluation_folder(const std::string& out, bool overwrite);

}  // namespace baresa::eval
