// One contract for every latent command: units, checks before work, leftovers, reused
// folders, rank-deficient models, batch summaries, option grammar, one name per concept, JSON
// keys. Each test is named for the behaviour it checks.
// A one-stage, three-iteration schedule keeps every retrieval short.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/scan/scan.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "model/latent_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Contract {
  std::string dir, model, other_model, schedule, scan, scan_mm, a, b;
};

Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor> row(const Eigen::VectorXd& c) { return c.transpose(); }

// The fixture model saved, a second model (another basis scale: another fingerprint), a tiny
// schedule, one coarse scan in metres and the same scan in millimetres, two code files.
const Contract& contract() {
  static const Contract c = [] {
    Contract c;
    c.dir = test::scratch_dir("cli-contract");
    c.model = test::save_fixture_model(c.dir);
    const LatentModel& m = test::fixture_model();
    c.other_model = c.dir + "/other_model";
    LatentModel(m.template_mesh(), 1.5 * m.pose_basis(), m.shape_basis(), m.metric()).save(c.other_model);
    c.schedule = test::write_tiny_schedule(c.dir);
    Eigen::VectorXd code = Eigen::VectorXd::Zero(m.code_size());
    code[0] = 0.3;
    code[m.pose_dims()] = 0.2;
    ScanOptions so;
    so.voxel = 0.03;
    const Mesh scan = simulate_scan(m.decode_mesh(code), so);
    c.scan = c.dir + "/scan.ply";
    write_mesh(c.scan, scan);
    c.scan_mm = c.dir + "/scan_mm.ply";
    write_mesh(c.scan_mm, Mesh{1000.0 * scan.V, scan.F});
    c.a = c.dir + "/a.npy";
    c.b = c.dir + "/b.npy";
    write_npy(c.a, row(Eigen::VectorXd::Zero(m.code_size())));
    write_npy(c.b, row(code));
    return c;
  }();
  return c;
}

std::string q(const std::string& s) { return "'" + s + "'"; }
std::string fast() { return " --schedule " + q(contract().schedule) + " --align none --points 3 --no-png "; }
int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Each (command, part of its message) of `cases` refused: exit 2, a message holding the part
// (in one line when `one_line`).
void check_refused(const std::vector<std::pair<std::string, std::string>>& cases, bool one_line) {
  for (const auto& [cmd, message] : cases) {
    const auto r = test::run_cli(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(message) != std::string::npos);
    if (one_line) CHECK(lines(r.err) == 1);
  }
}
json read_json(const std::string& p) { return json::parse(test::read_file(p)); }
// Nothing at `path`, and no hidden staging folder beside it.
bool nothing_left(const std::string& path) {
  if (fs::exists(path)) return false;
  const fs::path parent = fs::path(path).parent_path();
  if (!fs::exists(parent)) return true;
  for (const auto& e : fs::directory_iterator(parent))
    if (e.path().filename().string().rfind("." + fs::path(path).filename().string() + ".partial", 0) == 0) return false;
  return true;
}

}  // namespace

TEST_CASE("units: a scan in millimetres is refused by the library and by every latent command") {
  const Contract& c = contract();
  const LatentModel& m = test::fixture_model();
  const Mesh scan = read_mesh(c.scan), mm = read_mesh(c.scan_mm);
  CHECK(scan_scale_ratio(scan, m) == doctest::Approx(scan_scale_ratio(mm, m) / 1000).epsilon(1e-9));
  CHECK_NOTHROW(check_scan_units(scan, m, PreAlignment::Rigid, "scan"));
  CHECK_THROWS_WITH_AS(check_scan_units(mm, m, PreAlignment::Rigid, "s.ply"), doctest::Contains("millimetres?"),
                       InputError);
  CHECK_THROWS_WITH_AS(check_scan_units(Mesh{100.0 * scan.V, scan.F}, m, PreAlignment::None, "s"),
                       doctest::Contains("centimetres?"), InputError);
  CHECK_NOTHROW(check_scan_units(mm, m, PreAlignment::Similarity, "s"));  // similarity fits the scale
  // register_scan itself refuses it (every caller: CLI, Python, eval).
  RegistrationOptions ro;
  ro.schedule = load_latent_schedule(c.schedule);
  ro.alignment = PreAlignment::None;
  ro.progress = false;
  CHECK_THROWS_WITH_AS(register_scan(m, mm, ro), doctest::Contains("millimetres?"), InputError);

  const std::string out = c.dir + "/units";
  const std::vector<std::string> commands = {
      "register " + q(c.model) + " " + q(c.scan_mm) + " --out " + q(out) + fast(),
      "interpolate " + q(c.model) + " " + q(c.scan_mm) + " " + q(c.b) + " --out " + q(out) + " --schedule " +
          q(c.schedule) + " --no-png",
      "extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.scan_mm) + " --out " + q(out) + " --schedule " +
          q(c.schedule) + " --no-png"};
  for (const auto& cmd : commands) {
    const auto r = test::run_cli(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);  // refused before any progress line
    CHECK(r.err.find("millimetres?") != std::string::npos);
    CHECK(nothing_left(out));
  }
  write_npy(c.dir + "/motion.npy", row(Eigen::VectorXd::Zero(m.code_size())));
  const auto t = test::run_cli("transfer " + q(c.model) + " --motion " + q(c.dir + "/motion.npy") + " --target " +
                               q(c.scan_mm) + " --out " + q(out));
  CHECK(t.code == 2);
  CHECK(t.err.find("millimetres?") != std::string::npos);
  CHECK(nothing_left(out));
}

TEST_CASE("checks before work: unwritable outputs, a missing model, an unknown motion") {
  const Contract& c = contract();
  const std::vector<std::string> commands = {
      "register " + q(c.model) + " " + q(c.scan) + " --out /proc/baresa-x" + fast(),
      "interpolate " + q(c.model) + " " + q(c.scan) + " " + q(c.b) + " --out /proc/baresa-x" + fast(),
      "extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --out /proc/baresa-x",
      "generate " + q(c.model) + " --fit " + q(c.b) + " --out /proc/baresa-x",
      "train --body mannequin --identities 2 --resolution 800 --out /proc/baresa-x",
      "train --body mannequin --identities 2 --resolution 800 --motions bogus --out " + q(c.dir + "/never"),
      "eval --quick --model " + q(c.dir + "/nosuch") + " --out " + q(c.dir + "/never"),
      "eval --quick --out /proc/baresa-x",
      "compare " + q(c.scan) + " " + q(c.scan) + " --errors-ply /proc/baresa-x.ply",
      "demo --schedule bogus --out " + q(c.dir + "/never")};
  for (const auto& cmd : commands) {
    const auto r = test::run_cli(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);  // no body building, training, retrieval or sampling came first
    CHECK(r.err.find("baresa") != std::string::npos);
  }
  CHECK(nothing_left(c.dir + "/never"));
}

TEST_CASE("leftovers: a run that fails after it started leaves nothing, parents included") {
  const Contract& c = contract();
  // --device that matches nothing fails when the device is first opened, after the output
  // folder was claimed; nested parents the run had to create go too.
  const std::string out = c.dir + "/left/over/out", motion = c.dir + "/motion3";
  fs::create_directories(motion);
  fs::copy_file(c.scan, motion + "/f0.ply", fs::copy_options::overwrite_existing);
  const std::vector<std::string> commands = {
      "register " + q(c.model) + " " + q(c.scan) + " --out " + q(out) + fast() + " --device no-such-device",
      "transfer " + q(c.model) + " --motion " + q(motion) + " --target " + q(c.scan) + " --out " + q(out) +
          fast() + " --device no-such-device",
      "demo --resolution 800 --direct-bases --out " + q(out) + " --device no-such-device"};
  for (const auto& cmd : commands) {
    const auto r = test::run_cli(cmd);
    INFO(cmd << "\n" << r.err);
    CHECK(r.code != 0);
    CHECK_FALSE(fs::exists(c.dir + "/left"));
  }
}

TEST_CASE("reused folders: a non-empty --out is refused unless --overwrite, which replaces it") {
  const Contract& c = contract();
  const std::string out = c.dir + "/reuse";
  const std::string base = "interpolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --max-iterations 2 --no-png -q --out " + q(out);
  REQUIRE(test::run_cli(base + " --points 4").code == 0);
  CHECK(fs::exists(out + "/frame_003.obj"));
  const auto again = test::run_cli(base + " --points 3");
  CHECK(again.code == 2);
  CHECK(again.err.find("not empty") != std::string::npos);
  CHECK(fs::exists(out + "/frame_003.obj"));  // untouched
  REQUIRE(test::run_cli(base + " --points 3 --overwrite").code == 0);
  CHECK_FALSE(fs::exists(out + "/frame_003.obj"));  // no stale frame beside the new ones
  CHECK(read_json(out + "/result.json")["points"] == 3);
  CHECK(nothing_left(c.dir + "/reuse-never"));

  // A model folder is never silently replaced (train and model import).
  const std::string pose = c.dir + "/pose.npy";
  write_npy(pose, basis_to_npy(test::fixture_model().pose_basis()));
  const std::string import = "model import --template " + q(c.model + "/template.obj") + " --pose " + q(pose) +
                             " --out " + q(c.model) + " -q";
  const auto imp = test::run_cli(import);
  CHECK(imp.code == 2);
  CHECK(imp.err.find("not empty") != std::string::npos);
  CHECK(test::run_cli("train --body mannequin --identities 2 --resolution 800 --out " + q(c.model) + " -q").code == 2);
  CHECK(LatentModel::load(c.model).fingerprint() == test::fixture_model().fingerprint());

  // A batch folder records its model: another model is refused, the same one resumes.
  const std::string batch = c.dir + "/batch";
  fs::create_directories(c.dir + "/scans");
  fs::copy_file(c.scan, c.dir + "/scans/s1.ply", fs::copy_options::overwrite_existing);
  REQUIRE(test::run_cli("register " + q(c.model) + " " + q(c.dir + "/scans") + " --out " + q(batch) + fast()).code == 0);
  CHECK(read_json(batch + "/batch.json")["fingerprint"] == test::fixture_model().fingerprint());
  const auto other = test::run_cli("register " + q(c.other_model) + " " + q(c.dir + "/scans") + " --out " + q(batch) + fast());
  CHECK(other.code == 2);
  CHECK(other.err.find("another model") != std::string::npos);
  const auto same = test::run_cli("register " + q(c.model) + " " + q(c.dir + "/scans") + " --out " + q(batch) + fast());
  CHECK(same.code == 0);
  CHECK(same.out.find("s1: skipped (finished)") != std::string::npos);
  // A folder with other content is not taken for a batch.
  const auto foreign = test::run_cli("register " + q(c.model) + " " + q(c.dir + "/scans") + " --out " + q(c.dir) + fast());
  CHECK(foreign.code == 2);
  CHECK(foreign.err.find("not a batch folder") != std::string::npos);
}

TEST_CASE("rank-deficient models are refused at import and load, not at the first solve") {
  const Contract& c = contract();
  const LatentModel& m = test::fixture_model();
  const std::string zero = c.dir + "/zero.npy", twice = c.dir + "/twice.npy", small = c.dir + "/small_i32.npy";
  write_npy(zero, basis_to_npy(Eigen::MatrixXd::Zero(m.pose_basis().rows(), 3)));
  Eigen::MatrixXd dep(m.pose_basis().rows(), 3);
  dep << m.pose_basis().col(0), m.pose_basis().col(1), m.pose_basis().col(0) - 2 * m.pose_basis().col(1);
  write_npy(twice, basis_to_npy(dep));
  // An int32 copy of a basis of small numbers: every entry rounds to 0.
  {
    NpyArray a = basis_to_npy(m.pose_basis().leftCols(2));
    std::ofstream f(small, std::ios::binary);
    std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (" + std::to_string(a.shape[0]) + ", " +
                         std::to_string(a.shape[1]) + ", 3), }";
    while ((10 + header.size() + 1) % 64) header += ' ';
    header += '\n';
    f.write("\x93NUMPY\x01\x00", 8);
    const unsigned short len = static_cast<unsigned short>(header.size());
    f.write(reinterpret_cast<const char*>(&len), 2);
    f << header;
    for (double v : a.data) {
      const std::int32_t i = static_cast<std::int32_t>(v);
      f.write(reinterpret_cast<const char*>(&i), 4);
    }
  }
  for (const auto& [file, message] : std::vector<std::pair<std::string, std::string>>{
           {zero, "is zero"}, {twice, "linearly dependent"}, {small, "is zero"}}) {
    const std::string out = c.dir + "/imported";
    const auto r = test::run_cli("model import --template " + q(c.model + "/template.obj") + " --pose " + q(file) +
                                 " --out " + q(out));
    INFO(file << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(message) != std::string::npos);
    CHECK(lines(r.err) == 1);
    CHECK(nothing_left(out));
  }
  CHECK_THROWS_WITH_AS(LatentModel(m.template_mesh(), dep, Eigen::MatrixXd()), doctest::Contains("numerical rank 2"),
                       InputError);
  // A model folder edited afterwards is refused by load (and so by every command).
  const std::string edited = c.dir + "/edited";
  m.save(edited);
  write_npy(edited + "/shape_basis.npy", basis_to_npy(Eigen::MatrixXd::Zero(m.shape_basis().rows(), m.shape_dims())));
  CHECK_THROWS_WITH_AS(LatentModel::load(edited), doctest::Contains("zero"), InputError);
  const auto r = test::run_cli("register " + q(edited) + " " + q(c.scan) + " --out " + q(c.dir + "/never5") + fast());
  CHECK(r.code == 2);
  CHECK(r.err.find("internal error") == std::string::npos);
}

TEST_CASE("model folders written before the schedule keys were renamed load with the same schedule") {
  const Contract& c = contract();
  LatentModel m = test::fixture_model();
  const Schedule body = builtin_schedule(builtin_schedule_names().front());
  m.registration_schedule_json = to_json(body);
  const std::string dir = c.dir + "/old_keys";
  m.save(dir);
  // Rewrite the stored schedule with the old stage keys ("steps", "method").
  json j = read_json(dir + "/model.json");
  int renamed = 0;
  for (json& st : j["schedules"]["register"]["stages"]) {
    st["steps"] = st["points"];
    st.erase("points");
    if (st.contains("sum_method")) {
      st["method"] = st["sum_method"];
      st.erase("sum_method");
      ++renamed;
    }
  }
  REQUIRE(renamed > 0);
  std::ofstream(dir + "/model.json") << j.dump(2);
  const LatentModel back = LatentModel::load(dir);
  const Schedule read = parse_schedule(back.registration_schedule_json, "reloaded");
  REQUIRE(read.stages.size() == body.stages.size());
  for (std::size_t i = 0; i < body.stages.size(); ++i) {
    CHECK(read.stages[i].points == body.stages[i].points);
    CHECK(read.stages[i].sum_method == body.stages[i].sum_method);
    CHECK(read.stages[i].sigma == body.stages[i].sigma);
  }
  // A schedule file written by hand with an old key is refused with the new name.
  std::ofstream(c.dir + "/old_schedule.json") << j["schedules"]["register"].dump();
  CHECK_THROWS_WITH_AS(load_schedule(c.dir + "/old_schedule.json"), doctest::Contains("is now"), InputError);
}

TEST_CASE("batch summaries: failed rows say why; a message names its path once") {
  const Contract& c = contract();
  const std::string scans = c.dir + "/mixed", out = c.dir + "/mixed_out";
  fs::create_directories(scans);
  fs::copy_file(c.scan, scans + "/good.ply", fs::copy_options::overwrite_existing);
  std::ofstream(scans + "/empty.obj") << "# nothing\n";
  const auto r = test::run_cli("register " + q(c.model) + " " + q(scans) + " --out " + q(out) + fast() + " -q");
  CHECK(r.code == 2);
  const std::string path = scans + "/empty.obj";
  REQUIRE(r.err.find(path) != std::string::npos);
  CHECK(r.err.find(path, r.err.find(path) + 1) == std::string::npos);  // once
  const json summary = read_json(out + "/summary.json");
  CHECK(summary["done"] == 1);
  CHECK(summary["failed"] == 1);
  bool seen = false;
  for (const auto& row : summary["rows"])
    if (row["name"] == "empty") {
      seen = true;
      CHECK(row["status"] == "failed");
      CHECK(row["reason"].get<std::string>().find("empty.obj") != std::string::npos);
    }
  CHECK(seen);
  CHECK(test::read_file(out + "/summary.csv").find("empty,") != std::string::npos);
  CHECK(test::read_file(out + "/summary.csv").find(",failed,") != std::string::npos);
  // The file is fixed: the next run retries it, and the failure record goes.
  fs::remove(scans + "/empty.obj");
  fs::copy_file(c.scan, scans + "/empty.ply");
  const auto again = test::run_cli("register " + q(c.model) + " " + q(scans) + " --out " + q(out) + fast() + " -q");
  CHECK(again.code == 0);
  CHECK_FALSE(fs::exists(out + "/empty.failed"));
  CHECK(read_json(out + "/summary.json")["failed"] == 0);
}

TEST_CASE("option grammar: every option is range-checked or refused where it does nothing") {
  const Contract& c = contract();
  const std::string never = q(c.dir + "/never7");
  const std::string interp = "interpolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --out " + never;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"eval --quick --data " + q(c.dir) + " --out " + never, "exclude each other"},
      {"eval --quick --samples -1 --out " + never, "eval: samples must be between 0 and 100000000, got -1"},
      {"eval --quick --identities -1 --out " + never, "eval: identities must be between 0 and 10000, got -1"},
      {"train --body mannequin --identities 2 --frames -1 --out " + never, "train: frames must be between 0 and 1000000, got -1"},
      {"train --body mannequin --identities 2 --frame-pairs -1 --out " + never,
       "train: max_samples must be between 0 and 100000000, got -1"},
      {"train --body mannequin --identities 2 --max-iterations 0 --out " + never,
       "train: geodesic.lbfgs.max_iterations must be between 1 and 100000, got 0"},
      {"train --sequences " + q(c.dir) + " --resolution 900 --out " + never, "--resolution applies to --body only"},
      // Ranges are the library's: its message names the option struct's field.
      {interp + " --max-iterations 0", "interpolation: iterations must be between 1 and 100000, got 0"},
      {interp + " --linear --max-iterations 5", "exclude each other"},
      {interp + " --points 1", "interpolation: points must be between 2 and 1000, got 1"},
      {interp + " --retrieval-points 1", "registration: points must be between 2 and 100, got 1"},
      {interp + " --points x", "--points: expected an integer, got 'x'"},
      {"compare " + q(c.scan) + " " + q(c.scan) + " --errors-ply " + q(c.dir + "/x.obj"), "PLY"},
      {"register " + q(c.model) + " " + q(c.scan) + " --out " + never + " --align sideways", "--align"},
      {"register " + q(c.model) + " " + q(c.scan) + " --out " + never + " --view half", "view: expected auto, whole or single, got 'half'"},
      {"extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --out " + never + " --steps 0", "shoot: K must be between 1 and 10000, got 0"},
      {"extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --out " + never + " --linear --tolerance 1",
       "exclude each other"},
      {"generate " + q(c.model) + " --fit " + q(c.b) + " --out " + never + " --count 0", "generate: count must be between 1 and 100000, got 0"}};
  check_refused(cases, true);
  CHECK(nothing_left(c.dir + "/never7"));
  CHECK_FALSE(fs::exists(c.dir + "/x.obj"));
  // interpolate's --points are its path's, the retrieval's are --retrieval-points (settable).
  const std::string out = c.dir + "/rp";
  const auto r = test::run_cli("interpolate " + q(c.model) + " " + q(c.scan) + " " + q(c.b) + " --points 3 --retrieval-points 2 --max-iterations 2 --schedule " +
                               q(c.schedule) + " --align none --no-png --json -q --out " + q(out));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(json::parse(r.out)["points"] == 3);
}

TEST_CASE("one name per concept: old spellings fail with the new one; schedules are one list") {
  const Contract& c = contract();
  const std::string cube = q(test::asset("cube_quads.obj")), never = q(c.dir + "/never8");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"match " + cube + " " + cube + " --out " + never + " --steps 3", "--steps is now --points"},
      {"match " + cube + " " + cube + " --out " + never + " --reference", "--backend reference"},
      {"register " + q(c.model) + " " + q(c.scan) + " --out " + never + " --no-truncate", "--dense"},
      {"interpolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --out " + never + " --iterations 3",
       "--max-iterations"},
      {"train --body mannequin --identities 2 --samples 10 --out " + never, "--frame-pairs"},
      {"train --body mannequin --identities 2 --geodesic-iterations 3 --out " + never, "--max-iterations"},
      {"register " + q(c.model) + " " + q(c.scan) + " --out " + never + " --truncate --dense", "exclude each other"},
      {"register " + q(c.model) + " " + q(c.scan) + " --out " + never + " --schedule nosuch", "latent-tight"}};
  check_refused(cases, false);
  // match --print-schedule knows the latent schedules; match takes --dense and --truncate.
  const auto p = test::run_cli("match --print-schedule latent");
  REQUIRE(p.code == 0);
  CHECK(json::parse(p.out)["name"] == "latent");
  // --quiet hides progress only: the one-line summary stays on stdout.
  const auto x = test::run_cli("extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --steps 2 --linear --no-png -q --out " +
                               q(c.dir + "/quiet"));
  REQUIRE(x.code == 0);
  CHECK(x.err.empty());
  CHECK(lines(x.out) == 1);
}

TEST_CASE("JSON keys: result files say device, backend, precision, units and the model") {
  const Contract& c = contract();
  const std::string reg = c.dir + "/keys_reg";
  auto r = test::run_cli("register " + q(c.model) + " " + q(c.scan) + " --out " + q(reg) + fast() + " -q --json");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json doc = json::parse(r.out);
  CHECK(doc == read_json(reg + "/result.json"));
  for (const char* k : {"device", "backend", "precision", "units", "model_fingerprint", "schedule", "align", "chamfer",
                        "stages", "seconds", "files"})
    CHECK_MESSAGE(doc.contains(k), k);
  // The fixture's scan surrounds the body: read as whole (RegistrationOptions::view).
  CHECK(doc["view"]["mode"] == "auto");
  CHECK(doc["view"]["single"] == false);
  CHECK(doc["view"]["openness"].get<double>() < 0.25);
  CHECK(doc["units"] == "metres");
  CHECK(doc["model_fingerprint"] == test::fixture_model().fingerprint());
  CHECK((doc["precision"] == "fp64" || doc["precision"] == "fp32"));
  // One implementation of the fit metrics: register's Chamfer and sqrt(D) are compare's.
  const auto cmp = test::run_cli("compare " + q(reg + "/registered.obj") + " " + q(c.scan) + " --json -q");
  REQUIRE_MESSAGE(cmp.code == 0, cmp.err);
  const json cj = json::parse(cmp.out);
  CHECK(doc["chamfer"].get<double>() == doctest::Approx(cj["chamfer"].get<double>()).epsilon(1e-12));
  CHECK(doc["chamfer_samples"] == cj["samples"]);
  CHECK(doc["sqrt_varifold"].get<double>() == doctest::Approx(cj["sqrt_varifold"].get<double>()).epsilon(1e-9));

  r = test::run_cli("interpolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --points 3 --max-iterations 2 --no-png -q --json --out " +
                    q(c.dir + "/keys_int"));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* k : {"device", "backend", "precision", "data_start", "data_end", "max_iterations", "units"})
    CHECK_MESSAGE(json::parse(r.out).contains(k), k);

  r = test::run_cli("extrapolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) + " --steps 2 --no-png -q --json --out " +
                    q(c.dir + "/keys_ext"));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* k : {"device", "backend", "precision", "shooting", "steps", "frames", "max_iterations"})
    CHECK_MESSAGE(json::parse(r.out).contains(k), k);

  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> motion(2, test::fixture_model().code_size());
  motion.setZero();
  write_npy(c.dir + "/motion2.npy", motion);
  r = test::run_cli("transfer " + q(c.model) + " --motion " + q(c.dir + "/motion2.npy") + " --target " + q(c.b) +
                    " --no-png -q --json --out " + q(c.dir + "/keys_tr"));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(json::parse(r.out).contains("device"));  // null: nothing ran on a device
  CHECK(json::parse(r.out)["model_fingerprint"] == test::fixture_model().fingerprint());

  r = test::run_cli("model info " + q(c.model) + " --json");
  REQUIRE(r.code == 0);
  CHECK(json::parse(r.out)["units"] == "metres");
  CHECK(json::parse(r.out)["fingerprint"] == test::fixture_model().fingerprint());
  // model.json's units are validated.
  const std::string feet = c.dir + "/feet";
  test::fixture_model().save(feet);
  json mj = read_json(feet + "/model.json");
  mj["units"] = "feet";
  std::ofstream(feet + "/model.json") << mj.dump();
  CHECK_THROWS_WITH_AS(LatentModel::load(feet), doctest::Contains("\"units\" must be \"metres\""), InputError);

  // The batch summary of register --json says device and seconds too.
  fs::create_directories(c.dir + "/one");
  fs::copy_file(c.scan, c.dir + "/one/s.ply", fs::copy_options::overwrite_existing);
  r = test::run_cli("register " + q(c.model) + " " + q(c.dir + "/one") + " --out " + q(c.dir + "/keys_batch") + fast() +
                    " -q --json");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* k : {"device", "seconds", "model_fingerprint", "summary"})
    CHECK_MESSAGE(json::parse(r.out).contains(k), k);
}

TEST_CASE("model fingerprint: what decodes, unchanged by save and load, changed by any basis entry") {
  const LatentModel& m = test::fixture_model();
  const std::string dir = contract().dir + "/fp";
  m.save(dir);
  CHECK(LatentModel::load(dir).fingerprint() == m.fingerprint());
  CHECK(m.fingerprint().size() == 16);
  Eigen::MatrixXd P = m.pose_basis();
  P(7, 3) = std::nextafter(P(7, 3), 1.0);  // one ulp
  CHECK(LatentModel(m.template_mesh(), P, m.shape_basis(), m.metric()).fingerprint() != m.fingerprint());
}

TEST_CASE("a killed run's staging folder is removed by the next run into the same folder") {
  const Contract& c = contract();
  const std::string parent = c.dir + "/stale", out = parent + "/out";
  fs::create_directories(parent);
  // A dead process's id: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = parent + "/.out.partial-" + std::to_string(child);
  const std::string live = parent + "/.out.partial-" + std::to_string(::getpid());  // this test: alive
  const std::string other = parent + "/.other.partial-" + std::to_string(child);    // another folder's
  for (const auto& d : {dead, live, other}) {
    fs::create_directories(d);
    std::ofstream(d + "/frame_000.obj") << "# left by a killed run\n";
  }
  const auto r = test::run_cli("interpolate " + q(c.model) + " " + q(c.a) + " " + q(c.b) +
                               " --points 3 --max-iterations 2 --no-png -q --out " + q(out));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(live));   // its owner may still be writing
  CHECK(fs::exists(other));  // not the folder this run writes
}

TEST_CASE("register --align similarity recovers the scale of a millimetre scan") {
  const Contract& c = contract();
  const std::string out = c.dir + "/similarity";
  const auto r = test::run_cli("register " + q(c.model) + " " + q(c.scan_mm) + " --out " + q(out) + " --schedule " +
                               q(c.schedule) + " --align similarity --points 3 --no-png -q --json");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(json::parse(r.out)["alignment"]["scale"].get<double>() == doctest::Approx(1e-3).epsilon(0.1));
  // registered.obj is in the scan's frame: the scan's size, in millimetres.
  const Mesh body = read_mesh(out + "/registered.obj"), scan = read_mesh(c.scan_mm);
  const double h = body.V.col(1).maxCoeff() - body.V.col(1).minCoeff();
  const double hs = scan.V.col(1).maxCoeff() - scan.V.col(1).minCoeff();
  CHECK(h == doctest::Approx(hs).epsilon(0.1));
}

TEST_CASE("batch register reads every scan before the first registration") {
  const Contract& c = contract();
  const std::string scans = c.dir + "/late_bad", out = c.dir + "/late_bad_out";
  fs::create_directories(scans);
  fs::copy_file(c.scan, scans + "/a_good.ply", fs::copy_options::overwrite_existing);
  std::ofstream(scans + "/z_bad.obj") << "v 0 0 0\nf 1 2 3\n";  // sorts last; index out of range
  const auto r = test::run_cli("register " + q(c.model) + " " + q(scans) + " --out " + q(out) + fast());
  CHECK(r.code == 2);
  const auto bad = r.err.find("z_bad.obj"), first = r.err.find("scan 1/2");
  REQUIRE(bad != std::string::npos);
  REQUIRE(first != std::string::npos);
  CHECK(bad < first);  // told before the good scan's registration started
  CHECK(read_json(out + "/summary.json")["done"] == 1);
  CHECK(read_json(out + "/summary.json")["failed"] == 1);
}

TEST_CASE("transfer --motion FOLDER encodes template-connectivity meshes instead of registering them") {
  const Contract& c = contract();
  const LatentModel& m = test::fixture_model();
  const std::string motion = c.dir + "/encoded_motion", out = c.dir + "/encoded_transfer";
  fs::create_directories(motion);
  std::vector<Eigen::VectorXd> alpha;
  for (int t = 0; t < 3; ++t) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(m.code_size());
    a[0] = 0.1 * t;
    a[1] = -0.05 * t;
    alpha.push_back(a);
    write_mesh(motion + "/f" + std::to_string(t) + ".obj", m.decode_mesh(a));
  }
  const auto r = test::run_cli("transfer " + q(c.model) + " --motion " + q(motion) + " --target " + q(c.b) +
                               " --no-png -q --json --out " + q(out));
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json doc = json::parse(r.out);
  CHECK(doc["motion_frames_encoded"] == 3);
  CHECK(doc["motion_frames_registered"] == 0);
  CHECK(doc["device"].is_null());  // nothing was registered
  CHECK(doc.contains("backend"));
  CHECK(doc.contains("precision"));
  CHECK_FALSE(fs::exists(out + "/motion"));
  const NpyArray codes = read_npy(out + "/codes.npy");
  const NpyArray beta = read_npy(c.b);
  REQUIRE(codes.shape == std::vector<std::int64_t>{3, m.code_size()});
  for (int t = 0; t < 3; ++t)
    for (int k = 0; k < m.code_size(); ++k)
      CHECK(codes.data[t * m.code_size() + k] ==
            doctest::Approx(beta.data[k] + alpha[t][k] - alpha[0][k]).epsilon(1e-6).scale(1.0));
}
