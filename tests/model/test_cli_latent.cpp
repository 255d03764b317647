// The register / interpolate / transfer subcommands: outputs, batches (resume, two processes,
// a killed process, shards) and bad input. A tiny schedule keeps every retrieval short; the
// accuracy of retrieval is test_registration.cpp's business.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/scan/scan.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "model/latent_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Setup {
  std::string dir, model, schedule, scans;
  std::vector<Eigen::VectorXd> codes;
};

Eigen::VectorXd code(const LatentModel& m, unsigned seed) {
  Eigen::VectorXd a(m.code_size());
  std::srand(seed);
  for (int i = 0; i < a.size(); ++i) a[i] = 0.8 * (std::rand() / double(RAND_MAX) - 0.5);
  return a;
}

// The fixture model saved, a tiny schedule, and a folder of 4 coarse scans (plus a ground-truth
// file that batches must ignore).
const Setup& setup() {
  static const Setup s = [] {
    Setup s;
    s.dir = test::scratch_dir("cli-latent");
    s.model = test::save_fixture_model(s.dir);
    s.schedule = test::write_tiny_schedule(s.dir);
    s.scans = s.dir + "/scans";
    fs::create_directories(s.scans);
    ScanOptions so;
    so.voxel = 0.03;
    for (int i = 0; i < 4; ++i) {
      s.codes.push_back(code(test::fixture_model(), 100 + i));
      const Mesh body = test::fixture_model().decode_mesh(s.codes.back());
      so.seed = i;
      write_mesh(s.scans + "/scan_00" + std::to_string(i) + ".ply", simulate_scan(body, so));
      if (i == 0) write_mesh(s.scans + "/scan_000_registration.ply", body);
    }
    return s;
  }();
  return s;
}

std::string fast() { return " --schedule '" + setup().schedule + "' --align none --points 3 --no-png "; }

std::set<std::string> done_names(const std::string& out) {
  std::set<std::string> names;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto p = line.find(": done");
    if (p != std::string::npos) names.insert(line.substr(0, p));
  }
  return names;
}

json read_json(const std::string& p) { return json::parse(test::read_file(p)); }

}  // namespace

TEST_CASE("CLI register: one scan writes every listed output, result.json last with the listed keys") {
  const Setup& s = setup();
  const std::string out = s.dir + "/single";
  const auto r = test::run_cli("register '" + s.model + "' '" + s.scans + "/scan_001.ply' --out '" + out +
                               "' --schedule '" + s.schedule + "' --points 3 --quiet --json");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* f : {"registered.obj", "code.npy", "path_00.obj", "path_01.obj", "path_02.obj", "compare.png",
                        "result.json"})
    CHECK_MESSAGE(fs::exists(out + "/" + f), f);
  const json doc = read_json(out + "/result.json");
  for (const char* k : {"code", "pose_dims", "shape_dims", "energy", "varifold", "sqrt_varifold", "chamfer", "stages",
                        "device", "seconds"})
    CHECK_MESSAGE(doc.contains(k), k);
  CHECK(doc["code"].size() == static_cast<size_t>(test::fixture_model().code_size()));
  REQUIRE(doc["stages"].size() == 2);  // the tiny stage, then its repeat after re-alignment, labelled so
  CHECK(doc["stages"][0]["role"] == "schedule");
  CHECK(doc["stages"][1]["role"] == "repeat after the alignment refinement");
  CHECK(doc["stages"][0]["index"] == doc["stages"][1]["index"]);
  CHECK(doc.contains("runner_up"));
  CHECK(doc["warnings"].is_array());
  const NpyArray c = read_npy(out + "/code.npy");
  REQUIRE(c.shape.size() == 1);
  CHECK(c.shape[0] == test::fixture_model().code_size());
  const Mesh reg = read_mesh(out + "/registered.obj");
  CHECK(reg.F.rows() == test::fixture_model().faces().rows());
  CHECK(json::parse(r.out)["chamfer"].get<double>() > 0);
}

TEST_CASE("CLI register batch: two processes split a folder, resume skips, summary lists all") {
  const Setup& s = setup();
  const std::string out = s.dir + "/batch";
  const std::string cmd = "'" + test::cli() + "' register '" + s.model + "' '" + s.scans + "' --out '" + out + "'" +
                          fast();
  const std::string o1 = s.dir + "/p1.txt", o2 = s.dir + "/p2.txt";
  const int rc = std::system((cmd + " > '" + o1 + "' 2>/dev/null & " + cmd + " > '" + o2 + "' 2>/dev/null & wait").c_str());
  REQUIRE(rc == 0);
  const auto a = done_names(test::read_file(o1)), b = done_names(test::read_file(o2));
  MESSAGE("process 1: " << a.size() << " scans, process 2: " << b.size());
  std::set<std::string> all = a;
  all.insert(b.begin(), b.end());
  CHECK(all.size() == a.size() + b.size());  // no scan done twice
  CHECK(all == std::set<std::string>{"scan_000", "scan_001", "scan_002", "scan_003"});  // none lost, GT file ignored
  for (const auto& n : all) CHECK(fs::exists(out + "/" + n + "/result.json"));
  for (const auto& e : fs::directory_iterator(out)) CHECK(e.path().extension() != ".claim");

  // Resume: nothing is redone, results untouched.
  const auto before = fs::last_write_time(out + "/scan_002/result.json");
  const auto r = test::run_cli("register '" + s.model + "' '" + s.scans + "' --out '" + out + "'" + fast());
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(done_names(r.out).empty());
  CHECK(r.out.find("scan_002: skipped (finished)") != std::string::npos);
  CHECK(fs::last_write_time(out + "/scan_002/result.json") == before);
  const json summary = read_json(out + "/summary.json");
  CHECK(summary["done"] == 4);
  const std::string csv = test::read_file(out + "/summary.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 5);
}

TEST_CASE("CLI register batch: --shard and SLURM_ARRAY_TASK_ID/COUNT pick every N-th scan") {
  const Setup& s = setup();
  const std::string out = s.dir + "/shards";
  auto r = test::run_cli("register '" + s.model + "' '" + s.scans + "' --out '" + out + "'" + fast() + "--shard 1/3");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(done_names(r.out) == std::set<std::string>{"scan_001"});
  r = test::run_cli("register '" + s.model + "' '" + s.scans + "' --out '" + out + "'" + fast(),
                    "SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=4 SLURM_ARRAY_TASK_COUNT=2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  // Task 5 - 4 = 1 of 2: scans 1 and 3; scan 1 is already finished.
  CHECK(done_names(r.out) == std::set<std::string>{"scan_003"});
  CHECK(r.out.find("scan_001: skipped (finished)") != std::string::npos);
  r = test::run_cli("register '" + s.model + "' '" + s.scans + "' --out '" + out + "'" + fast() + "--shard 3/2");
  CHECK(r.code == 2);
}

TEST_CASE("CLI register batch: a killed process leaves nothing that counts as done") {
  const Setup& s = setup();
  const std::string out = s.dir + "/killed";
  const std::string slow = s.dir + "/slow.json";
  std::ofstream(slow) << R"({"name": "slow", "stages": [
      {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 500, "points": 5, "tolerance": 1e-12}]})";
  const std::string pidfile = s.dir + "/pid.txt";
  const std::string cmd = "'" + test::cli() + "' register '" + s.model + "' '" + s.scans + "/scan_000.ply' '" +
                          s.scans + "/scan_001.ply' --out '" + out + "' --schedule '" + slow +
                          "' --align none --no-png --quiet > /dev/null 2>&1 & echo $! > '" + pidfile + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string claim = out + "/scan_000.claim";
  for (int i = 0; i < 600 && !fs::exists(claim); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  REQUIRE(fs::exists(claim));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string pid = test::read_file(pidfile);
  REQUIRE(std::system(("kill -9 " + pid).c_str()) == 0);
  for (int i = 0; i < 50 && std::system(("kill -0 " + pid + " 2>/dev/null").c_str()) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK_FALSE(fs::exists(out + "/scan_000/result.json"));
  CHECK_FALSE(fs::exists(out + "/summary.json"));
  // A rerun takes over the dead process's claim and finishes the scan.
  const auto r = test::run_cli("register '" + s.model + "' '" + s.scans + "/scan_000.ply' '" + s.scans +
                               "/scan_001.ply' --out '" + out + "'" + fast());
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(done_names(r.out) == std::set<std::string>{"scan_000", "scan_001"});
  CHECK(read_json(out + "/summary.json")["done"] == 2);
}

TEST_CASE("CLI register: bad input gives one-line errors, exit 2 and writes nothing") {
  const Setup& s = setup();
  // A model whose template does not match its bases.
  const std::string bad_model = s.dir + "/bad_model";
  fs::create_directories(bad_model);
  for (const auto& e : fs::directory_iterator(s.model)) fs::copy_file(e.path(), bad_model + "/" + e.path().filename().string(), fs::copy_options::overwrite_existing);
  Mesh other = test::fixture_model().template_mesh();
  other.V.conservativeResize(other.V.rows() - 1, 3);
  other.F.resize(1, 3);
  other.F << 0, 1, 2;
  write_mesh(bad_model + "/template.obj", other);
  const std::string empty = s.dir + "/empty.obj", nan = s.dir + "/nan.obj";
  std::ofstream(empty) << "# nothing\n";
  std::ofstream(nan) << "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"'" + bad_model + "' '" + s.scans + "/scan_000.ply'", "template"},
      {"'" + s.model + "' '" + empty + "'", "empty"},
      {"'" + s.model + "' '" + nan + "'", "nan"},
      {"'" + s.model + "' '" + s.dir + "/missing.ply'", "missing"},
      {"'" + s.dir + "/no_model' '" + s.scans + "/scan_000.ply'", "no model"}};
  int k = 0;
  for (const auto& [args, what] : cases) {
    const std::string out = s.dir + "/bad_out_" + std::to_string(k++);
    const auto r = test::run_cli("register " + args + " --out '" + out + "'" + fast());
    INFO(what << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("CLI interpolate and transfer with code files") {
  const Setup& s = setup();
  const std::string a = s.dir + "/a.npy", b = s.dir + "/b.npy", motion = s.dir + "/motion.npy";
  auto row = [](const Eigen::VectorXd& c) {
    return Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor>(c.transpose());
  };
  write_npy(a, row(s.codes[0]));
  write_npy(b, row(s.codes[1]));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(3, s.codes[0].size());
  for (int k = 0; k < 3; ++k) m.row(k) = s.codes[k].transpose();
  write_npy(motion, m);
  const std::string out = s.dir + "/interp";
  auto r = test::run_cli("interpolate '" + s.model + "' '" + a + "' '" + b + "' --points 4 --max-iterations 10 --out '" +
                         out + "' --quiet --json");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  for (const char* f : {"frame_000.obj", "frame_003.obj", "codes.npy", "strip.png", "result.json"})
    CHECK_MESSAGE(fs::exists(out + "/" + f), f);
  const NpyArray codes = read_npy(out + "/codes.npy");
  REQUIRE(codes.shape.size() == 2);
  CHECK(codes.shape[0] == 4);
  const json doc = read_json(out + "/result.json");
  CHECK(doc["energy"].get<double>() < doc["straight_energy"].get<double>());
  const Eigen::Map<const Eigen::VectorXd> first(codes.data.data(), s.codes[0].size());
  CHECK((first - s.codes[0]).norm() == 0.0);  // a fixed end

  const std::string tout = s.dir + "/transfer";
  r = test::run_cli("transfer '" + s.model + "' --motion '" + motion + "' --target '" + b + "' --out '" + tout +
                    "' --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const NpyArray tc = read_npy(tout + "/codes.npy");
  REQUIRE(tc.shape == std::vector<std::int64_t>{3, s.codes[0].size()});
  // The motion's code displacements carried onto the target: β + (α_k − α_0).
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < tc.shape[1]; ++j)
      CHECK(tc.data[k * tc.shape[1] + j] ==
            doctest::Approx(s.codes[1][j] + (s.codes[k][j] - s.codes[0][j])).epsilon(1e-12));
  CHECK(fs::exists(tout + "/frame_002.obj"));
  CHECK(fs::exists(tout + "/result.json"));
}

TEST_CASE("CLI register --align similarity: a millimetre scan reports its lengths in metres, as its metre copy") {
  // The same scan in metres and in millimetres: the alignment finds the scale (about 1/1000),
  // and result.json and stdout give the same Chamfer distance for both, in metres ("units")
  // and millimetres on stdout, with the scan's unit in metres beside them.
  const Setup& s = setup();
  Mesh scan = read_mesh(s.scans + "/scan_002.ply");
  const std::string mm_scan = s.dir + "/scan_mm.ply";
  write_mesh(mm_scan, Mesh{(1000.0 * scan.V).eval(), scan.F});
  json docs[2];
  std::string outs[2];
  for (int k = 0; k < 2; ++k) {
    const std::string out = s.dir + (k == 0 ? "/units_m" : "/units_mm");
    const auto r = test::run_cli("register '" + s.model + "' '" + (k == 0 ? s.scans + "/scan_002.ply" : mm_scan) +
                                 "' --out '" + out + "' --schedule '" + s.schedule +
                                 "' --align similarity --points 3 --no-png --no-refine --quiet");
    REQUIRE_MESSAGE(r.code == 0, r.err);
    docs[k] = read_json(out + "/result.json");
    outs[k] = r.out;
  }
  CHECK(docs[1]["units"] == "metres");
  CHECK(docs[0]["metres_per_scan_unit"].get<double>() == doctest::Approx(1.0).epsilon(0.1));
  CHECK(docs[1]["metres_per_scan_unit"].get<double>() == doctest::Approx(1e-3).epsilon(0.1));
  const double c0 = docs[0]["chamfer"].get<double>(), c1 = docs[1]["chamfer"].get<double>();
  CHECK(c0 < 0.1);  // metres: a body-sized fit, not a millimetre figure
  CHECK(c1 == doctest::Approx(c0).epsilon(0.25));
  // stdout prints the result.json figure in millimetres.
  char printed[64];
  std::snprintf(printed, sizeof printed, "Chamfer = %.4g mm", 1e3 * c1);
  CHECK_MESSAGE(outs[1].find(printed) != std::string::npos, outs[1]);
}
