#include "llctrack/util/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {
namespace fs = std::filesystem;

class SubprocessTest : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() /
                  ("llctrack_subprocess_" +
                   std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                   "_" + std::to_string(::getpid()));
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
};

// True while `pid` runs (a zombie, waiting for its reaper, counts as gone).
bool Running(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z';
}

TEST_F(SubprocessTest, ReportsExitCodeSignalAndOutput) {
  const fs::path log = dir_ / "log.txt";
  const ProcessResult ok = RunProcess({"/bin/sh", "-c", "echo hello; exit 3"}, log);
  EXPECT_EQ(ok.exit_code, 3);
  EXPECT_EQ(ok.Describe(), "exit code 3");
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "hello");
  const ProcessResult killed = RunProcess({"/bin/sh", "-c", "kill -SEGV $$"}, log);
  EXPECT_EQ(killed.signal, SIGSEGV);
  EXPECT_THROW(RunProcess({(dir_ / "no_such_program").string()}, log), Error);
}

// The copy runs, is 0755 whatever the source's mode, replaces a file at the
// destination and leaves no temporary; a missing source is an error naming it.
TEST_F(SubprocessTest, CopyExecutableMakesARunnableCopy) {
  const fs::path source = dir_ / "program";
  std::ofstream(source) << "#!/bin/sh\nexit 7\n";
  fs::permissions(source, fs::perms(0700));
  const fs::path copy = dir_ / "out" / "bin" / "program";
  fs::create_directories(copy.parent_path());
  std::ofstream(copy) << "stale";
  EXPECT_EQ(CopyExecutable(source, copy), copy);
  EXPECT_EQ(fs::status(copy).permissions(), fs::perms(0755));
  EXPECT_EQ(RunProcess({copy.string()}, dir_ / "log.txt").exit_code, 7);
  EXPECT_EQ(std::distance(fs::directory_iterator(copy.parent_path()), fs::directory_iterator()), 1);
  try {
    CopyExecutable(dir_ / "missing", dir_ / "out" / "bin" / "other");
    ADD_FAILURE() << "no error for a missing source";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("missing"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "bin" / "other"));
}

// The parent killed with SIGKILL (no chance to clean up): its child gets
// SIGTERM from the kernel and does not live on as an orphan.
TEST_F(SubprocessTest, AChildDoesNotOutliveItsParent) {
  const fs::path pid_file = dir_ / "child.pid";
  const pid_t parent = ::fork();
  if (parent == 0) {
    RunProcess({"/bin/sh", "-c", "echo $$ > " + pid_file.string() + "; exec sleep 60"},
               dir_ / "log.txt");
    _exit(0);
  }
  pid_t child = 0;
  for (int i = 0; i < 200 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::ifstream in(pid_file);
    in >> child;
  }
  ASSERT_GT(child, 0);
  ASSERT_TRUE(Running(child));
  ::kill(parent, SIGKILL);
  ::waitpid(parent, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    gone = !Running(child);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  EXPECT_TRUE(gone) << "child " << child << " outlived its parent";
  if (!gone) ::kill(child, SIGKILL);
}

}  // namespace
}  // namespace llctrack
