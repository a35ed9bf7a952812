#include "llctrack/util/output_guard.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {
namespace fs = std::filesystem;

class OutputGuardTest : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() /
                  ("llctrack_guard_" +
                   std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                   "_" + std::to_string(::getpid()));
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Touch(const fs::path& path, const std::string& text = "data") {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path;
  }
  std::set<std::string> Listing() const {
    std::set<std::string> names;
    for (const auto& entry : fs::recursive_directory_iterator(dir_))
      names.insert(fs::relative(entry.path(), dir_).string());
    return names;
  }
  // The message of the Error that `add` throws ("" when it throws none).
  static std::string ErrorOf(const std::function<void()>& add) {
    try {
      add();
    } catch (const Error& error) {
      return error.what();
    }
    return "";
  }
};

TEST_F(OutputGuardTest, RefusesAFolderThatIsOrHoldsAnInput) {
  const fs::path video = Touch(dir_ / "clip" / "cam0" / "video.mp4");
  OutputGuard guard("track", {{"--video", video}});
  const std::string holds = ErrorOf([&] { guard.AddFolder("--out", dir_ / "clip"); });
  EXPECT_NE(holds.find("--out " + (dir_ / "clip").string() + ": holds the input --video"),
            std::string::npos)
      << holds;
  // Through another spelling of the same folder.
  const std::string dotted =
      ErrorOf([&] { guard.AddFolder("--out", dir_ / "clip" / "cam0" / ".." / "cam0/"); });
  EXPECT_NE(dotted.find("holds the input --video"), std::string::npos) << dotted;
  const std::string is = ErrorOf([&] { guard.AddFile("--report", video); });
  EXPECT_NE(is.find("is also the input --video"), std::string::npos) << is;
  EXPECT_TRUE(fs::exists(video));
}

TEST_F(OutputGuardTest, RefusesAFileWhereAFolderGoesAndTheReverse) {
  const fs::path file = Touch(dir_ / "notes.txt");
  OutputGuard guard("synth", {});
  EXPECT_NE(ErrorOf([&] { guard.AddFolder("--out", file); }).find("is an existing file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { guard.AddFile("--out", dir_); }).find("is a folder"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { guard.AddFolder("--out", file / "below"); }).find("is a file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              guard.AddFile("--report", dir_ / "missing" / "r.json");
            }).find("does not exist"),
            std::string::npos);
  EXPECT_EQ(Listing(), std::set<std::string>{"notes.txt"});
}

TEST_F(OutputGuardTest, OnlyAPreviousOutputOfTheSameCommandIsReplaced) {
  Touch(dir_ / "mine" / "thesis.tex");
  Touch(dir_ / "old_track" / "track.json");
  WriteOutputMarker(dir_ / "old_track", "track");
  Touch(dir_ / "old_experiment" / "experiment.json");
  fs::create_directories(dir_ / "empty");
  {
    OutputGuard guard("synth", {});
    const std::string mine = ErrorOf([&] { guard.AddFolder("--out", dir_ / "mine"); });
    EXPECT_NE(mine.find("not an output of llctrack synth (no .llctrack-synth in it)"),
              std::string::npos)
        << mine;
    // Another command's output is not this command's.
    EXPECT_NE(ErrorOf([&] { guard.AddFolder("--out", dir_ / "old_track"); }), "");
    EXPECT_EQ(ErrorOf([&] { guard.AddFolder("--out", dir_ / "empty"); }), "");
  }
  OutputGuard track("track", {});
  EXPECT_EQ(ErrorOf([&] { track.AddFolder("--out", dir_ / "old_track"); }), "");
  OutputGuard experiment("experiment", {});
  EXPECT_EQ(
      ErrorOf([&] { experiment.AddFolder("--out", dir_ / "old_experiment", {"experiment.json"}); }),
      "");
}

TEST_F(OutputGuardTest, ASecondWriterOfTheSameOutputFailsAtOnce) {
  OutputGuard first("track", {});
  first.AddFolder("--out", dir_ / "out");
  const fs::path lock = dir_ / ".out.llctrack-lock";
  ASSERT_TRUE(fs::exists(lock));
  // flock(2) locks belong to an open file description: a second guard in
  // this process conflicts like another process would.
  OutputGuard second("track", {});
  const std::string busy = ErrorOf([&] { second.AddFolder("--out", dir_ / "out"); });
  EXPECT_NE(busy.find("another llctrack (pid " + std::to_string(::getpid()) + ") is writing it"),
            std::string::npos)
      << busy;
  // And so does a child process.
  const pid_t child = ::fork();
  if (child == 0) {
    OutputGuard other("track", {});
    _exit(ErrorOf([&] { other.AddFolder("--out", dir_ / "out"); }).empty() ? 1 : 0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

TEST_F(OutputGuardTest, AStaleLockIsTakenOverAndNothingIsLeftBehind) {
  Touch(dir_ / ".out.llctrack-lock", "999999\n");  // left by a killed run
  {
    OutputGuard guard("synth", {});
    EXPECT_EQ(ErrorOf([&] { guard.AddFolder("--out", dir_ / "a" / "b" / "out"); }), "");
    EXPECT_EQ(ErrorOf([&] { guard.AddFolder("--out", dir_ / "out"); }), "");
    EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b"));
  }
  // The lock files are gone, and so are the parents made for an output that
  // was never written.
  EXPECT_TRUE(Listing().empty()) << *Listing().begin();
}

TEST_F(OutputGuardTest, OutputsOfOneCommandMustNotOverlap) {
  OutputGuard guard("learn", {});
  guard.AddFile("--out", dir_ / "model.json");
  EXPECT_NE(ErrorOf([&] { guard.AddFile("--report", dir_ / "model.json"); }).find("overlaps"),
            std::string::npos);
}

TEST_F(OutputGuardTest, MarkerIsAnEmptyDotFile) {
  WriteOutputMarker(dir_, "experiment");
  EXPECT_TRUE(fs::exists(dir_ / ".llctrack-experiment"));
  EXPECT_EQ(fs::file_size(dir_ / ".llctrack-experiment"), 0u);
  EXPECT_THROW(WriteOutputMarker(dir_ / "missing", "track"), Error);
}

}  // namespace
}  // namespace llctrack
