#include "llctrack/mocap/bvh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;
using ::testing::HasSubstr;

constexpr double kCmuUnitMm = 25.4 / 0.45;

class BvhTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("llctrack_bvh_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& contents) {
    std::ofstream(Path(name), std::ios::binary) << contents;
    return Path(name);
  }

  std::filesystem::path dir_;
};

// Largest distance (mm) between corresponding joints of two motions over all
// frames; `joint_pairs` maps joints of `a` to joints of `b`.
double MaxJointDistance(const Motion& a, const Motion& b, int b_first_frame,
                        const std::vector<std::pair<int, int>>& joint_pairs) {
  double worst = 0;
  for (int f = 0; f < a.NumFrames(); ++f) {
    const auto pa = ComputeJointPositions(a.skeleton, a.frames.row(f).transpose());
    const auto pb = ComputeJointPositions(b.skeleton, b.frames.row(f + b_first_frame).transpose());
    for (const auto& [ja, jb] : joint_pairs) worst = std::max(worst, (pa[ja] - pb[jb]).norm());
  }
  return worst;
}

std::vector<std::pair<int, int>> AllJoints(const Skeleton& s) {
  std::vector<std::pair<int, int>> pairs;
  for (size_t j = 0; j < s.joints.size(); ++j) pairs.push_back({int(j), int(j)});
  return pairs;
}

TEST_F(BvhTest, ReadsCmuCgspeedFile) {
  const Motion motion = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"));
  EXPECT_EQ(motion.NumFrames(), 317);
  EXPECT_EQ(motion.skeleton.joints.size(), 31u);
  EXPECT_EQ(motion.frames.cols(), 96);
  EXPECT_EQ(motion.fps, 120.0);  // "Frame Time: .0083333", snapped
  // Offsets are in CMU ASF units; auto-detection picks 25.4 / 0.45 mm.
  EXPECT_NEAR(motion.skeleton.file_unit_mm, kCmuUnitMm, 1e-12);
  const Joint& left_up_leg = motion.skeleton.joints[motion.skeleton.JointIndex("LeftUpLeg")];
  EXPECT_NEAR(left_up_leg.offset_mm.x(), 1.85590 * kCmuUnitMm, 1e-9);
  const Joint& toe = motion.skeleton.joints[motion.skeleton.JointIndex("LeftToeBase")];
  ASSERT_TRUE(toe.end_site_mm.has_value());
  EXPECT_NEAR(toe.end_site_mm->z(), 1.00661 * kCmuUnitMm, 1e-9);
  // First frame's root: "8.8721 15.7511 -31.7081 0 0 0".
  EXPECT_NEAR(motion.frames(0, 0), 8.8721 * kCmuUnitMm, 1e-9);
  EXPECT_EQ(motion.frames(0, 3), 0.0);
}

TEST_F(BvhTest, UnitOptionOverridesDetection) {
  BvhReadOptions options;
  options.unit_mm = 10;
  const Motion motion = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"), options);
  const Joint& left_up_leg = motion.skeleton.joints[motion.skeleton.JointIndex("LeftUpLeg")];
  EXPECT_NEAR(left_up_leg.offset_mm.x(), 18.5590, 1e-9);
  EXPECT_NEAR(motion.frames(0, 0), 88.721, 1e-9);
}

// The cgspeed BVH (first frame = rest pose) against the native ASF/AMC: the
// legs agree to rounding (assets/cmu/bvh/README.md; the upper body differs
// by design: that BVH has no thorax segment).
TEST_F(BvhTest, CgspeedLegsMatchAsfAmc) {
  const Motion bvh = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"));
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  ASSERT_EQ(bvh.NumFrames(), amc.NumFrames() + 1);
  const char* pairs[][2] = {{"lfemur", "LeftUpLeg"}, {"ltibia", "LeftLeg"},
                            {"lfoot", "LeftFoot"},   {"rfemur", "RightUpLeg"},
                            {"rtibia", "RightLeg"},  {"rfoot", "RightFoot"}};
  std::vector<std::pair<int, int>> joints;
  for (const auto& p : pairs) {
    joints.push_back({amc.skeleton.JointIndex(p[0]), bvh.skeleton.JointIndex(p[1])});
    ASSERT_GE(joints.back().first, 0);
    ASSERT_GE(joints.back().second, 0);
  }
  EXPECT_LT(MaxJointDistance(amc, bvh, 1, joints), 0.01);
}

TEST_F(BvhTest, RoundTripKeepsChannelsAndOffsets) {
  const Motion original = ReadBvh(AssetPath("cmu/bvh/07_01.bvh"));
  WriteBvh(Path("copy.bvh"), original);
  const Motion copy = ReadBvh(Path("copy.bvh"));
  EXPECT_EQ(copy.skeleton.file_unit_mm, 1.0);  // written in mm, detected as mm
  ASSERT_EQ(copy.skeleton.joints.size(), original.skeleton.joints.size());
  for (size_t j = 0; j < copy.skeleton.joints.size(); ++j) {
    const Joint& a = original.skeleton.joints[j];
    const Joint& b = copy.skeleton.joints[j];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_LT((a.offset_mm - b.offset_mm).cwiseAbs().maxCoeff(), 1e-6) << a.name;
    ASSERT_EQ(a.end_site_mm.has_value(), b.end_site_mm.has_value());
    if (a.end_site_mm) {
      EXPECT_LT((*a.end_site_mm - *b.end_site_mm).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
  EXPECT_EQ(copy.fps, original.fps);
  ASSERT_EQ(copy.NumFrames(), original.NumFrames());
  EXPECT_LT((copy.frames - original.frames).cwiseAbs().maxCoeff(), 1e-6);
}

// ASF/AMC (axis pre-rotations, 1- and 2-dof joints) written as BVH: every
// joint converted to identity axes and 3 channels must land where it was.
TEST_F(BvhTest, AmcWrittenAsBvhKeepsJointPositions) {
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  WriteBvh(Path("07_01.bvh"), amc);
  BvhReadOptions mm;
  mm.unit_mm = 1;
  const Motion bvh = ReadBvh(Path("07_01.bvh"), mm);
  ASSERT_EQ(bvh.NumFrames(), amc.NumFrames());
  ASSERT_EQ(bvh.skeleton.joints.size(), amc.skeleton.joints.size());
  for (const Joint& joint : bvh.skeleton.joints) {
    EXPECT_TRUE(joint.axis_from_rest.isIdentity());
    EXPECT_TRUE(joint.channels.size() == 0 || joint.channels.size() == 3 ||
                joint.channels.size() == 6)
        << joint.name;
  }
  EXPECT_LT(MaxJointDistance(amc, bvh, 0, AllJoints(amc.skeleton)), 0.01);
}

TEST_F(BvhTest, ConvertedAnglesAreContinuous) {
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  const Motion bvh = ToBvhCompatible(amc);
  // A walk moves no joint by 90 degrees in 1/120 s: a jump would mean an
  // Euler branch flip (or 360 wrap) between frames.
  double largest_step = 0;
  int column = 0;
  for (const Joint& joint : bvh.skeleton.joints) {
    for (ChannelType type : joint.channels) {
      if (IsRotation(type))
        for (int f = 1; f < bvh.NumFrames(); ++f)
          largest_step =
              std::max(largest_step, std::abs(bvh.frames(f, column) - bvh.frames(f - 1, column)));
      ++column;
    }
  }
  EXPECT_LT(largest_step, 90.0);
}

// Blender's importer (io_anim_bvh) reads the hierarchy line by line: a
// "ROOT/JOINT name" line, then "{", then an OFFSET line, then a CHANNELS line;
// "End Site", "{", OFFSET; "MOTION" alone; "Frames: n"; "Frame Time: t".
TEST_F(BvhTest, WrittenLayoutIsLineOrientedAsBlenderReadsIt) {
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  WriteBvh(Path("walk.bvh"), amc);
  std::ifstream in(Path("walk.bvh"));
  std::vector<std::vector<std::string>> lines;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    lines.emplace_back(std::istream_iterator<std::string>(words),
                       std::istream_iterator<std::string>());
  }
  ASSERT_EQ(lines[0], std::vector<std::string>{"HIERARCHY"});
  size_t i = 1, joints = 0;
  for (; lines[i] != std::vector<std::string>{"MOTION"}; ++i) {
    ASSERT_FALSE(lines[i].empty());
    const std::string& key = lines[i][0];
    if (key == "ROOT" || key == "JOINT") {
      ++joints;
      ASSERT_EQ(lines[i].size(), 2u);
      EXPECT_EQ(lines[i + 1], std::vector<std::string>{"{"});
      ASSERT_EQ(lines[i + 2].size(), 4u);
      EXPECT_EQ(lines[i + 2][0], "OFFSET");
      ASSERT_GE(lines[i + 3].size(), 2u);
      EXPECT_EQ(lines[i + 3][0], "CHANNELS");
      EXPECT_EQ(lines[i + 3].size(), 2 + std::stoul(lines[i + 3][1]));
    } else if (key == "End") {
      EXPECT_EQ(lines[i], (std::vector<std::string>{"End", "Site"}));
      EXPECT_EQ(lines[i + 1], std::vector<std::string>{"{"});
      EXPECT_EQ(lines[i + 2][0], "OFFSET");
    }
  }
  EXPECT_EQ(joints, amc.skeleton.joints.size());
  EXPECT_EQ(lines[i + 1], (std::vector<std::string>{"Frames:", "316"}));
  ASSERT_EQ(lines[i + 2].size(), 3u);
  EXPECT_EQ(lines[i + 2][0] + " " + lines[i + 2][1], "Frame Time:");
  EXPECT_EQ(lines.size(), i + 3 + 316);
}

TEST_F(BvhTest, WriteIntoMissingFolderFails) {
  const Motion amc = ReadAsfAmc(AssetPath("cmu/amc/07/07_01.amc"));
  EXPECT_THROW(WriteBvh(Path("no/such/folder/walk.bvh"), amc), Error);
}

TEST_F(BvhTest, DetectsUnits) {
  Skeleton skeleton;
  skeleton.joints.resize(2);
  skeleton.joints[0].name = "hips";
  skeleton.joints[1].name = "head";
  skeleton.joints[1].parent = 0;
  const std::pair<double, double> height_and_unit[] = {
      {1750, 1.0}, {172, 10.0}, {1.68, 1000.0}, {66, 25.4}, {30.1, kCmuUnitMm}};
  for (const auto& [height, unit] : height_and_unit) {
    skeleton.joints[1].offset_mm = Eigen::Vector3d(0, height, 0);
    EXPECT_EQ(DetectBvhUnitMm(skeleton), unit) << height;
  }
  skeleton.joints[1].offset_mm.setZero();
  EXPECT_EQ(DetectBvhUnitMm(skeleton), 1.0);
}

TEST_F(BvhTest, ReadsCrlfAnyChannelOrderAndMultiWordNames) {
  const std::string path = Write(
      "odd.bvh",
      "HIERARCHY\r\nROOT pelvis\r\n{\r\n  OFFSET 0 0 0\r\n  CHANNELS 6 Zrotation Xposition "
      "Xrotation Yposition Yrotation Zposition\r\n  JOINT left leg\r\n  {\r\n    OFFSET 100 -500 0"
      "\r\n    CHANNELS 1 Xrotation\r\n    JOINT left foot\r\n    {\r\n      OFFSET 0 -400 0\r\n"
      "      CHANNELS 0\r\n      End Site\r\n      {\r\n        OFFSET 0 0 150\r\n      }\r\n"
      "    }\r\n  }\r\n  JOINT head {\r\n    OFFSET 0 800 0\r\n    CHANNELS 2 Yrotation "
      "Zposition\r\n  }\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: 0.0333333\r\n"
      "90 1 0 2 0 3 45 0 5\r\n0 0 0 0 0 0 0 0 0\r\n");
  BvhReadOptions mm;
  mm.unit_mm = 1;
  const Motion motion = ReadBvh(path, mm);
  EXPECT_EQ(motion.fps, 30.0);
  ASSERT_EQ(motion.skeleton.joints.size(), 4u);
  EXPECT_EQ(motion.skeleton.joints[1].name, "left leg");
  EXPECT_EQ(motion.skeleton.joints[2].name, "left foot");
  EXPECT_EQ(motion.skeleton.joints[3].name, "head");
  EXPECT_EQ(motion.skeleton.joints[3].parent, 0);
  EXPECT_FALSE(motion.skeleton.joints[1].end_site_mm.has_value());
  // Frame 0: root at (1, 2, 3), R = Rz(90); leg rotated 45 about X.
  const auto p = ComputeJointPositions(motion.skeleton, motion.frames.row(0).transpose());
  EXPECT_TRUE(p[0].isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_LT((p[1] - Eigen::Vector3d(1 + 500, 2 + 100, 3)).norm(), 1e-9);  // Rz(90)(100,-500,0)
  // Foot: leg frame = Rz(90) Rx(45); (0,-400,0) -> Rz(90)(0, -400cos45, -400 sin45).
  const double c = 400 * std::sqrt(0.5);
  EXPECT_LT((p[2] - (p[1] + Eigen::Vector3d(c, 0, -c))).norm(), 1e-9);
  // Head: translated by its Zposition channel (5) on top of its offset.
  EXPECT_LT((p[3] - (p[0] + Eigen::Vector3d(-800, 0, 5))).norm(), 1e-9);
}

// ---------------------------------------------------------------- errors

constexpr char kGoodHeader[] =
    "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n  JOINT knee\n  {\n    OFFSET 0 -400 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 -400 0\n"
    "    }\n  }\n}\nMOTION\n";  // MOTION on line 16

void ExpectBvhError(const std::string& path, int line, const std::string& what) {
  try {
    ReadBvh(path);
    FAIL() << "no error for " << what;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":" + std::to_string(line) + ": ")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST_F(BvhTest, GoodSmallFileReads) {
  const Motion motion = ReadBvh(Write(
      "good.bvh", std::string(kGoodHeader) + "Frames: 1\nFrame Time: 0.01\n1 2 3 4 5 6 7 8 9\n"));
  EXPECT_EQ(motion.NumFrames(), 1);
  EXPECT_EQ(motion.fps, 100.0);
}

// A frame rate no clip has (1e300 fps, or a frame every minute), and a
// joint 5 m from its parent: refused with the file named.
TEST_F(BvhTest, AbsurdFrameTimesAndOffsetsAreRefused) {
  for (const char* time : {"1e-300", "0.00001", "60"}) {
    const std::string path =
        Write("time.bvh", std::string(kGoodHeader) + "Frames: 1\nFrame Time: " + time +
                              "\n1 2 3 4 5 6 7 8 9\n");
    ExpectBvhError(path, 18, std::string("frame time '") + time + "' s is outside 0.0001 to 10 s");
  }
  std::string header = kGoodHeader;
  header.replace(header.find("OFFSET 0 -400 0"), 15, "OFFSET 0 -5000 0");
  BvhReadOptions millimetres;
  millimetres.unit_mm = 1.0;
  const std::string path =
      Write("giant.bvh", header + "Frames: 1\nFrame Time: 0.01\n1 2 3 4 5 6 7 8 9\n");
  try {
    ReadBvh(path, millimetres);
    FAIL() << "a 5 m bone was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("joint 'knee' is more than 2000 mm from its parent"));
  }
}

TEST_F(BvhTest, ErrorBadToken) {
  const std::string path = Write("bad.bvh",
                                 "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n"
                                 "  CHANNELS 1 Xrotation\n  JIONT knee\n}\n");
  ExpectBvhError(path, 6, "expected OFFSET, CHANNELS, JOINT, End Site or '}', got 'JIONT'");
}

TEST_F(BvhTest, ErrorBadNumber) {
  const std::string path = Write("bad.bvh", "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0,5 0\n}\n");
  ExpectBvhError(path, 4, "expected an OFFSET coordinate, got '0,5'");
}

TEST_F(BvhTest, ErrorUnknownChannel) {
  const std::string path = Write("bad.bvh",
                                 "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n"
                                 "  CHANNELS 2 Xrotation Wrotation\n}\n");
  ExpectBvhError(path, 5, "expected a channel name (Xposition ... Zrotation), got 'Wrotation'");
}

TEST_F(BvhTest, ErrorHugeChannelCount) {
  const std::string path = Write("bad.bvh",
                                 "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n"
                                 "  CHANNELS 99999999999 Xrotation\n}\n");
  ExpectBvhError(path, 5, "expected channel count (an integer in [0, 6]), got '99999999999'");
}

TEST_F(BvhTest, ErrorWrongChannelCountInMotionLine) {
  const std::string path = Write("bad.bvh", std::string(kGoodHeader) +
                                                "Frames: 2\nFrame Time: 0.01\n"
                                                "1 2 3 4 5 6 7 8 9\n1 2 3 4 5 6 7 8\n");
  ExpectBvhError(path, 20, "expected 9 channel values, got 8");
}

TEST_F(BvhTest, ErrorTruncatedMotion) {
  const std::string path = Write("bad.bvh", std::string(kGoodHeader) +
                                                "Frames: 3\nFrame Time: 0.01\n"
                                                "1 2 3 4 5 6 7 8 9\n1 2 3 4 5 6 7 8 9\n");
  ExpectBvhError(path, 20, "expected 3 frames (line 17), got 2: the motion is truncated");
}

TEST_F(BvhTest, ErrorHugeFrameCountIsTruncationNotAllocation) {
  const std::string path = Write("bad.bvh", std::string(kGoodHeader) +
                                                "Frames: 99999999\nFrame Time: 0.01\n"
                                                "1 2 3 4 5 6 7 8 9\n");
  ExpectBvhError(path, 19, "expected 99999999 frames (line 17), got 1");
}

TEST_F(BvhTest, ErrorNanValue) {
  const std::string path = Write("bad.bvh", std::string(kGoodHeader) +
                                                "Frames: 1\nFrame Time: 0.01\n"
                                                "1 2 3 4 nan 6 7 8 9\n");
  ExpectBvhError(path, 19, "expected a channel value, got 'nan'");
}

TEST_F(BvhTest, ErrorInfiniteValue) {
  const std::string path = Write("bad.bvh", std::string(kGoodHeader) +
                                                "Frames: 1\nFrame Time: 0.01\n"
                                                "1 2 3 4 1e999 6 7 8 9\n");
  ExpectBvhError(path, 19, "expected a channel value, got '1e999'");
}

TEST_F(BvhTest, ErrorZeroFrameTime) {
  const std::string path =
      Write("bad.bvh", std::string(kGoodHeader) + "Frames: 1\nFrame Time: 0\n1 2 3 4 5 6 7 8 9\n");
  ExpectBvhError(path, 18, "expected a positive frame time, got '0'");
}

TEST_F(BvhTest, ErrorMissingMotionSection) {
  const std::string header = kGoodHeader;
  const std::string path = Write("bad.bvh", header.substr(0, header.rfind("MOTION")));
  ExpectBvhError(path, 15, "expected 'MOTION', got end of file");
}

TEST_F(BvhTest, ErrorUnclosedJoint) {
  const std::string path = Write("bad.bvh", "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n");
  ExpectBvhError(path, 4, "got end of file");
}

TEST_F(BvhTest, ErrorDuplicateJointName) {
  const std::string path =
      Write("bad.bvh",
            "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  JOINT a\n  {\n    OFFSET 0 0 0\n"
            "  }\n  JOINT a\n  {\n    OFFSET 0 0 0\n  }\n}\n");
  ExpectBvhError(path, 9, "expected unique joint names, got 'a' twice");
}

TEST_F(BvhTest, ErrorMissingFile) { EXPECT_THROW(ReadBvh(Path("absent.bvh")), Error); }

TEST_F(BvhTest, DeepNestingDoesNotOverflowTheStack) {
  // 5000 nested joints: parsed iteratively, no recursion.
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n";
  for (int i = 1; i < 5000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  for (int i = 0; i < 5000; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 1\n0\n";
  const Motion motion = ReadBvh(Write("deep.bvh", text));
  EXPECT_EQ(motion.skeleton.joints.size(), 5000u);
  EXPECT_EQ(motion.skeleton.joints.back().parent, 4998);
}

}  // namespace
}  // namespace llctrack
