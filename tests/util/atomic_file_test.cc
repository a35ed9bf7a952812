#include "llctrack/util/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace {
namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() /
                  ("llctrack_atomic_" +
                   std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int CountEntries() const {
    int n = 0;
    for (auto it = fs::directory_iterator(dir_); it != fs::directory_iterator(); ++it) ++n;
    return n;
  }
};

TEST_F(AtomicFileTest, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomically(path, "first");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(ReadFileToString(path), "second");
  EXPECT_EQ(CountEntries(), 1);
}

TEST_F(AtomicFileTest, FailedWriterKeepsPreviousFile) {
  const fs::path path = dir_ / "out.png";
  WriteFileAtomically(path, "previous");
  EXPECT_THROW(WriteAtomicallyWith(path,
                                   [](const fs::path& tmp) {
                                     EXPECT_EQ(tmp.extension(), ".png");
                                     WriteFileAtomically(tmp, "partial");
                                     throw Error("writer failed");
                                   }),
               Error);
  EXPECT_EQ(ReadFileToString(path), "previous");
  EXPECT_EQ(CountEntries(), 1);
}

TEST_F(AtomicFileTest, MissingFolderIsAUserError) {
  EXPECT_THROW(WriteFileAtomically(dir_ / "no" / "such" / "x.txt", "x"), Error);
  EXPECT_THROW(ReadFileToString(dir_ / "absent.txt"), Error);
}

TEST_F(AtomicFileTest, StagedDirectoryAppearsOnlyOnCommit) {
  const fs::path out = dir_ / "clip";
  {
    StagedDirectory staged(out);
    WriteFileAtomically(staged.path() / "a.txt", "a");
    EXPECT_FALSE(fs::exists(out));
  }  // not committed: removed
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(CountEntries(), 0);
  {
    StagedDirectory staged(out);
    WriteFileAtomically(staged.path() / "b.txt", "b");
    staged.Commit();
  }
  EXPECT_EQ(ReadFileToString(out / "b.txt"), "b");
  {
    StagedDirectory staged(out);  // replacing an existing folder swaps it whole
    WriteFileAtomically(staged.path() / "c.txt", "c");
    staged.Commit();
  }
  EXPECT_FALSE(fs::exists(out / "b.txt"));
  EXPECT_TRUE(fs::exists(out / "c.txt"));
  EXPECT_EQ(CountEntries(), 1);
}

TEST_F(AtomicFileTest, JsonErrorsGiveLineAndColumn) {
  const fs::path path = dir_ / "bad.json";
  WriteFileAtomically(path, "{\n  \"a\": 1,\n  \"b\": ]\n}\n");
  try {
    ReadJsonFile(path.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json:3:"), std::string::npos) << e.what();
  }
  WriteJsonFile((dir_ / "ok.json").string(), {{"x", 1.5}});
  EXPECT_DOUBLE_EQ(RequireNumber(ReadJsonFile((dir_ / "ok.json").string()), "x", "ok.json"), 1.5);
  EXPECT_THROW(RequireNumber(ReadJsonFile((dir_ / "ok.json").string()), "y", "ok.json"), Error);
}

}  // namespace
}  // namespace llctrack
