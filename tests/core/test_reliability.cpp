// Reliability: header sizes backed by bytes, precision limits, degenerate faces
// named before a solver starts, finite results, benches that end with a message, and the CLI
// exit-code contract (0 ok / 2 input / 1 device) for every subcommand that reads a file.
#include <doctest/doctest.h>

#include <baresa/core/mesh_checks.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/varifold/varifold.hpp>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include "test_shapes.hpp"
#include "test_support.hpp"

namespace {

using baresa::InputError;
using baresa::test::asset;
using baresa::test::input_error;
using baresa::test::run_cli;

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}
bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// ---- Header counts are checked against the bytes before allocation -----------

TEST_CASE("PLY header with 4e9 vertices and no data: one-line input error, exit 2") {
  const std::string f = asset("bad_huge_count.ply");
  const std::string msg = input_error([&] { baresa::read_ply(f); });
  CHECK(contains(msg, "4000000000"));
  CHECK(contains(msg, "bytes follow the header"));
  const auto r = run_cli("info '" + f + "'");
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(contains(r.err, "bad_huge_count.ply"));
  CHECK(!contains(r.err, "bad_alloc"));
}

TEST_CASE("ASCII PLY with a face count its data cannot hold is rejected before reading") {
  const std::string msg = input_error([&] { baresa::read_ply(asset("bad_huge_count_ascii.ply")); });
  CHECK(contains(msg, "2000000000 'face' elements"));
}

TEST_CASE("PLY element counts: exact data passes, one byte short fails") {
  // A binary PLY holding exactly what its header says reads; removing one byte is an error.
  const std::string good = baresa::test::read_file(asset("cube_binary_le.ply"));
  {
    std::istringstream in(good);
    CHECK(baresa::read_ply(in, "cube").num_faces() > 0);
  }
  std::istringstream shorter(good.substr(0, good.size() - 1));
  CHECK_THROWS_AS(baresa::read_ply(shorter, "cube"), InputError);
}

TEST_CASE("PLY uint32 face index beyond int range is an input error (no overflowing cast)") {
  const std::string msg = input_error([&] { baresa::read_ply(asset("bad_uint_index.ply")); });
  CHECK(contains(msg, "references vertex 4294967295"));
}

TEST_CASE("NPY shapes are checked against the data before allocation, without overflow") {
  std::string msg = input_error([&] { baresa::read_npy(asset("bad_huge_shape.npy")); });
  CHECK(contains(msg, "truncated NPY data (shape '4000000000, 3'"));
  CHECK(contains(msg, "bytes that follow the header"));
  msg = input_error([&] { baresa::read_npy(asset("bad_overflow_shape.npy")); });
  CHECK(contains(msg, "9223372036854775807, 9223372036854775807, 4' needs more than"));
  // Valid arrays still read, also from a stream.
  std::istringstream in(baresa::test::read_file(asset("v_f32.npy")));
  const baresa::NpyArray a = baresa::read_npy(in, "v_f32");
  CHECK(static_cast<std::int64_t>(a.data.size()) == a.size());
}

TEST_CASE("NPY header keys are parsed without std::regex (a long header does not overflow)") {
  // 1 MiB of header padding before the keys: std::regex's recursion overflowed the stack here.
  std::string dict = "{" + std::string(1 << 19, ' ') +
                     "'descr': '<f8', 'fortran_order': False, 'shape': (1, 3), }";
  dict += std::string((64 - (12 + dict.size() + 1) % 64) % 64, ' ') + "\n";
  std::string bytes = std::string("\x93NUMPY\x02\x00", 8);
  const std::uint32_t n = static_cast<std::uint32_t>(dict.size());
  for (int k = 0; k < 4; ++k) bytes += static_cast<char>((n >> (8 * k)) & 0xff);
  bytes += dict + std::string(24, '\0');
  std::istringstream in(bytes);
  const baresa::NpyArray a = baresa::read_npy(in, "long header");
  CHECK(a.shape == std::vector<std::int64_t>{1, 3});
}

TEST_CASE("OBJ polygons with more than 255 corners are fan-triangulated in full") {
  const baresa::Mesh m = baresa::read_obj(asset("polygon_300.obj"));
  CHECK(m.num_vertices() == 300);
  CHECK(m.num_faces() == 298);
  CHECK(m.F(297, 2) == 299);
}

// ---- Coordinates beyond fp32 ---------------------------------------------------

TEST_CASE("a coordinate of 1e40 is rejected for fp32 and computed in fp64") {
  const std::string f = asset("bad_huge_coordinate.obj");
  const baresa::Mesh m = baresa::read_obj(f);  // finite in double: the reader keeps it
  const std::string msg =
      input_error([&] { baresa::validate_precision(m.V, baresa::Precision::Float32, f); });
  CHECK(contains(msg, "bad_huge_coordinate.obj: vertex 3"));
  CHECK(contains(msg, "; use precision fp64"));  // the library's name; the CLI passes its flag
  CHECK(contains(input_error([&] { baresa::validate_precision(m.V, baresa::Precision::Float32, f, "--precision"); }),
                 "; use --precision fp64"));
  CHECK(input_error([&] { baresa::validate_precision(m.V, baresa::Precision::Float64, f); }).empty());

  const std::string cube = asset("cube_quads.obj");
  auto r = run_cli("distance '" + f + "' '" + cube + "' --sigma 0.5");
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(contains(r.err, "bad_huge_coordinate.obj"));
  CHECK(contains(r.err, "fp64"));
  // The reference backend (double) computes it: <A,A> is about area² = (1e40)^4-ish, finite.
  r = run_cli("distance '" + f + "' '" + cube + "' --sigma 0.5 --backend reference --json");
  CHECK(r.code == 0);
  CHECK(contains(r.out, "\"aa\""));
  CHECK(!contains(r.out, "\"aa\": 0.0"));
}

TEST_CASE("fp32 limits: 1e9 m passes, just above fails; a 1e-10 m mesh fails") {
  baresa::Vertices V(3, 3);
  V << 0, 0, 0, 1e9, 0, 0, 0, 1, 0;
  CHECK_NOTHROW(baresa::validate_precision(V, baresa::Precision::Float32, "edge"));
  V(1, 0) = 1.0001e9;
  CHECK_THROWS_AS(baresa::validate_precision(V, baresa::Precision::Float32, "edge"), InputError);
  V << 0, 0, 0, 1e-10, 0, 0, 0, 1e-10, 0;
  CHECK(contains(input_error([&] { baresa::validate_precision(V, baresa::Precision::Float32, "tiny"); }),
                 "below"));
}

TEST_CASE("varifold results leaving a kernel are checked finite") {
  // Reference backend (double): coordinates of 1e160 give areas of 1e320 = inf.
  baresa::Mesh m = baresa::read_obj(asset("tetra_relative.obj"));
  m.V *= 1e160;
  baresa::VarifoldOptions o;
  o.sigma = 1.0;
  o.compute.backend = baresa::Backend::Reference;
  baresa::VarifoldKernel k(o);
  const std::string msg = input_error([&] { k.distance(m, m); });
  CHECK(contains(msg, "is not finite"));
  CHECK(contains(msg, "target mesh"));
}

// ---- Degenerate faces are named before a solver starts -------------------------

TEST_CASE("validate_nondegenerate names the mesh and the face (zero area, repeated vertex)") {
  const baresa::Mesh z = baresa::read_obj(asset("zero_area_face.obj"));
  std::string msg = input_error([&] { baresa::validate_nondegenerate(z, "zero.obj"); });
  CHECK(contains(msg, "zero.obj: face 4 has zero area"));
  CHECK(contains(msg, "1 degenerate face;"));
  const baresa::Mesh r = baresa::read_obj(asset("repeated_vertex_face.obj"));
  msg = input_error([&] { baresa::validate_nondegenerate(r, "rep.obj"); });
  CHECK(contains(msg, "rep.obj: face 4 repeats vertex 1"));
  CHECK_NOTHROW(baresa::validate_nondegenerate(baresa::read_obj(asset("tetra_relative.obj")), "t"));
  // Same threshold as MeshReport's zero-area count: a face just above it passes.
  baresa::Mesh thin = baresa::read_obj(asset("tetra_relative.obj"));
  thin.V(3, 2) = 1e-5;  // faces through vertex 3 have area 5e-6 (diagonal² ~ 2)
  CHECK_NOTHROW(baresa::validate_nondegenerate(thin, "thin"));
}

TEST_CASE("match on a zero-area face names the mesh and the face before solving") {
  const baresa::Mesh z = baresa::read_obj(asset("zero_area_face.obj"));
  const baresa::Mesh t = baresa::read_obj(asset("tetra_relative.obj"));
  baresa::MatchOptions o;
  o.varifold_compute.backend = baresa::Backend::Reference;
  o.h2_compute.backend = baresa::Backend::Reference;
  o.progress = false;
  const std::string msg = input_error([&] { baresa::match(z, t, o); });
  CHECK(contains(msg, "source: face 4 has zero area"));
  CHECK(!contains(msg, "objective is not finite"));

  const std::string dir = baresa::test::scratch_dir("rel-match");
  const auto r = run_cli("match '" + asset("zero_area_face.obj") + "' '" + asset("tetra_relative.obj") +
                         "' --out '" + dir + "/out' --backend reference --quiet");
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(contains(r.err, "zero_area_face.obj: face 4"));
}

TEST_CASE("H2 path energy that is not finite names the term and the degenerate face") {
  const baresa::Mesh z = baresa::read_obj(asset("zero_area_face.obj"));
  baresa::ComputeOptions c;
  c.backend = baresa::Backend::Reference;
  const baresa::H2Metric metric(z.F, z.V.rows(), {}, c);
  baresa::Vertices q1 = z.V;
  q1(3, 2) += 0.1;  // move the apex; face 4 (vertices 0, 4, 1) stays degenerate at the midpoint
  std::vector<baresa::Vertices> gradient;
  const std::string msg = input_error([&] { metric.path_energy({z.V, q1}, &gradient); });
  INFO(msg);
  CHECK(contains(msg, "H2 path energy is not finite"));
  CHECK(contains(msg, "path point 0: face 4"));
}

// ---- Benches end bad input with a message -----------------------------------

TEST_CASE("bench/varifold_bench --mannequin 0 ends with a message, not terminate") {
  const char* dir = std::getenv("BARESA_BENCH_DIR");
  const std::string bench = std::string(dir ? dir : "build/bench") + "/varifold_bench";
  if (!std::filesystem::exists(bench)) {
    std::cerr << "SKIP: " << bench << " not built\n";
    return;
  }
  const std::string out = baresa::test::scratch_dir("rel-bench") + "/err.txt";
  for (const char* args : {"--mannequin 0", "--mannequin x", "--sigma -1", "--sizes 10,abc"}) {
    const int status = std::system(("'" + bench + "' " + args + " >/dev/null 2>'" + out + "'").c_str());
    const std::string err = baresa::test::read_file(out);
    INFO(args << ": " << err);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 2);
    CHECK(lines(err) == 1);
    CHECK(!contains(err, "terminate"));
  }
}

// ---- Loaders of other formats -------------------------------------------------------------

TEST_CASE("schedule JSON and model folders reject bad input with InputError") {
  CHECK_NOTHROW(baresa::load_schedule(asset("schedule_two_stage.json")));
  CHECK_NOTHROW(baresa::load_schedule(asset("schedule_minimal.json")));
  for (const char* text : {"", "[", "{\"stages\": []}", "{\"stages\": [{\"sigma\": 1}]}"})
    CHECK_THROWS_AS(baresa::parse_schedule(text, "t.json"), InputError);
  // A number beyond double: nlohmann throws out_of_range (not parse_error); it escaped as
  // "internal error" before.
  const std::string msg = input_error([&] { baresa::load_schedule(asset("bad_schedule_overflow.json")); });
  CHECK(contains(msg, "bad_schedule_overflow.json: invalid JSON"));
  const baresa::LatentModel m = baresa::LatentModel::load(asset("model_tetra"));
  CHECK(m.code_size() == 2);
  CHECK_THROWS_AS(baresa::LatentModel::load(asset("no_such_model")), InputError);
}

// ---- The exit-code contract over every subcommand ----------------------------------------

namespace {

struct Synopsis {
  std::vector<std::string> positionals;                         // placeholders, in order
  std::vector<std::pair<std::string, std::string>> required;   // --option VALUE outside [..]
};

// The first usage line "usage: baresa CMD A B --sigma S [--x X] ..." of `baresa CMD --help`,
// continued on the lines indented under it.
Synopsis synopsis(const std::string& usage, const std::string& cmd) {
  std::istringstream in(usage);
  std::string line, text;
  while (std::getline(in, line)) {
    if (text.empty()) {
      const auto at = line.find("baresa " + cmd);
      if (at == std::string::npos) continue;
      text = line.substr(at + 7 + cmd.size());
    } else if (!line.empty() && line[0] == ' ' && line.find("baresa ") == std::string::npos) {
      text += " " + line;
    } else {
      break;
    }
  }
  // Drop bracketed (optional) parts, nested ones included.
  std::string plain;
  int depth = 0;
  for (char c : text) {
    if (c == '[') ++depth;
    else if (c == ']') --depth;
    else if (depth == 0) plain += c;
  }
  Synopsis s;
  std::istringstream words(plain);
  std::string w;
  while (words >> w) {
    if (w.rfind("--", 0) == 0) {
      std::string value;
      const auto p = words.tellg();
      if (words >> value && value.rfind("--", 0) == 0) {  // a flag: put the word back
        words.seekg(p);
        value.clear();
      }
      s.required.emplace_back(w, value);
    } else if (w != "..." && w.find("...") == std::string::npos) {
      s.positionals.push_back(w);
    } else {
      s.positionals.push_back(w.substr(0, w.find("...")));
    }
  }
  return s;
}

bool is_placeholder(const std::string& w) {
  return !w.empty() && std::isupper(static_cast<unsigned char>(w[0]));
}

// Arguments for `cmd` with `input` as its first input file; other inputs are valid meshes.
std::string arguments(const Synopsis& s, const std::string& input, const std::string& scratch) {
  std::string args;
  bool first = true;
  for (const auto& p : s.positionals) {
    std::string v;
    if (p == "OUT") v = scratch + "/out.obj";
    else if (first) v = input;
    else v = asset("tetra_relative.obj");
    first = false;
    args += " '" + v + "'";
  }
  for (const auto& [opt, value] : s.required) {
    args += " " + opt;
    if (value.empty()) continue;
    std::string v = "1";
    // Options that name further inputs get a valid mesh, so the error is the case file's.
    if (opt == "--motion" || opt == "--target") v = asset("tetra_relative.obj");
    if (opt == "--out") {
      const auto dot = value.find('.');
      v = dot == std::string::npos ? scratch + "/outdir"
                                   : scratch + "/out" + value.substr(dot, value.find('|') - dot);
    }
    args += " '" + v + "'";
  }
  return args;
}

}  // namespace

TEST_CASE("exit codes: every subcommand that reads a file exits 2 on a missing and a malformed one") {
  const auto help = run_cli("--help");
  REQUIRE(help.code == 0);
  // "  NAME   summary" lines after "commands:".
  std::vector<std::string> commands;
  {
    std::istringstream in(help.out);
    std::string line;
    bool in_list = false;
    while (std::getline(in, line)) {
      if (line.rfind("commands:", 0) == 0) { in_list = true; continue; }
      if (!in_list) continue;
      if (line.size() < 3 || line.rfind("  ", 0) != 0) break;
      std::istringstream w(line);
      std::string name;
      w >> name;
      commands.push_back(name);
    }
  }
  REQUIRE(commands.size() >= 5);
  const std::string scratch = baresa::test::scratch_dir("rel-exit");
  int covered = 0;
  for (const auto& cmd : commands) {
    const auto usage = run_cli(cmd + " --help");
    CHECK(usage.code == 0);
    const Synopsis s = synopsis(usage.out, cmd);
    if (s.positionals.empty() || !is_placeholder(s.positionals[0])) {
      MESSAGE("exit codes: '" << cmd << "' takes no input file (skipped)");
      continue;
    }
    ++covered;
    struct Case {
      std::string file, name;
    };
    for (const Case& c : {Case{scratch + "/missing.obj", "missing.obj"},
                          Case{asset("bad_index.obj"), "bad_index.obj"},
                          Case{asset("bad_huge_count.ply"), "bad_huge_count.ply"}}) {
      const std::string args = cmd + arguments(s, c.file, scratch) + " --quiet";
      const auto r = run_cli(args);
      INFO("baresa " << args << "\nstderr: " << r.err);
      CHECK(r.code == 2);
      CHECK(lines(r.err) == 1);
      CHECK(contains(r.err, c.name));
    }
  }
  CHECK(covered >= 5);
  // A device spec that matches no device is a usage error (exit 2, the command-line
  // contract), one line naming the spec; exit 1 stays for failures of a device that exists.
  const auto r = run_cli("distance '" + asset("tetra_relative.obj") + "' '" +
                         asset("tetra_relative.obj") + "' --sigma 1 --device no-such-device-xyz");
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(contains(r.err, "no-such-device-xyz"));
}

// ---- Fuzzer findings (each reproducer is a fixture) ----------------------------------------

TEST_CASE("fuzz: messages quoting file text stay one line (NPY shape with a newline)") {
  // fuzz_npy: the shape text, quoted in the error, held a newline and raw bytes.
  const std::string msg =
      input_error([&] { baresa::read_npy(asset("fuzz_npy_newline_in_shape.npy")); });
  CHECK(!msg.empty());
  CHECK(lines(msg) == 0);
  for (char c : msg) CHECK((c >= 32 && c < 127));
}

TEST_CASE("fuzz: an NPY shape with a zero extent and huge others has size 0 (no overflow)") {
  // fuzz_npy (UBSan): NpyArray::size() multiplied 845783274756 * 922337260 before the 0; the
  // shape text also held NUL bytes inside a number (now a bad shape).
  const std::string msg =
      input_error([&] { baresa::read_npy(asset("fuzz_npy_zero_extent_overflow.npy")); });
  CHECK(contains(msg, "bad NPY shape"));
  baresa::NpyArray a;
  a.shape = {std::int64_t(1) << 40, 0, std::int64_t(1) << 40};
  CHECK(a.size() == 0);
  baresa::NpyArray b;
  b.shape = {std::int64_t(1) << 40, std::int64_t(1) << 40};
  CHECK_THROWS_AS(b.size(), InputError);
}

TEST_CASE("fuzz: a PLY count whose byte total exceeds 2^64 is reported, not converted") {
  // fuzz_ply (UBSan): 2.65e19 bytes cast to unsigned long long in the message.
  const std::string msg =
      input_error([&] { baresa::read_ply(asset("fuzz_ply_count_bytes_overflow.ply")); });
  CHECK(contains(msg, "elements (at least 2"));
  CHECK(contains(msg, "bytes follow the header"));
}

TEST_CASE("fuzz: a DFAUST HDF5 file rejected after opening is closed (the next open of the path works)") {
  // fuzz_hdf5: Hdf5Sequences threw from its constructor with the file open (no destructor
  // runs), so the handle leaked and HDF5 refused to open that file again in the process: a
  // valid file written over the path afterwards was "not an HDF5 file".
  if (!baresa::have_hdf5()) {
    MESSAGE("SKIP: built without HDF5");
    return;
  }
  namespace fs = std::filesystem;
  const baresa::Mesh tetra = baresa::test::tetrahedron();
  const std::string seeds = asset("../../fuzz/corpus/fuzz_hdf5");
  const std::string path = baresa::test::scratch_dir("rel-hdf5") + "/regs.h5";
  for (int round = 0; round < 3; ++round) {
    fs::copy_file(seeds + "/wrong_vertices.h5", path, fs::copy_options::overwrite_existing);
    CHECK(contains(input_error([&] { baresa::open_dfaust_hdf5(path, tetra); }), "expected (4, 3, frames)"));
    fs::copy_file(seeds + "/valid_f32.h5", path, fs::copy_options::overwrite_existing);
    const auto set = baresa::open_dfaust_hdf5(path, tetra);
    REQUIRE(set->num_sequences() == 2);
    CHECK(set->name(0) == "50002_jumping");
    CHECK(set->num_frames(0) == 3);
    // The seed's coordinates: element (v, c, t) of the (4, 3, T) array is 0.01 * its C-order
    // index (v * 3 + c) * T + t, stored as float32 (fuzz/tools/make_hdf5_seeds.c).
    const auto frames = set->frames(0, {2});
    CHECK(frames[0](3, 1) == doctest::Approx(0.01f * ((3 * 3 + 1) * 3 + 2)));
  }
}

TEST_CASE("fuzz: an HDF5 file that crashes the HDF5 library is an input error, not a crash") {
  // fuzz_hdf5: H5Literate dereferences NULL on this file's damaged local heap (a bug of the
  // HDF5 library, not baresa's). open_dfaust_hdf5 reads the structure in a child process
  // first and reports the file when that child dies.
  if (!baresa::have_hdf5()) {
    MESSAGE("SKIP: built without HDF5");
    return;
  }
  const baresa::Mesh tetra = baresa::test::tetrahedron();
  const std::string file = asset("../../fuzz/crashes/fuzz_hdf5/hdf5_library_segv_in_literate.h5");
  const std::string msg = input_error([&] { baresa::open_dfaust_hdf5(file, tetra); });
  CHECK(contains(msg, "hdf5_library_segv_in_literate.h5: malformed HDF5 file"));
  CHECK(lines(msg) == 0);
  // Ordinary input errors still come from reading the file here, with their own message.
  const std::string wrong = asset("../../fuzz/corpus/fuzz_hdf5/wrong_vertices.h5");
  CHECK(contains(input_error([&] { baresa::open_dfaust_hdf5(wrong, tetra); }), "expected (4, 3, frames)"));
  // And through the CLI: exit 2, one line naming the file.
  const auto r = run_cli("train --hdf5 '" + file + "' --template '" + asset("tetra_relative.obj") +
                         "' --identities-dir '" + asset("model_tetra") + "' --out '" +
                         baresa::test::scratch_dir("rel-hdf5-cli") + "/m' --quiet");
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
  CHECK(contains(r.err, "hdf5_library_segv_in_literate.h5"));
}
