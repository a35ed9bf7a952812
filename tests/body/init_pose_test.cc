#include "llctrack/body/init_pose.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "body_test_util.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::AssetPath;
using ::testing::HasSubstr;
using testing::MakeStickSkeleton;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_body_init_test");
  return scratch.File(name);
}

TEST(InitPose, RoundTripsAFrameOfCmuData) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/39/39_07.amc"));
  const auto pose = PoseParameterization::ForSkeleton(motion.skeleton);
  const PoseState state = pose.FromChannels(motion.frames.row(0).transpose());
  const std::string path = TempPath("init.json");
  WriteInitJson(path, state, pose);
  const PoseState back = ReadInitJson(path, pose);
  EXPECT_EQ(back.pelvis_mm, state.pelvis_mm);
  EXPECT_EQ(back.heading_rad, state.heading_rad);
  EXPECT_EQ(back.y, state.y);
  // Components are named in the file.
  const nlohmann::json json = InitPoseToJson(state, pose);
  EXPECT_EQ(json["y_rad"]["ltibia.rx"].get<double>(), state.y[pose.ComponentIndex("ltibia.rx")]);
}

class MalformedInit : public ::testing::Test {
 protected:
  MalformedInit() : pose_(PoseParameterization::ForSkeleton(MakeStickSkeleton())) {
    PoseState state;
    state.pelvis_mm = {10, 950, -20};
    state.heading_rad = 0.5;
    state.y = Eigen::VectorXd::LinSpaced(pose_.Dims(), -0.5, 0.5);
    good_ = InitPoseToJson(state, pose_);
  }
  void ExpectError(const nlohmann::json& json, const std::string& fragment) {
    try {
      InitPoseFromJson(json, pose_, "init.json");
      ADD_FAILURE() << "no error; expected '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("init.json: ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(fragment)) << e.what();
    }
  }
  PoseParameterization pose_;
  nlohmann::json good_;
};

TEST_F(MalformedInit, GoodOneParses) {
  const PoseState state = InitPoseFromJson(good_, pose_, "init.json");
  EXPECT_EQ(state.y.size(), pose_.Dims());
  EXPECT_EQ(state.pelvis_mm, Eigen::Vector3d(10, 950, -20));
}

TEST_F(MalformedInit, MissingKeys) {
  for (const char* key : {"format", "version", "pelvis_mm", "heading_rad", "y_rad"}) {
    nlohmann::json j = good_;
    j.erase(key);
    ExpectError(j, std::string("key '") + key + "' missing");
  }
  nlohmann::json j = good_;
  j["y_rad"].erase("lfemur.ry");
  ExpectError(j, "lacks component 'lfemur.ry' (has 27 of 28)");
}

TEST_F(MalformedInit, WrongDimsAndValues) {
  nlohmann::json j = good_;
  j["pelvis_mm"] = {1, 2};
  ExpectError(j, "pelvis_mm must be an array of 3 numbers");
  j = good_;
  j["y_rad"]["lowerneck.rx"] = 0.1;  // not a component of the 28-dim vector
  ExpectError(j, "'lowerneck.rx'");
  j = good_;
  j["y_rad"]["ltibia.rx"] = std::nan("");
  ExpectError(j, "y_rad.ltibia.rx is not finite");
  j = good_;
  j["heading_rad"] = INFINITY;
  ExpectError(j, "heading_rad");
  j = good_;
  j["pelvis_mm"][1] = "high";
  ExpectError(j, "pelvis_mm must be a number");
  j = good_;
  j["y_rad"] = nlohmann::json::array({0.1, 0.2});
  ExpectError(j, "y_rad must be an object");
  j = good_;
  j["format"] = "llctrack.subject";
  ExpectError(j, "format");
  ExpectError(nlohmann::json::array(), "object");
}

// An init pose 1 km away, a heading of 1e300: refused, not tracked.
TEST_F(MalformedInit, AbsurdMagnitudesAreRefused) {
  nlohmann::json j = good_;
  j["pelvis_mm"][2] = 1e6;
  ExpectError(j, "pelvis_mm is more than 100000 mm from the world origin");
  j = good_;
  j["pelvis_mm"][0] = -1e300;
  ExpectError(j, "pelvis_mm is more than");
  j = good_;
  j["heading_rad"] = 1e300;
  ExpectError(j, "heading_rad must be in [-100, 100] radians");
  j = good_;
  j["y_rad"]["ltibia.rx"] = -1e3;
  ExpectError(j, "y_rad.ltibia.rx must be in");
  j = good_;
  j["pelvis_mm"][2] = kMaxInitPelvisMm;  // the bound itself is accepted
  j["heading_rad"] = -kMaxInitAngleRad;
  EXPECT_NO_THROW(InitPoseFromJson(j, pose_, "init.json"));
}

TEST_F(MalformedInit, FileErrorsNameTheFile) {
  const std::string path = TempPath("broken_init.json");
  std::ofstream(path) << "{\"format\": \"llctrack.init\",\n  \"pelvis_mm\": [1, 2, NaN]}";
  try {
    ReadInitJson(path, pose_);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":2:")) << e.what();
  }
  EXPECT_THROW(ReadInitJson(TempPath("does_not_exist.json"), pose_), Error);
}

}  // namespace
}  // namespace llctrack
