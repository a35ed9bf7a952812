#include "llctrack/mocap/asf_amc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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

// The limits of every bone of 39.asf, read from its text here by a parser of
// its own (dof line, then the numbers of the limits line and its
// continuations), must be the reader's limits of the channel of each dof.
TEST(ReadAsf, KeepsTheLimitsOf39AsfPerChannel) {
  const std::string path = AssetPath("cmu/amc/39/39.asf");
  const Skeleton skeleton = ReadAsf(path);
  std::ifstream in(path);
  std::string line, bone;
  std::vector<std::string> dofs;
  std::vector<double> numbers;
  bool in_limits = false;
  int bones_checked = 0;
  auto check_bone = [&] {
    if (bone.empty() || numbers.empty()) return;
    const int j = skeleton.JointIndex(bone);
    ASSERT_GE(j, 0) << bone;
    const Joint& joint = skeleton.joints[j];
    ASSERT_EQ(numbers.size(), 2 * dofs.size()) << bone;
    ASSERT_EQ(joint.limits.size(), joint.channels.size()) << bone;
    for (size_t k = 0; k < dofs.size(); ++k) {
      const ChannelType type = dofs[k] == "rx"   ? ChannelType::kXRotation
                               : dofs[k] == "ry" ? ChannelType::kYRotation
                                                 : ChannelType::kZRotation;
      const size_t c =
          std::find(joint.channels.begin(), joint.channels.end(), type) - joint.channels.begin();
      ASSERT_LT(c, joint.channels.size()) << bone << " " << dofs[k];
      EXPECT_EQ(joint.limits[c].min, numbers[2 * k]) << bone << " " << dofs[k];
      EXPECT_EQ(joint.limits[c].max, numbers[2 * k + 1]) << bone << " " << dofs[k];
    }
    ++bones_checked;
  };
  while (std::getline(in, line)) {
    std::string cleaned;
    for (char c : line) cleaned += (c == '(' || c == ')') ? ' ' : c;
    std::istringstream words(cleaned);
    std::string key;
    words >> key;
    if (key == "begin") {
      bone.clear(), dofs.clear(), numbers.clear();
    } else if (key == "end") {
      check_bone();
      bone.clear();
    }
    const bool limits_line = key == "limits" || (in_limits && line.find('(') != std::string::npos);
    in_limits = limits_line;
    if (key == "name") words >> bone;
    if (key == "dof")
      for (std::string d; words >> d;) dofs.push_back(d);
    if (limits_line) {
      if (key != "limits") numbers.push_back(std::stod(key));
      for (double v; words >> v;) numbers.push_back(v);
    }
  }
  EXPECT_EQ(bones_checked, 28);  // every bone with dofs
  // Spot values from the file: lfemur rx (-160 20), ry (-70 70), rz (-60 70).
  const Joint& lfemur = skeleton.joints[skeleton.JointIndex("lfemur")];
  ASSERT_EQ(lfemur.channels.front(), ChannelType::kZRotation);  // [Z, Y, X]
  EXPECT_EQ(lfemur.limits[0].min, -60.0);
  EXPECT_EQ(lfemur.limits[2].min, -160.0);
  EXPECT_EQ(lfemur.limits[2].max, 20.0);
  EXPECT_TRUE(skeleton.joints[0].limits.empty());  // the root states none
}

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

TEST_F(AsfAmcErrors, LimitsOnePairPerDofInRadiansToo) {
  const Skeleton tiny = ReadAsf(Write("tiny.asf", GoodAsf()));
  const Joint& foot = tiny.joints[tiny.JointIndex("foot")];  // channels [Z, X]
  ASSERT_EQ(foot.limits.size(), 2u);
  EXPECT_EQ(foot.limits[0].min, -70.0);
  EXPECT_EQ(foot.limits[1].max, 90.0);
  std::string radians = GoodAsf();
  radians.replace(radians.find("angle deg"), 9, "angle rad");
  radians.replace(radians.find("(-10.0 170.0)"), 13, "( -1 2 )");
  const Skeleton in_radians = ReadAsf(Write("rad.asf", radians));
  const Joint& knee = in_radians.joints[in_radians.JointIndex("knee")];
  EXPECT_NEAR(knee.limits[0].min, -180.0 / M_PI, 1e-12);
  EXPECT_NEAR(knee.limits[0].max, 360.0 / M_PI, 1e-12);
}

TEST_F(AsfAmcErrors, LimitsThatDoNotFitTheDofs) {
  std::string missing = GoodAsf();
  missing.replace(missing.find("          (-70.0 20.0)\n"), 23, "");
  ExpectAsfError(missing, "37", "one (min max) limits pair per dof of bone 'foot' (2), got 1");
  std::string reversed = GoodAsf();
  reversed.replace(reversed.find("(-10.0 170.0)"), 13, "(170.0 -10.0)");
  ExpectAsfError(reversed, "27", "expected a limit with min <= max");
  std::string odd = GoodAsf();
  odd.replace(odd.find("(-10.0 170.0)"), 13, "(-10.0)");
  ExpectAsfError(odd, "27", "expected two numbers (min max) in a limits pair, got '(-10.0)'");
}

TEST_F(AsfAmcErrors, LimitsOutsideParenthesesAreMalformed) {
  const auto with_knee_limits = [](const std::string& limits) {
    std::string asf = GoodAsf();
    asf.replace(asf.find("limits (-10.0 170.0)"), 20, limits);
    return asf;
  };
  ExpectAsfError(with_knee_limits("limits -10.0 170.0"), "27",
                 "expected a (min max) limits pair, in parentheses, got '-10.0'");
  ExpectAsfError(with_knee_limits("limits (-10.0 170.0"), "27",
                 "expected a (min max) limits pair, in parentheses, got '(-10.0'");
  ExpectAsfError(with_knee_limits("limits -10.0 170.0)"), "27", "got '-10.0'");
  ExpectAsfError(with_knee_limits("limits (-10.0 170.0) 5"), "27", "got '5'");
  ExpectAsfError(with_knee_limits("limits ((-10.0 170.0))"), "27",
                 "expected two numbers (min max) in a limits pair, got '((-10.0 170.0)'");
  ExpectAsfError(with_knee_limits("limits"), "27", "expected 'limits' as (min max) pairs");
  // A pair on a line of its own after a bone's other entries, not after `limits`.
  std::string stray = GoodAsf();
  stray.replace(stray.find("   dof rx\n"), 10, "   (1 2)\n   dof rx\n");
  ExpectAsfError(stray, "26", "expected 'limits' before a (min max) pair, got '(1'");
  std::string unknown = GoodAsf();
  unknown.replace(unknown.find("   dof rx\n"), 10, "   lenght 7\n   dof rx\n");
  ExpectAsfError(unknown, "26", "expected a bone entry (id, name, direction, length, axis, dof");
  // Parentheses touching the numbers or standing alone, two pairs on one line: all read.
  std::string spaced = GoodAsf();
  spaced.replace(spaced.find("limits (-45.0 90.0)\n          (-70.0 20.0)"), 42,
                 "limits ( -45.0 90.0 )(-70.0 20.0)");
  const Skeleton skeleton = ReadAsf(Write("spaced.asf", spaced));
  const Joint& foot = skeleton.joints[skeleton.JointIndex("foot")];  // channels [Z, X]
  ASSERT_EQ(foot.limits.size(), 2u);
  EXPECT_EQ(foot.limits[0].min, -70.0);
  EXPECT_EQ(foot.limits[1].max, 90.0);
}

TEST_F(AsfAmcErrors, WriteAsfReadsBackTheSameSkeleton) {
  for (const char* subject : {"cmu/amc/07/07.asf", "cmu/amc/39/39.asf"}) {
    const Skeleton original = ReadAsf(AssetPath(subject));
    const std::string path = (dir_ / "written.asf").string();
    WriteAsf(path, original);
    const Skeleton back = ReadAsf(path);
    EXPECT_EQ(back.name, original.name);
    EXPECT_EQ(back.file_unit_mm, 1.0);
    ASSERT_EQ(back.joints.size(), original.joints.size());
    for (size_t j = 0; j < original.joints.size(); ++j) {
      const Joint &a = original.joints[j], &b = back.joints[j];
      EXPECT_EQ(b.name, a.name);
      EXPECT_EQ(b.parent, a.parent) << a.name;
      EXPECT_EQ(b.channels, a.channels) << a.name;
      EXPECT_LT((b.offset_mm - a.offset_mm).norm(), 1e-9) << a.name;
      EXPECT_LT((b.axis_from_rest - a.axis_from_rest).cwiseAbs().maxCoeff(), 1e-12) << a.name;
      ASSERT_EQ(b.end_site_mm.has_value(), a.end_site_mm.has_value()) << a.name;
      if (a.end_site_mm) {
        EXPECT_LT((*b.end_site_mm - *a.end_site_mm).norm(), 1e-9) << a.name;
      }
      ASSERT_EQ(b.limits.size(), a.limits.size()) << a.name;
      for (size_t c = 0; c < a.limits.size(); ++c) {
        EXPECT_EQ(b.limits[c].min, a.limits[c].min) << a.name;
        EXPECT_EQ(b.limits[c].max, a.limits[c].max) << a.name;
      }
    }
  }
  Skeleton shifted = ReadAsf(AssetPath("cmu/amc/39/39.asf"));
  shifted.joints[1].offset_mm.x() += 5;  // a root child away from the root
  EXPECT_THROW(WriteAsf((dir_ / "bad.asf").string(), shifted), Error);
}

}  // namespace
}  // namespace llctrack
