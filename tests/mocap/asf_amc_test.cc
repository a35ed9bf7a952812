#include "llctrack/mocap/asf_amc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;
using ::testing::HasSubstr;

constexpr double kCmuUnitMm = 25.4 / 0.45;

Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(ReadAsf, BuildsCmuSkeleton) {
  const Skeleton skeleton = ReadAsf(AssetPath("cmu/amc/07/07.asf"));
  ASSERT_EQ(skeleton.joints.size(), 31u);  // root + 30 bones
  EXPECT_EQ(skeleton.joints[0].name, "root");
  EXPECT_NEAR(skeleton.file_unit_mm, kCmuUnitMm, 1e-12);
  // 6 root channels + the dofs of 07.asf.
  EXPECT_EQ(skeleton.NumChannels(), 62);
  const Joint& root = skeleton.joints[0];
  const std::vector<ChannelType> root_channels = {ChannelType::kXPosition, ChannelType::kYPosition,
                                                  ChannelType::kZPosition, ChannelType::kZRotation,
                                                  ChannelType::kYRotation, ChannelType::kXRotation};
  EXPECT_EQ(root.channels, root_channels);

  // lfemur starts where lhipjoint ends: offset = lhipjoint direction * length.
  const Joint& lfemur = skeleton.joints[skeleton.JointIndex("lfemur")];
  EXPECT_EQ(lfemur.parent, skeleton.JointIndex("lhipjoint"));
  EXPECT_TRUE(lfemur.offset_mm.isApprox(
      Eigen::Vector3d(0.692024, -0.648617, 0.316857) * 2.68184 * kCmuUnitMm, 1e-12));
  EXPECT_TRUE(lfemur.axis_from_rest.isApprox(Rz(20), 1e-12));
  const std::vector<ChannelType> zyx = {ChannelType::kZRotation, ChannelType::kYRotation,
                                        ChannelType::kXRotation};
  EXPECT_EQ(lfemur.channels, zyx);
  // Children of root start at the root.
  EXPECT_TRUE(skeleton.joints[skeleton.JointIndex("lhipjoint")].offset_mm.isZero());
  EXPECT_TRUE(skeleton.joints[skeleton.JointIndex("lhipjoint")].channels.empty());
  // lfoot: "axis -90 7.62852e-016 20 XYZ", "dof rx rz".
  const Joint& lfoot = skeleton.joints[skeleton.JointIndex("lfoot")];
  EXPECT_TRUE(lfoot.axis_from_rest.isApprox(Rz(20) * Ry(7.62852e-016) * Rx(-90), 1e-12));
  const std::vector<ChannelType> zx = {ChannelType::kZRotation, ChannelType::kXRotation};
  EXPECT_EQ(lfoot.channels, zx);
  // Leaf bone ltoes: end site = its own direction * length.
  const Joint& ltoes = skeleton.joints[skeleton.JointIndex("ltoes")];
  ASSERT_TRUE(ltoes.end_site_mm.has_value());
  EXPECT_NEAR(ltoes.end_site_mm->z(), 1.00661 * kCmuUnitMm, 1e-9);
  EXPECT_FALSE(lfemur.end_site_mm.has_value());
  // thorax has three children in :hierarchy order.
  const std::vector<int> thorax_children = skeleton.Children(skeleton.JointIndex("thorax"));
  ASSERT_EQ(thorax_children.size(), 3u);
  EXPECT_EQ(skeleton.joints[thorax_children[0]].name, "lowerneck");
  EXPECT_EQ(skeleton.joints[thorax_children[1]].name, "lclavicle");
  EXPECT_EQ(skeleton.joints[thorax_children[2]].name, "rclavicle");
}

TEST(ReadAsfAmc, Reads0701WithSpotValues) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  EXPECT_EQ(motion.NumFrames(), 316);
  EXPECT_EQ(motion.frames.cols(), 62);
  EXPECT_EQ(motion.fps, 120.0);
  const Skeleton& s = motion.skeleton;
  // Frame 1, "root 8.87208 15.7511 -31.7081 5.5217 4.9122 3.70117":
  // translations in CMU units -> mm; rotations reversed to [Z, Y, X].
  const Eigen::RowVectorXd f0 = motion.frames.row(0);
  EXPECT_NEAR(f0[0], 8.87208 * kCmuUnitMm, 1e-9);
  EXPECT_NEAR(f0[1], 15.7511 * kCmuUnitMm, 1e-9);
  EXPECT_NEAR(f0[2], -31.7081 * kCmuUnitMm, 1e-9);
  EXPECT_EQ(f0[3], 3.70117);
  EXPECT_EQ(f0[4], 4.9122);
  EXPECT_EQ(f0[5], 5.5217);
  // "lfemur 24.5842 9.53209 -22.1071" -> [rz, ry, rx].
  const int lfemur = s.ChannelOffset(s.JointIndex("lfemur"));
  EXPECT_EQ(f0[lfemur + 0], -22.1071);
  EXPECT_EQ(f0[lfemur + 1], 9.53209);
  EXPECT_EQ(f0[lfemur + 2], 24.5842);
  // "lfoot -3.73452 -5.77693" (dof rx rz) -> [rz, rx].
  const int lfoot = s.ChannelOffset(s.JointIndex("lfoot"));
  EXPECT_EQ(f0[lfoot + 0], -5.77693);
  EXPECT_EQ(f0[lfoot + 1], -3.73452);
  // Second frame: "root 8.84821 15.7496 -31.4727 5.44829 4.90048 2.96701".
  EXPECT_NEAR(motion.frames(1, 0), 8.84821 * kCmuUnitMm, 1e-9);
  EXPECT_EQ(motion.frames(1, 3), 2.96701);
}

// Left knee (ltibia joint) of frame 1 from the ASF/AMC numbers by the CMU
// formula (world rotation of a bone = parent's * C M C^T, M = Rz Ry Rx),
// written out by hand, against ComputeJointPositions.
TEST(ReadAsfAmc, KneePositionMatchesHandComputation) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const Eigen::Vector3d root_position = Eigen::Vector3d(8.87208, 15.7511, -31.7081) * kCmuUnitMm;
  const Eigen::Matrix3d root = Rz(3.70117) * Ry(4.9122) * Rx(5.5217);
  const Eigen::Vector3d hip_bone =
      Eigen::Vector3d(0.692024, -0.648617, 0.316857) * 2.68184 * kCmuUnitMm;
  const Eigen::Matrix3d c_femur = Rz(20);
  const Eigen::Matrix3d femur =
      root * c_femur * (Rz(-22.1071) * Ry(9.53209) * Rx(24.5842)) * c_femur.transpose();
  const Eigen::Vector3d femur_bone = Eigen::Vector3d(0.34202, -0.939693, 0) * 6.92462 * kCmuUnitMm;
  const Eigen::Vector3d expected_knee = root_position + root * hip_bone + femur * femur_bone;
  const auto positions = ComputeJointPositions(motion.skeleton, motion.frames.row(0).transpose());
  const Eigen::Vector3d knee = positions[motion.skeleton.JointIndex("ltibia")];
  EXPECT_LT((knee - expected_knee).norm(), 1e-9)
      << knee.transpose() << " vs " << expected_knee.transpose();
}

TEST(ReadAsfAmc, StandingHeightIsHuman) {
  const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const auto p = ComputeJointPositions(motion.skeleton, motion.frames.row(0).transpose());
  const Skeleton& s = motion.skeleton;
  // Head above the feet by a human-sized distance, in mm, Y up.
  const double head_over_toe = p[s.JointIndex("head")].y() - p[s.JointIndex("ltoes")].y();
  EXPECT_GT(head_over_toe, 1300);
  EXPECT_LT(head_over_toe, 1900);
}

TEST(FindAsfForAmc, FindsTheSubjectSkeleton) {
  EXPECT_EQ(std::filesystem::path(FindAsfForAmc(AssetPath("cmu/amc/39/39_07.amc"))).filename(),
            "39.asf");
}

// ---------------------------------------------------------------- errors

class AsfAmcErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("llctrack_asf_amc_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& contents) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }

  // A tiny valid ASF: root -> hip (no dof) -> knee (rx) -> leaf foot (rx rz).
  static std::string GoodAsf() {
    return ":version 1.10\n:name tiny\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
           ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n"
           "   orientation 0 0 0\n:bonedata\n"
           "  begin\n   id 1\n   name hip\n   direction 1 0 0\n   length 2\n   axis 0 0 0 XYZ\n  "
           "end\n"
           "  begin\n   id 2\n   name knee\n   direction 0 -1 0\n   length 7\n   axis 0 0 20 XYZ\n"
           "   dof rx\n   limits (-10.0 170.0)\n  end\n"
           "  begin\n   id 3\n   name foot\n   direction 0 0 1\n   length 2\n   axis -90 0 20 XYZ\n"
           "   dof rx rz\n   limits (-45.0 90.0)\n          (-70.0 20.0)\n  end\n"
           ":hierarchy\n  begin\n    root hip\n    hip knee\n    knee foot\n  end\n";
  }
  static std::string GoodAmc() {
    return ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 4 5 6\nknee 10\nfoot 1 2\n"
           "2\nroot 1 2 3 4 5 6\nknee 11\nfoot 1 2\n";
  }

  void ExpectAmcError(const std::string& amc, const std::string& line, const std::string& what) {
    const std::string asf = Write("tiny.asf", GoodAsf());
    const std::string path = Write("tiny_01.amc", amc);
    try {
      ReadAsfAmc(path, asf);
      FAIL() << "no error for " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ":" + line + ": ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  void ExpectAsfError(const std::string& asf, const std::string& line, const std::string& what) {
    const std::string path = Write("bad.asf", asf);
    try {
      ReadAsf(path);
      FAIL() << "no error for " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ":" + line + ": ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  }

  std::filesystem::path dir_;
};

// 1-based line of the first occurrence of `needle` in `text`.
std::string LineOf(const std::string& text, const std::string& needle, int plus = 0) {
  const size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return std::to_string(1 + plus + std::count(text.begin(), text.begin() + pos, '\n'));
}

// Number of lines of `text`.
std::string LastLine(const std::string& text) {
  return std::to_string(std::count(text.begin(), text.end(), '\n'));
}

TEST_F(AsfAmcErrors, GoodFilesRead) {
  const std::string asf = Write("tiny.asf", GoodAsf());
  const Motion motion = ReadAsfAmc(Write("tiny_01.amc", GoodAmc()), asf);
  ASSERT_EQ(motion.NumFrames(), 2);
  EXPECT_EQ(motion.frames.cols(), 9);
  EXPECT_EQ(motion.frames(1, 6), 11);
  // Leaf "foot" channels [rz, rx] from AMC "foot 1 2" (rx=1, rz=2).
  EXPECT_EQ(motion.frames(1, 7), 2);
  EXPECT_EQ(motion.frames(1, 8), 1);
}

TEST_F(AsfAmcErrors, UnknownBoneInAmc) {
  ExpectAmcError(":DEGREES\n1\nroot 1 2 3 4 5 6\nknee 10\nfoot 1 2\nelbow 3\n", "6",
                 "expected a bone of skeleton 'tiny', got 'elbow'");
}

TEST_F(AsfAmcErrors, WrongValueCountInAmc) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee 10 11\nfoot 1 2\n", "3",
                 "expected 1 values for bone 'knee', got 2");
}

TEST_F(AsfAmcErrors, BadNumberInAmc) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee 1x0\nfoot 1 2\n", "3", "expected a number, got '1x0'");
}

TEST_F(AsfAmcErrors, NanInAmc) {
  ExpectAmcError("1\nroot 1 2 nan 4 5 6\nknee 1\nfoot 1 2\n", "2", "got 'nan'");
}

TEST_F(AsfAmcErrors, InfinityInAmc) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee inf\nfoot 1 2\n", "3", "got 'inf'");
}

TEST_F(AsfAmcErrors, MissingBoneInFrame) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee 1\n2\nroot 1 2 3 4 5 6\nknee 1\nfoot 1 2\n", "1",
                 "expected values for bone 'foot' in frame 1, got none");
}

TEST_F(AsfAmcErrors, RepeatedBoneInFrame) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee 1\nknee 1\nfoot 1 2\n", "4", "got it twice");
}

TEST_F(AsfAmcErrors, FrameNumberSkips) {
  ExpectAmcError("1\nroot 1 2 3 4 5 6\nknee 1\nfoot 1 2\n3\nroot 1 2 3 4 5 6\nknee 1\nfoot 1 2\n",
                 "5", "expected frame number 2, got '3'");
}

TEST_F(AsfAmcErrors, ValuesBeforeFirstFrame) {
  ExpectAmcError("root 1 2 3 4 5 6\n", "1", "expected a frame number, got 'root'");
}

TEST_F(AsfAmcErrors, MissingHierarchySection) {
  std::string asf = GoodAsf();
  asf = asf.substr(0, asf.find(":hierarchy"));
  ExpectAsfError(asf, LastLine(asf), "expected a :hierarchy section, got none");
}

TEST_F(AsfAmcErrors, MissingBonedataSection) {
  std::string asf = GoodAsf();
  const size_t begin = asf.find(":bonedata"), end = asf.find(":hierarchy");
  asf = asf.substr(0, begin) + asf.substr(end);
  ExpectAsfError(asf, LastLine(asf), "expected a :bonedata section, got none");
}

TEST_F(AsfAmcErrors, MissingRootSection) {
  std::string asf = GoodAsf();
  const size_t begin = asf.find(":root"), end = asf.find(":bonedata");
  asf = asf.substr(0, begin) + asf.substr(end);
  ExpectAsfError(asf, LastLine(asf), "expected a :root section, got none");
}

TEST_F(AsfAmcErrors, BoneWithoutLength) {
  std::string asf = GoodAsf();
  asf.replace(asf.find("   length 7\n"), 12, "");
  ExpectAsfError(asf, LineOf(asf, "dof rx\n", 2), "expected a 'length' in bone 'knee', got 'end'");
}

TEST_F(AsfAmcErrors, BadDirectionNumber) {
  std::string asf = GoodAsf();
  asf.replace(asf.find("direction 0 -1 0"), 16, "direction 0 -1 zero");
  ExpectAsfError(asf, LineOf(asf, "zero"), "expected a direction component, got 'zero'");
}

TEST_F(AsfAmcErrors, UnknownBoneInHierarchy) {
  std::string asf = GoodAsf();
  asf.replace(asf.find("knee foot"), 9, "knee toe");
  ExpectAsfError(asf, LineOf(asf, "knee toe"), "expected a bone name, got 'toe'");
}

TEST_F(AsfAmcErrors, BoneMissingFromHierarchy) {
  std::string asf = GoodAsf();
  asf.replace(asf.find("    knee foot\n"), 14, "");
  ExpectAsfError(asf, LineOf(asf, "name foot", -2), "expected bone 'foot' in :hierarchy");
}

TEST_F(AsfAmcErrors, UnsupportedBoneTranslationDof) {
  std::string asf = GoodAsf();
  asf.replace(asf.find("dof rx\n"), 7, "dof tx\n");
  ExpectAsfError(asf, LineOf(asf, "dof tx"), "expected a dof (rx ry rz), got 'tx'");
}

TEST_F(AsfAmcErrors, NoAsfBesideAmc) {
  const std::string amc = Write("05_01.amc", GoodAmc());
  try {
    ReadAsfAmc(amc);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(amc + ": no .asf"));
  }
}

TEST_F(AsfAmcErrors, AmbiguousAsf) {
  Write("a.asf", GoodAsf());
  Write("b.asf", GoodAsf());
  const std::string amc = Write("05_01.amc", GoodAmc());
  try {
    ReadAsfAmc(amc);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 .asf files beside it and none named '05.asf'"));
  }
  Write("05.asf", GoodAsf());
  EXPECT_EQ(ReadAsfAmc(amc).NumFrames(), 2);
}

}  // namespace
}  // namespace llctrack
