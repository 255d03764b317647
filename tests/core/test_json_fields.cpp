// Every JSON file baresa reads is type-checked into an InputError naming the file (exit 2):
// model.json, synth manifests, MakeHuman skeleton/shape names/motion index, the evaluation's
// motion splits, batch result.json and claim files, generate's result.json; and the latent
// code .npy files. Each case is a field of the wrong type (the fuzz_model finding: a numeric
// "format" escaped as "internal error: [json.exception.type_error.302] ...", exit 1).
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/eval/protocol.hpp>
#include <baresa/model/batch_files.hpp>
#include <baresa/model/code_files.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/synth/makehuman.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/json_input.hpp"
#include "test_shapes.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using baresa::InputError;
using baresa::test::asset;
using baresa::test::input_error;
using nlohmann::json;
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

void write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

json tetra_model_json() {
  std::ifstream in(asset("model_tetra/model.json"));
  return json::parse(in);
}

// A copy of the tetrahedron model with model.json replaced by `j` (text).
std::string model_with(const std::string& dir, const std::string& model_json) {
  fs::create_directories(dir);
  for (const char* f : {"template.obj", "pose_basis.npy", "shape_basis.npy"})
    fs::copy_file(asset(std::string("model_tetra/") + f), dir + "/" + f, fs::copy_options::overwrite_existing);
  write(dir + "/model.json", model_json);
  return dir;
}
}  // namespace

TEST_CASE("model.json: every field of the wrong type is an InputError naming model.json") {
  const std::string root = baresa::test::scratch_dir("json-model");
  struct Case {
    const char* field;
    json value;
    const char* says;  // part of the message
  };
  const Case cases[] = {
      {"format", 1, "\"format\""},
      {"format", nullptr, "\"format\""},
      {"format", json::array({"baresa-model"}), "\"format\""},
      {"version", "1", "version"},
      {"version", 1.5, "version"},
      {"pose_dims", "1", "pose_dims"},
      {"pose_dims", 1.0, "pose_dims"},
      {"pose_dims", -1, "pose_dims"},
      {"shape_dims", json::object(), "shape_dims"},
      {"vertices", 18446744073709551615ULL, "vertices"},
      {"faces", "4", "faces"},
      {"metric", json::array({1, 2}), "metric"},
      {"metric", {{"a0", "1"}}, "metric.a0"},
      {"pose_explained_variance", 1.0, "pose_explained_variance"},
      {"shape_explained_variance", json::array({1, "x"}), "shape_explained_variance"},
      {"notes", "a note", "notes"},
      {"notes", json::array({"ok", 3}), "notes"},
  };
  int i = 0;
  for (const Case& c : cases) {
    json j = tetra_model_json();
    j[c.field] = c.value;
    const std::string dir = model_with(root + "/m" + std::to_string(i++), j.dump());
    const std::string msg = input_error([&] { baresa::LatentModel::load(dir); });
    INFO(c.field << " = " << c.value.dump() << ": " << msg);
    CHECK(contains(msg, dir + "/model.json: "));
    CHECK(contains(msg, c.says));
    CHECK(!contains(msg, "\n"));
  }
  // The unmodified copy loads (the cases fail on their field, not on the copy).
  CHECK_NOTHROW(baresa::LatentModel::load(model_with(root + "/ok", tetra_model_json().dump())));
  // Not an object at all; nesting beyond the limit (a stack-exhausting "[[[[..." otherwise).
  CHECK(contains(input_error([&] { baresa::LatentModel::load(model_with(root + "/arr", "[1, 2]")); }),
                 "not a baresa model"));
  json deep = tetra_model_json();
  std::string nested = std::string(100000, '[') + std::string(100000, ']');
  std::string text = deep.dump();
  text.insert(text.size() - 1, ",\"provenance\":" + nested);
  CHECK(contains(input_error([&] { baresa::LatentModel::load(model_with(root + "/deep", text)); }),
                 "nested deeper than"));
}

TEST_CASE("model info on a model.json whose \"format\" is a number: exit 2, one line naming the file") {
  // The reproducer of the fuzz_model finding, replayed by fuzz_replay too.
  const std::string dir = baresa::test::scratch_dir("json-model-cli") + "/m";
  json j = tetra_model_json();
  j["format"] = 7;
  model_with(dir, j.dump());
  const auto r = baresa::test::run_cli("model info '" + dir + "'");
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, dir + "/model.json"));
  CHECK(!contains(r.err, "internal error"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(baresa::test::read_file(asset("../../fuzz/crashes/fuzz_model/format_number")).size() > 0);
}

TEST_CASE("synth manifests: fields of the wrong type name manifest.json") {
  const std::string root = baresa::test::scratch_dir("json-manifest");
  const baresa::Mesh t = baresa::test::tetrahedron();
  auto seq_dir = [&](const std::string& name, const std::string& manifest) {
    const std::string d = root + "/" + name;
    write(d + "/manifest.json", manifest);
    return d;
  };
  const char* bad_sequences[] = {
      R"({"command": 3, "identities": []})",
      R"({"command": "sequences", "identities": "id000"})",
      R"({"command": "sequences", "identities": [7]})",
      R"({"command": "sequences", "identities": [{"name": 5, "sequences": []}]})",
      R"({"command": "sequences", "identities": [{"name": "a", "sequences": {"x": 1}}]})",
      R"({"command": "sequences", "identities": [{"name": "a", "sequences": [{"motion": "m", "meshes": [1]}]}]})",
      R"({"command": "sequences", "identities": [{"name": "a", "sequences": [{"motion": [], "meshes": []}]}]})",
      R"({"command": "sequences", "vertices": "4", "identities": []})",
      R"("a string")",
  };
  int i = 0;
  for (const char* m : bad_sequences) {
    const std::string d = seq_dir("s" + std::to_string(i++), m);
    const std::string msg = input_error([&] { baresa::open_sequence_folders({d}, t); });
    INFO(m << ": " << msg);
    CHECK(contains(msg, d + "/manifest.json: "));
  }
  const std::string ids = seq_dir("ids", R"({"command": "identities", "identities": [{"mesh": 12}]})");
  CHECK(contains(input_error([&] { baresa::read_identity_folder(ids, t); }), ids + "/manifest.json: "));
  const std::string ids2 = seq_dir("ids2", R"({"command": "identities", "identities": ["a.obj"]})");
  CHECK(contains(input_error([&] { baresa::read_identity_folder(ids2, t); }), ids2 + "/manifest.json: "));
  const std::string tm = seq_dir("tmpl", R"({"template": ["template.obj"]})");
  CHECK(contains(input_error([&] { baresa::read_sequence_folder_template(tm); }), tm + "/manifest.json: "));
}

TEST_CASE("MakeHuman folder JSON (skeleton, shape names, motion index) is type-checked") {
  const std::string root = baresa::test::scratch_dir("json-makehuman");
  // A folder that passes is_makehuman_dir: skeleton.json is read right after template.obj.
  auto body = [&](const std::string& name, const std::string& skeleton) {
    const std::string d = root + "/" + name;
    fs::create_directories(d);
    fs::copy_file(asset("model_tetra/template.obj"), d + "/template.obj", fs::copy_options::overwrite_existing);
    for (const char* f : {"shape_basis.npy", "joints_rest.npy", "joint_shape_basis.npy", "weights.npy"})
      write(d + "/" + f, "unused: the skeleton is read first");
    write(d + "/skeleton.json", skeleton);
    return d;
  };
  for (const char* skel : {R"({"joints": [{"name": 1, "parent_index": -1}]})",
                           R"({"joints": [{"name": "root", "parent_index": "-1"}]})",
                           R"({"joints": [{"name": "root", "parent_index": 5}]})", R"({"joints": [3]})",
                           R"([1])"}) {
    const std::string d = body("b" + std::to_string(std::hash<std::string>()(skel) % 100000), skel);
    const std::string msg = input_error([&] { baresa::synth::load_makehuman(d); });
    INFO(skel << ": " << msg);
    CHECK(contains(msg, "skeleton.json"));
  }
  const std::string m = root + "/motions";
  auto index = [&](const std::string& text) { write(m + "/motions/index.json", text); };
  index(R"({"splits": {"test": ["walk", 3]}})");
  CHECK(contains(input_error([&] { baresa::synth::makehuman_motion_split(m, "test"); }), "index.json"));
  CHECK(contains(input_error([&] { baresa::eval::test_split_motions(m); }), "index.json"));
  index(R"({"motions": {"walk": {"split": 1}}})");
  CHECK(contains(input_error([&] { baresa::synth::makehuman_motion_split(m, "test"); }), "index.json"));
  index(R"({"motions": [1, 2]})");
  CHECK(contains(input_error([&] { baresa::synth::makehuman_motion_names(m); }), "index.json"));
  index(R"({"motions": {"walk": {"file": 3, "root_file": "r.npy"}}})");
  CHECK(contains(input_error([&] { baresa::synth::load_makehuman_motion(m, "walk", 2); }), "\"file\""));
  index(R"({"motions": {"walk": {"file": "w.npy", "root_file": "r.npy", "fps": "60"}}})");
  CHECK(contains(input_error([&] { baresa::synth::load_makehuman_motion(m, "walk", 2); }), "\"fps\""));
  index(R"({"splits": {"test": "walk"}})");
  CHECK(contains(input_error([&] { baresa::eval::test_split_motions(m); }), "index.json"));
}

TEST_CASE("batch files: claims parse strictly, result.json fields are type-checked") {
  using baresa::parse_claim;
  CHECK(parse_claim("node-1 4242\n").host == "node-1");
  CHECK(parse_claim("node-1 4242\n").pid == 4242);
  CHECK(parse_claim(baresa::claim_text("h", 17)).pid == 17);
  // A claim being written (empty), damaged or holding no positive pid names nobody.
  for (const char* bad : {"", "node-1", "node-1 ", "node-1 -5", "node-1 0", "node-1 12x", "node-1 1 2",
                          " 4242", "node-1 99999999999999999999999"}) {
    INFO("'" << bad << "'");
    CHECK(parse_claim(bad).host.empty());
    CHECK(parse_claim(bad).pid == 0);
  }
  const json ok = {{"pose_dims", 1},         {"shape_dims", 1}, {"energy", 0.5}, {"varifold", 1e-4},
                   {"sqrt_varifold", 0.01}, {"chamfer", 0.002}, {"seconds", 3.0}};
  const baresa::ResultRecord r = baresa::parse_result_record(ok.dump(), "r.json");
  CHECK(r.energy == 0.5);
  CHECK(r.seconds == 3.0);
  for (const char* key : {"pose_dims", "shape_dims", "energy", "varifold", "sqrt_varifold", "chamfer", "seconds"}) {
    for (const json& v : {json("1"), json(nullptr), json::array()}) {
      json bad = ok;
      bad[key] = v;
      const std::string msg = input_error([&] { baresa::parse_result_record(bad.dump(), "DIR/a/result.json"); });
      INFO(key << " = " << v.dump() << ": " << msg);
      CHECK(contains(msg, "DIR/a/result.json: "));
      CHECK(contains(msg, key));
    }
    json missing = ok;
    missing.erase(key);
    CHECK(contains(input_error([&] { baresa::parse_result_record(missing.dump(), "x.json"); }), key));
  }
  json frac = ok;
  frac["pose_dims"] = 1.5;
  CHECK(contains(input_error([&] { baresa::parse_result_record(frac.dump(), "x.json"); }), "pose_dims"));
  CHECK(contains(input_error([&] { baresa::parse_result_record("{\"energy\": 1e999}", "x.json"); }),
                 "malformed JSON"));
}

TEST_CASE("register: a finished scan whose result.json has a string energy is 'unreadable' in the summary") {
  // Before: doc.value("energy", 0.0) threw a type_error ("internal error", exit 1).
  const std::string root = baresa::test::scratch_dir("json-summary");
  const std::string scans = root + "/scans", out = root + "/out";
  fs::create_directories(scans);
  fs::copy_file(asset("tetra_relative.obj"), scans + "/a.obj", fs::copy_options::overwrite_existing);
  fs::copy_file(asset("tetra_relative.obj"), scans + "/b.obj", fs::copy_options::overwrite_existing);
  const json good = {{"pose_dims", 1},         {"shape_dims", 1}, {"energy", 0.25}, {"varifold", 1e-4},
                     {"sqrt_varifold", 0.01}, {"chamfer", 0.002}, {"seconds", 3.0}};
  json bad = good;
  bad["energy"] = "0.25";
  write(out + "/a/result.json", good.dump());
  write(out + "/b/result.json", bad.dump());
  // The folder is a batch of this model (a rerun reads the results a first run left).
  const std::string fingerprint = baresa::LatentModel::load(asset("model_tetra")).fingerprint();
  write(out + "/batch.json",
        json{{"format", "baresa-batch"}, {"kind", "register"}, {"fingerprint", fingerprint}}.dump());
  const auto r = baresa::test::run_cli("register '" + asset("model_tetra") + "' '" + scans + "' --out '" + out +
                                       "' --quiet --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json summary = json::parse(baresa::test::read_file(out + "/summary.json"));
  CHECK(summary["done"] == 1);
  CHECK(summary["failed"] == 1);  // an unreadable result counts as failed: done + failed = scans
  CHECK(summary["rows"][0]["status"] == "done");
  CHECK(summary["rows"][0]["energy"] == 0.25);
  CHECK(summary["rows"][1]["status"] == "unreadable");
}

TEST_CASE("generate: path_codes holding a string is exit 2 naming result.json") {
  const std::string root = baresa::test::scratch_dir("json-generate");
  const std::string fit = root + "/fit";
  // Two retrieval folders of the 2-entry tetrahedron model.
  for (const char* name : {"a", "b"}) {
    const std::string d = fit + "/" + name;
    fs::create_directories(d);
    fs::copy_file(asset("v_f64_v2.npy"), d + "/code.npy", fs::copy_options::overwrite_existing);
    write(d + "/result.json", R"({"path_codes": [[0, 0], ["0.5", 1]]})");
  }
  const auto r = baresa::test::run_cli("generate '" + asset("model_tetra") + "' --fit '" + fit + "' --out '" + root +
                                       "/out' --quiet");
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "result.json"));
  CHECK(contains(r.err, "path_codes[1]"));
  CHECK(!fs::exists(root + "/out"));
}

TEST_CASE("latent code .npy files: shape, finiteness and format are input errors naming the file") {
  auto npy = [](const std::string& shape, const std::vector<double>& v) {
    std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': " + shape + ", }";
    while ((10 + h.size() + 1) % 64) h += ' ';
    h += '\n';
    std::string s = "\x93NUMPY\x01";
    s += '\0';
    s += static_cast<char>(h.size());
    s += '\0';
    s += h;
    s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    return s;
  };
  auto code = [&](const std::string& bytes, int n) {
    std::istringstream in(bytes);
    return baresa::read_code_npy(in, "c.npy", n);
  };
  auto codes = [&](const std::string& bytes, int n) {
    std::istringstream in(bytes);
    return baresa::read_codes_npy(in, "c.npy", n);
  };
  CHECK(code(npy("(3,)", {1, 2, 3}), 3) == Eigen::Vector3d(1, 2, 3));
  CHECK(code(npy("(1, 3)", {1, 2, 3}), 3) == Eigen::Vector3d(1, 2, 3));
  CHECK(codes(npy("(2, 2)", {1, 2, 3, 4}), 2)[1] == Eigen::Vector2d(3, 4));
  CHECK(contains(input_error([&] { code(npy("(3,)", {1, 2, 3}), 4); }), "c.npy: expected a code of 4"));
  CHECK(contains(input_error([&] { code(npy("(2, 2)", {1, 2, 3, 4}), 2); }), "c.npy: expected a code"));
  CHECK(contains(input_error([&] { code(npy("(2,)", {1, std::nan("")}), 2); }), "non-finite"));
  CHECK(contains(input_error([&] { codes(npy("(0, 2)", {}), 2); }), "c.npy: expected codes"));
  CHECK(contains(input_error([&] { codes(npy("(2, 2)", {1, 2, 3, INFINITY}), 2); }), "row 1"));
  CHECK(contains(input_error([&] { code("not an npy file", 2); }), "c.npy"));
  CHECK(contains(input_error([&] { baresa::read_code_npy(asset("no_such_code.npy"), 2); }), "no_such_code.npy"));
}

TEST_CASE("json_input: typed accessors and the guard turn nlohmann exceptions into InputError") {
  namespace ji = baresa::json_input;
  const json j = json::parse(R"({"s": "x", "n": 2.5, "i": 3, "a": [1], "o": {}})");
  CHECK(ji::string_field(j, "s", "f") == "x");
  CHECK(ji::number_or(j, "n", 0, "f") == 2.5);
  CHECK(ji::integer_field(j, "i", "f") == 3);
  CHECK(ji::string_or(j, "missing", "d", "f") == "d");
  CHECK(contains(input_error([&] { ji::string_field(j, "n", "f.json"); }), "f.json: \"n\" must be a string, not number"));
  CHECK(contains(input_error([&] { ji::integer_field(j, "n", "f.json"); }), "\"n\" must be an integer"));
  CHECK(contains(input_error([&] { ji::number_or(j, "s", 0, "f.json"); }), "\"s\" must be a number"));
  CHECK(contains(input_error([&] { ji::array_field(j, "o", "f.json"); }), "\"o\" must be an array"));
  CHECK(contains(input_error([&] { ji::integer_field(j, "missing", "f.json"); }), "missing \"missing\""));
  // What escapes the typed checks (here a get<> of the wrong type) is still an InputError.
  const std::string msg = input_error([&] { ji::guarded("g.json", [&] { return j.at("s").get<int>(); }); });
  CHECK(contains(msg, "g.json: unexpected JSON content (type must be number, but is string)"));
  CHECK(contains(input_error([&] { ji::parse_text("{\"a\": ", "p.json"); }), "p.json: malformed JSON"));
  // Depth: max_depth levels parse, one more does not.
  const int d = ji::max_depth;
  CHECK_NOTHROW(ji::parse_text(std::string(d, '[') + std::string(d, ']'), "p.json"));
  CHECK(contains(input_error([&] { ji::parse_text(std::string(d + 1, '[') + std::string(d + 1, ']'), "p.json"); }),
                 "nested deeper than"));
}
