// The build's record of its source: the project's version, and the commit
// of the source tree it was built from, checked against git itself.
#include "llctrack/util/build_info.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

#include "test_paths.h"

namespace llctrack {
namespace {

// The first line `command` prints, or "" when it fails.
std::string FirstLine(const std::string& command) {
  FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r");
  if (pipe == nullptr) return "";
  char buffer[256] = {};
  std::string line = std::fgets(buffer, sizeof(buffer), pipe) ? buffer : "";
  if (pclose(pipe) != 0) return "";
  return line.substr(0, line.find('\n'));
}

TEST(BuildInfo, RecordsTheVersionAndTheSourceCommit) {
  const BuildInfo& build = CurrentBuild();
  EXPECT_EQ(build.version, LLCTRACK_VERSION);
  const std::string source = LLCTRACK_SOURCE_DIR;
  const std::string top = FirstLine("git -C '" + source + "' rev-parse --show-toplevel");
  if (top.empty() ||
      std::filesystem::weakly_canonical(top) != std::filesystem::weakly_canonical(source)) {
    // Not built from a git work tree (e.g. a tarball): the commit is
    // LLCTRACK_COMMIT's, or unknown.
    EXPECT_FALSE(build.commit.empty());
    EXPECT_FALSE(build.dirty);
    return;
  }
  // A commit of this repository (HEAD when built; HEAD may have moved on
  // since, without a rebuild).
  EXPECT_TRUE(std::regex_match(build.commit, std::regex("[0-9a-f]{40}"))) << build.commit;
  EXPECT_EQ(FirstLine("git -C '" + source + "' cat-file -t " + build.commit), "commit")
      << build.commit;
}

}  // namespace
}  // namespace llctrack
