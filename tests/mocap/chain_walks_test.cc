#include "llctrack/mocap/chain_walks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/resample.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

Motion Clip(const std::string& name) {
  const std::string subject = name.substr(0, 2);
  return ReadAsfAmc(AssetPath("cmu/amc/" + subject + "/" + name + ".amc"));
}

std::vector<Motion> Clips(const std::vector<std::string>& names) {
  std::vector<Motion> clips;
  for (const std::string& name : names) clips.push_back(Clip(name));
  // The tests read the root's position as channels 0-2 (CMU ASF: TX TY TZ,
  // offset 0).
  const Joint& root = clips.front().skeleton.joints.front();
  EXPECT_EQ(root.channels[0], ChannelType::kXPosition);
  EXPECT_EQ(root.channels[2], ChannelType::kZPosition);
  EXPECT_EQ(root.offset_mm.norm(), 0.0);
  return clips;
}

std::vector<std::vector<Eigen::Vector3d>> JointPositions(const Motion& motion) {
  std::vector<std::vector<Eigen::Vector3d>> positions;
  for (int f = 0; f < motion.NumFrames(); ++f)
    positions.push_back(ComputeJointPositions(motion.skeleton, motion.frames.row(f).transpose()));
  return positions;
}

// Largest joint displacement from frame f - 1 to frame f (mm).
double LargestJointStep(const std::vector<std::vector<Eigen::Vector3d>>& positions, int f) {
  double step = 0.0;
  for (size_t j = 0; j < positions[f].size(); ++j)
    step = std::max(step, (positions[f][j] - positions[f - 1][j]).norm());
  return step;
}

double Heading(const Motion& motion, int f) {
  const Eigen::VectorXd frame = motion.frames.row(f).transpose();
  return RootHeading(JointLocalRotation(motion.skeleton.joints[0], frame.data()));
}

double WrapDeg(double degrees) { return std::remainder(degrees, 360.0); }

TEST(ChainWalksTest, OneClipIsTheResampledClip) {
  const Motion clip = Clip("39_01");
  ChainReport report;
  const Motion walk = ChainWalks({clip}, ChainOptions(), &report);
  const Motion expected = ResampleMotion(clip, 30.0);
  ASSERT_EQ(walk.NumFrames(), expected.NumFrames());
  EXPECT_EQ(walk.fps, 30.0);
  const auto got = JointPositions(walk), want = JointPositions(expected);
  for (int f = 0; f < walk.NumFrames(); ++f)
    for (size_t j = 0; j < got[f].size(); ++j)
      ASSERT_LT((got[f][j] - want[f][j]).norm(), 1e-6) << "frame " << f << " joint " << j;
  ASSERT_EQ(report.segments.size(), 1u);
  EXPECT_EQ(report.segments[0].frames, walk.NumFrames());
}

// Outside the overlaps every piece is a rigid copy (yaw + shift) of its clip,
// and across the overlaps no joint moves faster than in the clips themselves.
TEST(ChainWalksTest, JunctionsAreContinuousAndPiecesAreRigidCopies) {
  const std::vector<Motion> clips = Clips({"39_01", "39_02", "39_03"});
  ChainReport report;
  const Motion walk = ChainWalks(clips, ChainOptions(), &report);
  ASSERT_EQ(report.segments.size(), 3u);
  const int transition = report.transition_frames;
  EXPECT_EQ(transition, 12);  // 0.4 s at 30 fps

  const auto positions = JointPositions(walk);
  std::vector<bool> near_junction(walk.NumFrames(), false);
  for (size_t s = 1; s < report.segments.size(); ++s)
    for (int f = report.segments[s].first_frame - 1;
         f <= report.segments[s].first_frame + transition + 1; ++f)
      near_junction[f] = true;
  double normal = 0.0, junction = 0.0;            // any joint
  double root_normal = 0.0, root_junction = 0.0;  // the pelvis
  for (int f = 1; f < walk.NumFrames(); ++f) {
    double& largest = near_junction[f] ? junction : normal;
    double& root_largest = near_junction[f] ? root_junction : root_normal;
    largest = std::max(largest, LargestJointStep(positions, f));
    root_largest = std::max(root_largest, (positions[f][0] - positions[f - 1][0]).norm());
  }
  std::printf(
      "largest step per frame, away from junctions / at them: any joint %.1f / %.1f mm,"
      " pelvis %.1f / %.1f mm\n",
      normal, junction, root_normal, root_junction);
  EXPECT_GT(root_normal, 30.0);  // a walk, not a still pose
  EXPECT_LT(junction, 1.3 * normal);
  EXPECT_LT(root_junction, 1.3 * root_normal);

  for (size_t s = 1; s < report.segments.size(); ++s) {
    const ChainSegment& piece = report.segments[s];
    const Motion source = ResampleMotion(clips[piece.clip], 30.0);
    const auto source_positions = JointPositions(source);
    const int begin = piece.first_frame + piece.blend_frames + 1;
    const int end =
        piece.first_frame + piece.frames - (s + 1 < report.segments.size() ? transition : 0);
    ASSERT_LT(begin + 5, end);
    const int source_begin = piece.first_source_frame + (begin - piece.first_frame);
    const double yaw = Heading(walk, begin) - Heading(source, source_begin);
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d shift =
        positions[begin][0] - rotation * source_positions[source_begin][0];
    for (int f = begin; f < end; ++f) {
      const int g = source_begin + (f - begin);
      for (size_t j = 0; j < positions[f].size(); ++j)
        ASSERT_LT((positions[f][j] - (rotation * source_positions[g][j] + shift)).norm(), 1e-3)
            << "piece " << s << " frame " << f << " joint " << j;
    }
  }
}

// Each junction turns the walk by the reported turn: the travel direction of
// a piece minus that of the piece before, less the clips' own change of
// direction, is the turn (CMU walks are nearly straight).
TEST(ChainWalksTest, JunctionsTurnByTheReportedAngle) {
  const std::vector<Motion> clips = Clips({"39_01", "39_02", "39_03", "39_04"});
  ChainReport report;
  const Motion walk = ChainWalks(clips, ChainOptions(), &report);
  const auto travel_deg = [](const Motion& motion, int from, int to) {
    const Eigen::Vector3d d = motion.frames.row(to).head<3>() - motion.frames.row(from).head<3>();
    return std::atan2(d.x(), d.z()) * 180.0 / M_PI;
  };
  for (size_t s = 1; s < report.segments.size(); ++s) {
    const ChainSegment &before = report.segments[s - 1], &piece = report.segments[s];
    const double change =
        travel_deg(walk, piece.first_frame + piece.blend_frames,
                   piece.first_frame + piece.frames - 1) -
        travel_deg(walk, before.first_frame + before.blend_frames, piece.first_frame);
    EXPECT_NEAR(WrapDeg(change - piece.turn_deg), 0.0, 15.0) << "junction " << s;
  }
  // Around a square: the preferred 90-degree left turn fits the first
  // junctions.
  EXPECT_DOUBLE_EQ(report.segments[1].turn_deg, 90.0);
}

TEST(ChainWalksTest, RepeatsToTheFrameCountAndStaysInTheArea) {
  std::vector<std::string> names;
  for (const char* n :
       {"01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "12", "13", "14"})
    names.push_back(std::string("39_") + n);
  ChainOptions options;
  options.min_frames = 3000;
  options.clip_names = names;
  ChainReport report;
  const Motion walk = ChainWalks(Clips(names), options, &report);
  EXPECT_GE(walk.NumFrames(), 3000);
  EXPECT_LT(walk.NumFrames(),
            3000 + 120);  // ends with the clip that passed 3000
  // Pieces tile the walk, cycling through the clips in order.
  int next = 0;
  for (size_t s = 0; s < report.segments.size(); ++s) {
    EXPECT_EQ(report.segments[s].clip, static_cast<int>(s % names.size()));
    EXPECT_EQ(report.segments[s].name, names[s % names.size()]);
    EXPECT_EQ(report.segments[s].first_frame, next - (s ? report.transition_frames : 0));
    next = report.segments[s].first_frame + report.segments[s].frames;
  }
  EXPECT_EQ(next, walk.NumFrames());
  // Every pelvis position in the square (the sway and the overlaps may leave
  // the predicted path by a little).
  const Eigen::Vector3d forward = report.area_forward;
  const Eigen::Vector3d left(forward.z(), 0.0, -forward.x());
  double worst = -1e9, root_y_low = 1e9, root_y_high = -1e9;
  for (int f = 0; f < walk.NumFrames(); ++f) {
    const Eigen::Vector3d root = walk.frames.row(f).head<3>().transpose();
    const Eigen::Vector3d d = root - report.area_center_mm;
    worst = std::max(worst, std::max(std::abs(d.dot(forward)), std::abs(d.dot(left))) -
                                report.area_half_size_mm);
    root_y_low = std::min(root_y_low, root.y());
    root_y_high = std::max(root_y_high, root.y());
  }
  std::printf("area half-size %.0f mm; the pelvis comes within %.0f mm of its border\n",
              report.area_half_size_mm, -worst);
  EXPECT_LT(worst, 150.0);
  EXPECT_GT(report.area_half_size_mm, 1500.0);
  EXPECT_LT(report.area_half_size_mm, 4000.0);
  EXPECT_LT(root_y_high - root_y_low,
            200.0);  // still walking upright on the floor
}

TEST(ChainWalksTest, OneClipRepeatedToTheFrameCount) {
  ChainOptions options;
  options.min_frames = 250;
  ChainReport report;
  const Motion walk = ChainWalks({Clip("39_05")}, options, &report);
  EXPECT_GE(walk.NumFrames(), 250);
  EXPECT_GE(report.segments.size(), 3u);
  for (const ChainSegment& piece : report.segments) EXPECT_EQ(piece.clip, 0);
}

TEST(ChainWalksTest, ClipsOfAnotherSubjectAreRefused) {
  ChainOptions options;
  options.clip_names = {"39_01.amc", "07_01.amc"};
  try {
    ChainWalks(Clips({"39_01", "07_01"}), options);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("07_01.amc: not the same skeleton as 39_01.amc"), std::string::npos)
        << message;
  }
}

TEST(ChainWalksTest, BadOptionsAndShortClipsAreRefused) {
  const Motion clip = Clip("39_01");
  ChainOptions options;
  options.transition_s = 0.0;
  EXPECT_THROW(ChainWalks({clip}, options), Error);
  options = ChainOptions();
  options.min_frames = -1;
  EXPECT_THROW(ChainWalks({clip}, options), Error);
  EXPECT_THROW(ChainWalks({}, ChainOptions()), Error);
  Motion short_clip = clip;
  short_clip.frames.conservativeResize(40,
                                       Eigen::NoChange);  // 10 frames at 30 fps
  EXPECT_THROW(ChainWalks({clip, short_clip}, ChainOptions()), Error);
}

}  // namespace
}  // namespace llctrack
