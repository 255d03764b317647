// Ctrl-C leaves nothing: a real SIGINT (or SIGTERM) sent to the CLI while it writes its
// output folder removes the run's staging folder (.NAME.partial-PID), prints one line naming
// the signal and exits with 128 + the signal's number. Spawns the binary and signals it once
// its staging folder exists.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/scan/scan.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "model/latent_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

struct Interrupted {
  bool signalled = false;  // the process was still running when the signal was sent
  int code = -1;           // its exit status (-1: killed by the signal itself)
  std::string err;
};

// Runs `baresa ARGS` and sends `sig` once ready(pid) holds (polled every 5 ms, for at most
// two minutes), then waits for the process.
Interrupted interrupt_when(const std::string& args, const std::function<bool(pid_t)>& ready, int sig = SIGINT) {
  static int n = 0;
  const std::string err = test::scratch_dir("interrupt") + "/err_" + std::to_string(++n) + ".txt";
  const std::string cmd = "exec '" + test::cli() + "' " + args + " >/dev/null 2>'" + err + "'";
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  Interrupted r;
  int status = 0;
  for (int i = 0; i < 24000; ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {  // finished (or failed) before it was ready
      r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      r.err = test::read_file(err);
      return r;
    }
    if (ready(pid)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // writing has begun
  r.signalled = ::kill(pid, sig) == 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_file(err);
  return r;
}

std::string staging_of(const std::string& out, pid_t pid) {
  const fs::path p(out);
  return (p.parent_path() / ("." + p.filename().string() + ".partial-" + std::to_string(pid))).string();
}

// Nothing named like a staging folder anywhere below `dir`.
bool no_staging_below(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".partial-") != std::string::npos) return false;
  return true;
}

void check_clean_interrupt(const Interrupted& r, const std::string& out, int sig = SIGINT) {
  REQUIRE_MESSAGE(r.signalled, "the run ended before it was signalled: " << r.err);
  CHECK(r.code == 128 + sig);
  CHECK_MESSAGE(r.err.find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM") != std::string::npos, r.err);
  const fs::path parent = fs::path(out).parent_path();
  CHECK(no_staging_below(parent.string()));
  CHECK_FALSE(fs::exists(fs::path(out) / "result.json"));
}

struct Files {
  std::string dir, model, slow, scan_a, scan_b, frames;
};

// The fixture model saved, a schedule that cannot finish in the test's time (500 iterations
// at a tolerance never met), two scans and a folder of three frames.
const Files& files() {
  static const Files f = [] {
    Files f;
    f.dir = test::scratch_dir("cli-interrupt");
    f.model = test::save_fixture_model(f.dir);
    f.slow = f.dir + "/slow.json";
    std::ofstream(f.slow) << R"({"name": "slow", "stages": [
        {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 500, "points": 5, "tolerance": 1e-12}]})";
    ScanOptions so;
    so.voxel = 0.03;
    f.frames = f.dir + "/frames";
    fs::create_directories(f.frames);
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(test::fixture_model().code_size());
      c[0] = 0.2 * i;
      so.seed = i;
      write_mesh(f.frames + "/scan_00" + std::to_string(i) + ".ply",
                 simulate_scan(test::fixture_model().decode_mesh(c), so));
    }
    f.scan_a = f.frames + "/scan_000.ply";
    f.scan_b = f.frames + "/scan_001.ply";
    return f;
  }();
  return f;
}

std::string slow_registration() { return " --schedule '" + files().slow + "' --align none --no-png --quiet"; }

}  // namespace

TEST_CASE("CLI register: SIGINT and SIGTERM remove the staging folder and say so") {
  const Files& f = files();
  for (int sig : {SIGINT, SIGTERM}) {
    const std::string out = f.dir + "/reg_" + std::to_string(sig);
    const Interrupted r = interrupt_when(
        "register '" + f.model + "' '" + f.scan_a + "' --out '" + out + "'" + slow_registration(),
        [&](pid_t pid) { return fs::exists(staging_of(out, pid)); }, sig);
    check_clean_interrupt(r, out, sig);
    CHECK(r.err.find("removed the unfinished output") != std::string::npos);
    CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("CLI interpolate: SIGINT removes the staging folder") {
  const Files& f = files();
  const std::string out = f.dir + "/interp";
  const Interrupted r =
      interrupt_when("interpolate '" + f.model + "' '" + f.scan_a + "' '" + f.scan_b + "' --out '" + out + "'" +
                         slow_registration(),
                     [&](pid_t pid) { return fs::exists(staging_of(out, pid)); });
  check_clean_interrupt(r, out);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("CLI synth scans: SIGINT removes the staging folder with the scans written so far") {
  const Files& f = files();
  const std::string out = f.dir + "/synth";
  const Interrupted r = interrupt_when(
      "synth scans --count 400 --voxel 0.01 --holes 2 --quiet --out '" + out + "'", [&](pid_t pid) {
        // Ready once the first files are in the staging folder.
        const std::string s = staging_of(out, pid);
        std::error_code ec;
        return fs::exists(s, ec) && !fs::is_empty(s, ec);
      });
  check_clean_interrupt(r, out);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("CLI register-sequence: SIGINT leaves only finished frames, no staging folder") {
  const Files& f = files();
  const std::string out = f.dir + "/seq";
  const Interrupted r = interrupt_when("register-sequence '" + f.model + "' '" + f.frames + "' --out '" + out + "'" +
                                           slow_registration(),
                                       [&](pid_t) { return fs::exists(out); });
  check_clean_interrupt(r, out);
  // What is left is the folder's manifest and whole frames only (each with its result.json).
  for (const auto& e : fs::directory_iterator(out))
    if (e.is_directory()) CHECK(fs::exists(e.path() / "result.json"));
}
