// Outputs never destroy what is not theirs: regular files are replaced atomically, symbolic
// links are written through, devices and FIFOs are written in place or refused.
#include <doctest/doctest.h>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/error.hpp>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

TEST_CASE("atomic writes: a new file, a replaced file keeps its mode, no temporary left") {
  const std::string dir = test::scratch_dir("atomic-regular");
  const std::string p = dir + "/a.txt";
  write_file_atomically(p, "one");
  CHECK(test::read_file(p) == "one");
  ::chmod(p.c_str(), 0640);
  write_file_atomically(p, "two");
  CHECK(test::read_file(p) == "two");
  struct stat st;
  REQUIRE(::stat(p.c_str(), &st) == 0);
  CHECK((st.st_mode & 07777) == 0640);
  {  // destroyed without commit: the old content stays, the temporary goes
    AtomicFile f(p);
    f.stream() << "three";
  }
  CHECK(test::read_file(p) == "two");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.exists();
  CHECK(entries == 1);
  CHECK_THROWS_AS(write_file_atomically(dir + "/no/such/folder/x.txt", "x"), InputError);
  CHECK_THROWS_AS(write_file_atomically(dir, "x"), InputError);  // a directory
  CHECK(fs::is_directory(dir));
  fs::remove_all(dir);
}

TEST_CASE("atomic writes follow symbolic links and keep them") {
  const std::string dir = test::scratch_dir("atomic-link");
  write_file_atomically(dir + "/target.txt", "old");
  fs::create_symlink("target.txt", dir + "/link.txt");  // relative link
  fs::create_directories(dir + "/sub");
  fs::create_symlink("../link.txt", dir + "/sub/link2.txt");  // a chain of two
  write_file_atomically(dir + "/sub/link2.txt", "new");
  CHECK(fs::is_symlink(dir + "/link.txt"));
  CHECK(fs::is_symlink(dir + "/sub/link2.txt"));
  CHECK(test::read_file(dir + "/target.txt") == "new");
  // A dangling link creates its target.
  fs::create_symlink(dir + "/made.txt", dir + "/dangling.txt");
  write_file_atomically(dir + "/dangling.txt", "made");
  CHECK(fs::is_symlink(dir + "/dangling.txt"));
  CHECK(test::read_file(dir + "/made.txt") == "made");
  fs::remove_all(dir);
}

TEST_CASE("a character device is written in place and stays a device") {
  struct stat before;
  REQUIRE(::stat("/dev/null", &before) == 0);
  REQUIRE(S_ISCHR(before.st_mode));
  AtomicFile f("/dev/null");
  CHECK(f.in_place());
  f.stream() << "discarded";
  f.commit();
  check_output_file("/dev/null");
  struct stat after;
  REQUIRE(::stat("/dev/null", &after) == 0);
  CHECK(S_ISCHR(after.st_mode));
  CHECK(after.st_rdev == before.st_rdev);
  // A test-made node where we may create one (root): written in place, not replaced.
  const std::string dir = test::scratch_dir("atomic-dev");
  const std::string node = dir + "/null";
  if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    write_file_atomically(node, "x");
    struct stat st;
    REQUIRE(::lstat(node.c_str(), &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
    CHECK(st.st_rdev == makedev(1, 3));
  } else {
    MESSAGE("SKIP: mknod not permitted here; /dev/null checked only");
  }
  fs::remove_all(dir);
}

TEST_CASE("a FIFO is written in place when read, refused when nobody reads it") {
  const std::string dir = test::scratch_dir("atomic-fifo");
  const std::string fifo = dir + "/pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_AS(write_file_atomically(fifo, "nobody listens"), InputError);  // does not block
  CHECK_THROWS_AS(check_output_file(fifo), InputError);
  std::string got;
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char buf[64];
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof buf)) > 0) got.append(buf, static_cast<size_t>(n));
    ::close(fd);
  });
  // The reader opens asynchronously: retry until it is there (the writer never blocks).
  bool written = false;
  for (int i = 0; i < 500 && !written; ++i) {
    try {
      write_file_atomically(fifo, "through the pipe");
      written = true;
    } catch (const InputError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  reader.join();
  CHECK(written);
  CHECK(got == "through the pipe");
  struct stat st;
  REQUIRE(::lstat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  fs::remove_all(dir);
}

TEST_CASE("up-front output checks create nothing") {
  const std::string dir = test::scratch_dir("atomic-check");
  check_output_file(dir + "/new.png");
  CHECK(!fs::exists(dir + "/new.png"));
  CHECK_THROWS_AS(check_output_file(dir + "/missing/new.png"), InputError);
  CHECK_THROWS_AS(check_output_file(dir), InputError);
  check_output_directory(dir + "/a/b/c");
  CHECK(!fs::exists(dir + "/a"));
  write_file_atomically(dir + "/file", "x");
  CHECK_THROWS_AS(check_output_directory(dir + "/file"), InputError);
  CHECK_THROWS_AS(check_output_directory(dir + "/file/sub"), InputError);
  CHECK_THROWS_AS(check_output_directory("/proc/baresa-no-such/ids"), InputError);
  CHECK_THROWS_AS(check_output_file("/proc/baresa-no-such.png"), InputError);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.exists();
  CHECK(entries == 1);
  fs::remove_all(dir);
}
