// Outputs that appear whole or not at all: AtomicFile (unnamed O_TMPFILE or a hidden named file),
// AtomicFolder (a folder replaced as a whole), and what SIGINT, SIGTERM, SIGHUP and SIGKILL leave
// behind. The signals are raised in a forked child at a known point, so nothing depends on timing.
#include <cloudcurves/core/error.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/atomic_file.h"
#include "io/atomic_folder.h"
#include "support/temp_dir.h"

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

using namespace cloudcurves;
using io_detail::AtomicFile;
using io_detail::AtomicFolder;
namespace fs = std::filesystem;

namespace {

using test::read_text;
using test::TempDir;

std::set<std::string> entries(const std::string& folder) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) names.insert(e.path().filename().string());
  return names;
}

bool filesystem_has_tmpfile(const std::string& folder) {
#ifdef O_TMPFILE
  const int fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY, 0600);
  if (fd < 0) return false;
  ::close(fd);
  return ::access("/proc/self/fd", X_OK) == 0;
#else
  (void)folder;
  return false;
#endif
}

// Runs `body` in a child process and returns the signal that ended it (0 if it exited).
template <typename F>
int signal_ending(F&& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
}

// Runs `body` in a child process and returns its exit code (-1 if a signal ended it).
template <typename F>
int exit_code(F&& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::vector<std::string> kNames = {"a.txt", "b.txt", "c.txt"};

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

TEST(AtomicFile, CommitPutsTheWholeFileInPlaceAndNothingElse) {
  TempDir dir;
  for (auto temporary : {AtomicFile::Temporary::unnamed_if_possible, AtomicFile::Temporary::named}) {
    const std::string path = dir.path("out.txt");
    write_file(path, "old");
    {
      AtomicFile file(path, true, temporary);
      file.stream() << std::string(3 << 20, 'x');  // several buffers' worth
      EXPECT_EQ(read_text(path), "old");
      file.commit();
    }
    EXPECT_EQ(read_text(path), std::string(3 << 20, 'x'));
    EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out.txt"});
    fs::remove(path);
  }
}

TEST(AtomicFile, WithoutCommitTheTargetStaysAsItWas) {
  TempDir dir;
  const std::string path = dir.path("out.txt");
  write_file(path, "old");
  for (auto temporary : {AtomicFile::Temporary::unnamed_if_possible, AtomicFile::Temporary::named}) {
    AtomicFile file(path, true, temporary);
    file.stream() << "new";
  }
  EXPECT_EQ(read_text(path), "old");
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out.txt"});
}

TEST(AtomicFile, UnnamedTemporaryShowsNoNameWhileWriting) {
  TempDir dir;
  if (!filesystem_has_tmpfile(dir.path(""))) GTEST_SKIP() << "no O_TMPFILE here; the named fallback is tested";
  AtomicFile file(dir.path("out.txt"));
  EXPECT_TRUE(file.unnamed());
  file.stream() << "data";
  file.stream().flush();
  EXPECT_EQ(dir.file_count(), 0u);
  file.commit();
  EXPECT_EQ(read_text(dir.path("out.txt")), "data");
}

TEST(AtomicFile, NothingIsLeftAfterSigkill) {
  TempDir dir;
  if (!filesystem_has_tmpfile(dir.path(""))) GTEST_SKIP() << "no O_TMPFILE here: a SIGKILL can leave the named file";
  const std::string path = dir.path("out.txt");
  write_file(path, "old");
  const int signal = signal_ending([&] {
    AtomicFile file(path);
    file.stream() << std::string(1 << 20, 'x');
    file.stream().flush();
    ::raise(SIGKILL);
  });
  EXPECT_EQ(signal, SIGKILL);
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out.txt"});
  EXPECT_EQ(read_text(path), "old");
}

TEST(AtomicFile, NamedTemporaryIsRemovedOnSigintSigtermSighup) {
  TempDir dir;
  const std::string path = dir.path("out.txt");
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const int signal = signal_ending([&] {
      AtomicFile file(path, true, AtomicFile::Temporary::named);
      file.stream() << "partial";
      file.stream().flush();
      if (entries(dir.path("")).size() != 1) ::_exit(3);  // the hidden file must exist here
      ::raise(sig);
    });
    EXPECT_EQ(signal, sig) << "the child ends by the signal itself, exit status 128 + signal";
    EXPECT_EQ(dir.file_count(), 0u) << "signal " << sig;
  }
}

TEST(AtomicFile, AFullDiskIsReportedAndLeavesTheOldFile) {
  // A file size limit makes write() fail as a full disk does (EFBIG instead of ENOSPC).
  TempDir dir;
  const std::string path = dir.path("out.txt");
  write_file(path, "old");
  for (auto temporary : {AtomicFile::Temporary::unnamed_if_possible, AtomicFile::Temporary::named}) {
    const int code = exit_code([&] {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{64 << 10, 64 << 10};
      ::setrlimit(RLIMIT_FSIZE, &limit);
      int result = 5;  // no error at all
      {
        AtomicFile file(path, true, temporary);
        file.stream() << std::string(1 << 20, 'x');
        try {
          file.commit();
        } catch (const Error& e) {
          result = std::string(e.what()).find(path + ": write failed: File too large") == 0 ? 0 : 4;
        }
      }  // the destructor's clean-up, which _exit would skip
      ::_exit(result);
    });
    EXPECT_EQ(code, 0) << "4: another message, 5: no error";
    EXPECT_EQ(read_text(path), "old");
    EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out.txt"});
  }
}

TEST(AtomicFolder, CommitReplacesTheFolderAsAWhole) {
  TempDir dir;
  const std::string out = dir.path("out");
  fs::create_directory(out);
  write_file(out + "/a.txt", "old a");
  write_file(out + "/c.txt", "old c, not written again");
  {
    AtomicFolder folder(out, kNames);
    write_file(folder.staging() + "/a.txt", "new a");
    write_file(folder.staging() + "/b.txt", "new b");
    EXPECT_EQ(read_text(out + "/a.txt"), "old a");  // nothing changes until commit
    folder.commit();
  }
  EXPECT_EQ(entries(out), (std::set<std::string>{"a.txt", "b.txt"}));  // c.txt went with the old run
  EXPECT_EQ(read_text(out + "/a.txt"), "new a");
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out"});  // no staging folder left
}

TEST(AtomicFolder, AFailedRunLeavesTheOldFolderUntouched) {
  TempDir dir;
  const std::string out = dir.path("out");
  fs::create_directory(out);
  write_file(out + "/a.txt", "old a");
  write_file(out + "/b.txt", "old b");
  {
    AtomicFolder folder(out, kNames);
    write_file(folder.staging() + "/a.txt", "new a");  // then an exception: no commit
  }
  EXPECT_EQ(read_text(out + "/a.txt"), "old a");
  EXPECT_EQ(read_text(out + "/b.txt"), "old b");
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out"});
}

TEST(AtomicFolder, MakesANewFolderAndItsParents) {
  TempDir dir;
  AtomicFolder folder(dir.path("new/"), kNames);
  write_file(folder.staging() + "/a.txt", "a");
  folder.commit();
  EXPECT_EQ(entries(dir.path("new")), std::set<std::string>{"a.txt"});
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"new"});
  AtomicFolder nested(dir.path("p/q/out"), kNames);
  nested.commit();
  EXPECT_TRUE(fs::is_directory(dir.path("p/q/out")));
}

TEST(AtomicFolder, RefusesAFolderHoldingOtherFilesAndTouchesNothing) {
  TempDir dir;
  const std::string out = dir.path("out");
  fs::create_directory(out);
  write_file(out + "/scan.ply", "mine");
  try {
    AtomicFolder folder(out, kNames);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 'scan.ply'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text(out + "/scan.ply"), "mine");
  EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out"});
  write_file(dir.path("file"), "x");
  EXPECT_THROW(AtomicFolder(dir.path("file"), kNames), Error);
}

TEST(AtomicFolder, SignalsLeaveTheOldFolderAndNoStaging) {
  TempDir dir;
  const std::string out = dir.path("out");
  fs::create_directory(out);
  write_file(out + "/a.txt", "old a");
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const int signal = signal_ending([&] {
      AtomicFolder folder(out, kNames);
      write_file(folder.staging() + "/a.txt", "new a");
      {
        AtomicFile b(folder.staging() + "/b.txt", true, AtomicFile::Temporary::named);
        b.stream() << "half of b";
        b.stream().flush();
        ::raise(sig);
      }
    });
    EXPECT_EQ(signal, sig);
    EXPECT_EQ(entries(dir.path("")), std::set<std::string>{"out"}) << "signal " << sig;
    EXPECT_EQ(entries(out), std::set<std::string>{"a.txt"});
    EXPECT_EQ(read_text(out + "/a.txt"), "old a");
  }
}

TEST(AtomicFolder, AStagingFolderLeftBySigkillIsRemovedNextTime) {
  TempDir dir;
  const std::string out = dir.path("out");
  const int signal = signal_ending([&] {
    AtomicFolder folder(out, kNames);
    write_file(folder.staging() + "/a.txt", "new a");
    ::raise(SIGKILL);
  });
  EXPECT_EQ(signal, SIGKILL);
  ASSERT_EQ(dir.file_count(), 1u);  // the staging folder of the killed run
  {
    AtomicFolder folder(out, kNames);  // its process is gone: removed
    EXPECT_EQ(dir.file_count(), 1u);   // only this run's staging folder
  }
  EXPECT_EQ(dir.file_count(), 0u);
}
