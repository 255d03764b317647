// baresa eval: the paper's Tables 1-4 reproduced on open data (eval/evaluation_run.hpp).
#include <baresa/core/error.hpp>
#include <baresa/eval/evaluation_run.hpp>
#include <baresa/eval/report.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

// The exit status of a run whose report was written but some of whose cells failed.
constexpr int kExitFailedCells = 3;

int run_eval(Args& args) {
  const CommonOptions common = common_options(args);
  if (const auto readme = args.option("--readme")) {
    // The README's results block from a report folder's report.json (no evaluation).
    const auto prefix = args.option("--figure-prefix");
    args.finish();
    std::cout << eval::readme_results_block_of_folder(*readme, prefix);
    return 0;
  }
  args.exclusive({"--quick", "--data"});
  const bool quick = args.flag("--quick");
  const bool overwrite = args.flag("--overwrite");
  const bool full_size = args.flag("--full-size");
  const auto data_dir = args.option("--data");
  const std::string out = args.required("--out");
  const auto model_dir = args.option("--model");
  // Ranges: eval::check_evaluation_run_options (run_evaluation checks them first).
  const int identities = args.int_value("--identities", 0);  // 0: the protocol's
  const long long samples = args.integer("--samples", 0);    // 0: the protocol's
  const int unseen = args.int_value("--unseen", -1);         // -1: the protocol's
  args.finish();
  if (!quick && !data_dir) throw UsageError("give --data DIR (MakeHuman format) or --quick");
  if (quick && full_size) throw UsageError("--full-size needs --data (the MakeHuman template)");
  eval::EvaluationRunOptions o;
  o.out = out;
  o.quick = quick;
  o.data = data_dir;
  o.full_size = full_size;
  o.model = model_dir;
  o.identities = identities;
  o.samples = samples;
  o.unseen = unseen;
  o.overwrite = overwrite;
  o.device = common.device;
  o.progress = !common.quiet;
  // o.command stays empty: the report records evaluation_command(o).
  const eval::EvaluationRunResult rep = eval::run_evaluation(o);
  const std::vector<std::string>& figures = rep.figures;
  const std::vector<std::string>& failed = rep.failed;
  if (common.json) {
    nlohmann::json j = {{"out", out},
                        {"report_md", out + "/report.md"},
                        {"report_json", out + "/report.json"},
                        {"figures", figures},
                        {"failed", failed},
                        {"missing", rep.missing},
                        {"stages", rep.stages},
                        {"cells_computed", rep.cells_computed},
                        {"cells_reused", rep.cells_reused},
                        {"seconds", rep.seconds},
                        {"device", rep.device}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << out << "/report.md\n" << out << "/report.json\n";
    for (const auto& f : figures) std::cout << out << "/" << f << "\n";
  }
  return failed.empty() ? 0 : kExitFailedCells;
}

// --help: the "### baresa eval" section of docs/commands.md.
const CommandRegistration reg({"eval", "reproduce the paper's Tables 1-4 on open data (report.md, report.json, figures)", "", run_eval});

}  // namespace
}  // namespace baresa::cli
