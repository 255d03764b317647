// baresa model info | import: inspect model folders, wrap bases made elsewhere.
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/model_import.hpp>
#include <baresa/core/output_folder.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

int run_info(Args& args, const CommonOptions& common) {
  const auto pos = args.positionals();
  args.finish();
  if (pos.size() != 1) throw UsageError("model info: expected one MODEL folder (see --help)");
  const LatentModel m = LatentModel::load(pos[0]);
  const H2Parameters& p = m.metric();
  const json info = model_info_json(m, pos[0]);
  const json& prov = info["provenance"];
  if (common.json) {
    std::cout << info.dump(2) << "\n";
    return 0;
  }
  std::printf("%s\n", pos[0].c_str());
  std::printf("  template            %lld vertices, %lld faces\n", static_cast<long long>(m.num_vertices()),
              static_cast<long long>(m.faces().rows()));
  std::printf("  code                %d pose + %d shape = %d\n", m.pose_dims(), m.shape_dims(), m.code_size());
  std::printf("  fingerprint         %s\n", m.fingerprint().c_str());
  std::printf("  metric              a0=%g a1=%g b1=%g c1=%g d1=%g a2=%g\n", p.a0, p.a1, p.b1, p.c1, p.d1, p.a2);
  if (!m.pose_explained_variance.empty())
    std::printf("  pose explained      %.6f (first %.4f)\n", total_explained_variance(m.pose_explained_variance), m.pose_explained_variance[0]);
  if (!m.shape_explained_variance.empty())
    std::printf("  shape explained     %.6f (first %.4f)\n", total_explained_variance(m.shape_explained_variance), m.shape_explained_variance[0]);
  for (const auto& n : m.notes) std::printf("  note                %s\n", n.c_str());
  if (prov.is_object()) {
    if (prov.contains("command")) std::printf("  command             %s\n", prov["command"].dump().c_str());
    if (prov.contains("date")) std::printf("  date                %s\n", prov["date"].dump().c_str());
  }
  return 0;
}

int run_import(Args& args, const CommonOptions& common) {
  const std::string tmpl_path = args.required("--template");
  const auto pose = args.option("--pose");
  const auto shape = args.option("--shape");
  const std::string out = args.required("--out");
  const auto params = args.option("--params");
  const bool overwrite = args.flag("--overwrite");
  args.finish();
  if (!pose && !shape) throw UsageError("model import: give --pose P.npy and/or --shape S.npy");
  OutputFolder folder(out, overwrite, "--overwrite");
  const LatentModel m = import_latent_model({tmpl_path, pose, shape, params ? parse_h2_parameters(*params, "--params") : H2Parameters{}});
  m.save(folder.staging());
  folder.commit();
  if (common.json)
    std::cout << json{{"out", out},
                      {"pose_dims", m.pose_dims()},
                      {"shape_dims", m.shape_dims()},
                      {"vertices", m.num_vertices()},
                      {"fingerprint", m.fingerprint()}}
                     .dump(2)
              << "\n";
  else
    std::printf("wrote %s: %d pose + %d shape dimensions on %lld vertices\n", out.c_str(), m.pose_dims(),
                m.shape_dims(), static_cast<long long>(m.num_vertices()));
  return 0;
}

int run_model(Args& args) {
  std::string verb;
  for (const char* v : {"info", "import"})
    if (args.flag(v)) {
      if (!verb.empty()) throw UsageError("model: give one of info, import");
      verb = v;
    }
  if (verb.empty()) throw UsageError("model: expected info or import (see --help)");
  const CommonOptions common = common_options(args);
  return verb == "info" ? run_info(args, common) : run_import(args, common);
}

// --help: the "### baresa model" section of docs/commands.md.
const CommandRegistration reg({"model", "inspect a latent model folder, or make one from bases computed elsewhere", "", run_model});

}  // namespace
}  // namespace baresa::cli
