// The batch scheduler (batch/batch.hpp): items, shards, claims, the fingerprint manifest,
// failure records and job statuses, on a scratch folder.
#include <doctest/doctest.h>

#include <baresa/batch/batch.hpp>
#include <baresa/core/error.hpp>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

std::string host() {
  char h[256] = {0};
  ::gethostname(h, sizeof h - 1);
  return h;
}

// The pid of a process that has exited and been reaped: no such process any more.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

}  // namespace

TEST_CASE("batch items: files as given, folders filtered and sorted, colliding names refused") {
  const std::string d = test::scratch_dir("batch-items");
  for (const char* f : {"b.PLY", "a.obj", "a_registration.obj", "notes.txt"}) std::ofstream(d + "/" + f) << "x";
  fs::create_directories(d + "/sub.obj");  // a folder is never an item
  const auto items = batch::collect({d}, {".obj", ".ply"}, "_registration");
  REQUIRE(items.size() == 2);
  CHECK(items[0].name == "a");
  CHECK(items[1].name == "b");
  CHECK(items[1].input == d + "/b.PLY");
  CHECK(batch::collect({d + "/notes.txt"}, {".obj"}, "").at(0).name == "notes");  // a file as given
  CHECK_THROWS_WITH_AS(batch::collect({d, d + "/a.obj"}, {".obj"}, ""), doctest::Contains("share the name 'a'"),
                       InputError);
  fs::remove_all(d);
}

TEST_CASE("batch shards: I/N owns jobs i % N == I; SLURM variables; malformed values refused") {
  const batch::Shard s = batch::parse_shard("1/3", "--shard");
  CHECK(s.index == 1);
  CHECK(s.count == 3);
  std::vector<int> owned;
  for (int i = 0; i < 8; ++i)
    if (s.owns(static_cast<std::size_t>(i))) owned.push_back(i);
  CHECK(owned == std::vector<int>{1, 4, 7});
  for (const char* bad : {"3/3", "1", "a/2", "-1/2", "1/0", "1/2/3", ""})
    CHECK_THROWS_AS(batch::parse_shard(bad, "--shard"), InputError);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  CHECK(batch::shard_from_environment().count == 1);
  ::setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "5", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  const batch::Shard e = batch::shard_from_environment();
  CHECK(e.index == 2);
  CHECK(e.count == 4);
  ::setenv("SLURM_ARRAY_TASK_ID", "9", 1);  // 9 - 5 = 4 is not below 4
  CHECK_THROWS_AS(batch::shard_from_environment(), InputError);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
}

TEST_CASE("batch claims: exclusive while held, released on destruction, a dead process's claim taken over") {
  const std::string d = test::scratch_dir("batch-claims");
  const std::string path = d + "/job.claim";
  std::string holder;
  {
    auto first = batch::Claim::acquire(path, &holder);
    REQUIRE(first);
    CHECK(fs::exists(path));
    CHECK_FALSE(batch::Claim::acquire(path, &holder));  // held by this (live) process
    CHECK(holder == host() + " pid " + std::to_string(::getpid()));
  }
  CHECK_FALSE(fs::exists(path));  // released
  std::ofstream(path) << host() << " " << dead_pid() << "\n";
  CHECK(batch::Claim::acquire(path, &holder));  // stale: taken over
  std::ofstream(path) << "another-host 1\n";  // a claim on another host is never judged stale
  CHECK_FALSE(batch::Claim::acquire(path, &holder));
  CHECK(holder == "another-host pid 1");
  fs::remove_all(d);
}

TEST_CASE("batch folder: the manifest records kind and fingerprint and refuses others") {
  const std::string d = test::scratch_dir("batch-folder") + "/out";
  batch::open_folder(d, "register", "00aa", nlohmann::json::object({{"model", "m1"}}));
  CHECK(fs::exists(d + "/batch.json"));
  CHECK_NOTHROW(batch::open_folder(d, "register", "00aa"));  // the same: resume
  CHECK_THROWS_WITH_AS(batch::open_folder(d, "register", "11bb"),
                       doctest::Contains("a batch of another model (m1), fingerprint 00aa; this model's is 11bb"),
                       InputError);
  CHECK_THROWS_WITH_AS(batch::open_folder(d, "transfer", "00aa"), doctest::Contains("a batch of 'register'"),
                       InputError);
  const std::string foreign = d + "-foreign";
  fs::create_directories(foreign);
  std::ofstream(foreign + "/photo.jpg") << "x";
  CHECK_THROWS_WITH_AS(batch::open_folder(foreign, "register", "00aa"), doctest::Contains("not a batch folder"),
                       InputError);
  CHECK_FALSE(fs::exists(foreign + "/batch.json"));
  fs::remove_all(fs::path(d).parent_path());
}

TEST_CASE("batch statuses: done, failed with the reason, running, pending, unreadable") {
  const std::string d = test::scratch_dir("batch-status");
  const std::vector<batch::Item> items = {{"in/a", "a"}, {"in/b", "b"}, {"in/c", "c"}, {"in/d", "d"}, {"in/e", "e"}};
  fs::create_directories(d + "/a");
  std::ofstream(d + "/a/result.json") << R"({"energy": 1.5})";
  batch::record_failure(d, "b", "in/b: no faces");
  std::ofstream(d + "/c.claim") << "h 1\n";
  fs::create_directories(d + "/e");
  std::ofstream(d + "/e/result.json") << "{ truncated";
  const auto s = batch::statuses(d, items);
  REQUIRE(s.size() == 5);
  CHECK(s[0].status == "done");
  CHECK(s[0].result_json.find("1.5") != std::string::npos);
  CHECK(s[1].status == "failed");
  CHECK(s[1].reason == "in/b: no faces");
  CHECK(s[2].status == "running");
  CHECK(s[3].status == "pending");
  CHECK(s[4].status == "unreadable");
  batch::clear_failure(d, "b");
  CHECK_FALSE(batch::failure(d, "b"));
  CHECK(batch::statuses(d, items)[1].status == "pending");
  fs::remove_all(d);
}
