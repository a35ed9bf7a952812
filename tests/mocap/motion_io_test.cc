#include "llctrack/mocap/motion_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

TEST(ReadMotionFile, DispatchesOnExtension) {
  const Motion amc = ReadMotionFile(AssetPath("cmu/amc/07/07_01.amc"));
  EXPECT_EQ(amc.NumFrames(), 316);
  EXPECT_EQ(amc.skeleton.joints[0].name, "root");
  const Motion bvh = ReadMotionFile(AssetPath("cmu/bvh/07_01.bvh"));
  EXPECT_EQ(bvh.NumFrames(), 317);
  EXPECT_EQ(bvh.skeleton.joints[0].name, "Hips");
}

TEST(ReadMotionFile, ResamplesToTargetRate) {
  MotionReadOptions options;
  options.target_fps = 30;
  const Motion motion = ReadMotionFile(AssetPath("cmu/amc/39/39_07.amc"), options);
  EXPECT_EQ(motion.fps, 30.0);
  const Motion full = ReadMotionFile(AssetPath("cmu/amc/39/39_07.amc"));
  EXPECT_EQ(motion.NumFrames(), (full.NumFrames() + 3) / 4);
  EXPECT_TRUE(motion.frames.row(2) == full.frames.row(8));
}

TEST(ReadMotionFile, UsesGivenAsfAndBvhOptions) {
  MotionReadOptions options;
  options.asf_path = AssetPath("cmu/amc/07/07.asf");
  options.bvh.unit_mm = 1;
  EXPECT_EQ(ReadMotionFile(AssetPath("cmu/amc/07/07_01.amc"), options).NumFrames(), 316);
  const Motion bvh = ReadMotionFile(AssetPath("cmu/bvh/07_01.bvh"), options);
  EXPECT_EQ(bvh.skeleton.file_unit_mm, 1.0);
}

TEST(ReadMotionFile, UppercaseExtension) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("llctrack_motion_io_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(AssetPath("cmu/bvh/39_08.bvh"), dir / "WALK.BVH",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(ReadMotionFile((dir / "WALK.BVH").string()).NumFrames(), 351);
  std::filesystem::remove_all(dir);
}

TEST(ReadMotionFile, RejectsUnknownExtension) {
  try {
    ReadMotionFile("walk.c3d");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("walk.c3d: unsupported motion file extension"));
  }
}

}  // namespace
}  // namespace llctrack
