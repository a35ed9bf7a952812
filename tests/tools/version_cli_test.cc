// `llctrack --version` names the commit the binary was built from, also
// from a copy of the binary outside the source tree (experiment's
// results.json records the same commit, ProvenanceJson).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_fixture.h"
#include "llctrack/experiment/cross_subject.h"
#include "llctrack/util/build_info.h"

namespace llctrack::testing {
namespace {

TEST(VersionCli, ACopiedBinaryStillNamesItsCommit) {
  const BuildInfo& build = CurrentBuild();
  ASSERT_NE(build.commit, "");
  const fs::path scratch =
      fs::temp_directory_path() / ("llctrack_version_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  const fs::path copy = scratch / "llctrack";
  fs::copy_file(CliPath(), copy, fs::copy_options::overwrite_existing);
  const std::string out_file = (scratch / "out.txt").string();
  ASSERT_EQ(
      std::system(
          ("cd " + scratch.string() + " && ./llctrack --version >" + out_file + " 2>&1").c_str()),
      0);
  const std::string printed = ReadText(out_file);
  EXPECT_NE(printed.find("llctrack " + build.version + " (commit " + build.commit),
            std::string::npos)
      << printed;
  EXPECT_EQ(ProvenanceJson()["commit"], build.commit);
  EXPECT_EQ(ProvenanceJson()["dirty"], build.dirty);
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace llctrack::testing
