#include "llctrack/learn/training_data.h"

#include "llctrack/mocap/motion_io.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

void RequireMatch(const PoseParameterization& pose, const MotionClip& clip) {
  std::string why;
  if (!pose.Matches(clip.motion.skeleton, &why)) {
    ThrowFileError(clip.path, "skeleton does not match the model's pose parameterisation: " + why);
  }
}

}  // namespace

std::vector<MotionClip> ReadMotionClips(const std::vector<std::string>& paths, double fps) {
  LLCTRACK_CHECK(fps > 0);
  std::vector<MotionClip> clips;
  for (const std::string& path : paths) {
    MotionReadOptions options;
    options.target_fps = fps;
    MotionClip clip{path, ReadMotionFile(path, options)};
    if (clip.motion.NumFrames() == 0) ThrowFileError(path, "the clip has no frames");
    clips.push_back(std::move(clip));
  }
  return clips;
}

PoseParameterization ParameterizeClips(const std::vector<MotionClip>& clips) {
  if (clips.empty()) throw Error("no training clips");
  PoseParameterization pose = PoseParameterization::ForSkeleton(clips[0].motion.skeleton);
  std::vector<const Motion*> motions;
  for (const MotionClip& clip : clips) {
    RequireMatch(pose, clip);
    motions.push_back(&clip.motion);
  }
  pose.SetFixedValuesFromMotions(motions);
  return pose;
}

Eigen::MatrixXd StackPoses(const PoseParameterization& pose, const std::vector<MotionClip>& clips,
                           const std::vector<Eigen::VectorXd>& offsets) {
  LLCTRACK_CHECK(offsets.empty() || offsets.size() == clips.size());
  Eigen::Index rows = 0;
  for (const MotionClip& clip : clips) {
    RequireMatch(pose, clip);
    rows += clip.motion.NumFrames();
  }
  Eigen::MatrixXd stacked(rows, pose.Dims());
  Eigen::Index row = 0;
  for (size_t c = 0; c < clips.size(); ++c) {
    Eigen::MatrixXd poses = pose.PoseMatrix(clips[c].motion);
    if (!offsets.empty()) {
      LLCTRACK_CHECK(offsets[c].size() == poses.cols());
      poses.rowwise() += offsets[c].transpose();
    }
    stacked.middleRows(row, poses.rows()) = poses;
    row += poses.rows();
  }
  return stacked;
}

}  // namespace llctrack
