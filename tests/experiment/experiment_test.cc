#include "llctrack/experiment/experiment.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace llctrack {
namespace {

TEST(UniqueClipNamesTest, StemsUnlessTwoClipsShareOne) {
  EXPECT_EQ(UniqueClipNames({"a/39_01.amc", "a/39_02.amc"}),
            (std::vector<std::string>{"39_01", "39_02"}));
  // Same file name in two folders: each named by its folder too.
  EXPECT_EQ(UniqueClipNames({"x/a/39_01.amc", "x/b/39_01.bvh", "x/a/39_02.amc"}),
            (std::vector<std::string>{"a-39_01", "b-39_01", "39_02"}));
  // Folders of one name as well: numbered.
  const std::vector<std::string> names =
      UniqueClipNames({"x/a/39_01.amc", "y/a/39_01.amc", "z/a/39_01.amc"});
  EXPECT_EQ(names, (std::vector<std::string>{"a-39_01", "a-39_01-2", "a-39_01-3"}));
}

TEST(UniqueClipNamesTest, NamesAreDistinctForAnyInput) {
  const std::vector<std::string> clips = {"p/q/1_1.amc", "p/q/1_1.bvh", "r/q/1_1.amc",
                                          "q-1_1.amc",   "1_1.amc",     "q/1_1.amc"};
  const std::vector<std::string> names = UniqueClipNames(clips);
  ASSERT_EQ(names.size(), clips.size());
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), clips.size());
}

TEST(ExperimentOptionsTest, CheckRefusesAPlanTrackWouldRefuse) {
  ExperimentOptions options;
  options.model = "model.json";
  options.clips = {"a/39_01.amc"};
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  auto refused = [&](auto change, const std::string& expected) {
    ExperimentOptions bad = options;
    change(bad);
    std::string error;
    EXPECT_FALSE(bad.Check(&error)) << expected;
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  };
  refused([](ExperimentOptions& o) { o.resolution = "160x160"; }, "4:3");
  refused([](ExperimentOptions& o) { o.resolution = "4x3"; }, "outside 8x8");
  refused([](ExperimentOptions& o) { o.likelihood = "exact"; }, "unknown likelihood");
  refused([](ExperimentOptions& o) { o.jobs = kMaxExperimentJobs + 1; }, "jobs");
  refused([](ExperimentOptions& o) { o.cameras = kMaxExperimentCameras + 1; }, "cameras");
  refused([](ExperimentOptions& o) { o.clips.push_back("a/../a/39_01.amc"); }, "given twice");
  options.resolution = "320x240";
  options.likelihood = "analytic";
  EXPECT_TRUE(options.Check(&why)) << why;
}

// Experiment methods: the track methods, each with -online, and mht-paper;
// their track method and flags.
TEST(ExperimentMethodsTest, VariantsNameTheirTrackMethodAndFlags) {
  for (const char* method : {"mht", "pf", "apf", "gplvm-pf"}) {
    EXPECT_TRUE(IsExperimentMethod(method)) << method;
    EXPECT_TRUE(IsExperimentMethod(std::string(method) + "-online")) << method;
    EXPECT_EQ(ExperimentTrackMethod(std::string(method) + "-online"), method);
    EXPECT_EQ(ExperimentTrackMethod(method), method);
    EXPECT_TRUE(ExperimentMethodTrackFlags(method).empty()) << method;
    EXPECT_EQ(ExperimentMethodTrackFlags(std::string(method) + "-online"),
              std::vector<std::string>{"--online"});
  }
  EXPECT_TRUE(IsExperimentMethod("mht-paper"));
  EXPECT_EQ(ExperimentTrackMethod("mht-paper"), "mht");
  EXPECT_EQ(ExperimentMethodTrackFlags("mht-paper"),
            (std::vector<std::string>{"--mht-variant", "paper"}));
  for (const char* bad : {"-online", "pf-paper", "mht-online-online", "online", "mht:online"}) {
    EXPECT_FALSE(IsExperimentMethod(bad)) << bad;
  }
  ExperimentOptions options;
  options.model = "m.json";
  options.clips = {"a.amc"};
  options.methods = {"mht", "apf-online", "mht-paper"};
  std::string error;
  EXPECT_TRUE(options.Check(&error)) << error;
  options.methods = {"mht-offline"};
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("unknown method 'mht-offline'"), std::string::npos) << error;
}

}  // namespace
}  // namespace llctrack
