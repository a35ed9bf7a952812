// Motion-capture clips as training and validation data for the learning: the
// clips resampled to the tracker's frame rate and turned into pose vectors y
// (body/pose_vector.h) under one parameterisation.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

struct MotionClip {
  std::string path;  // as given
  Motion motion;     // resampled to the requested frame rate
};

// Reads every file (BVH or ASF/AMC, mocap/motion_io.h) resampled to `fps`
// (> 0). Throws llctrack::Error naming the file for unreadable input or a
// clip with no frames.
std::vector<MotionClip> ReadMotionClips(const std::vector<std::string>& paths, double fps);

// The parameterisation to learn `clips` with: the default components
// (D = 28) on the first clip's skeleton, with the values of the channels y
// does not carry fixed at their mean over all clips. Every clip must have the
// first one's joint and channel layout (throws llctrack::Error naming the
// clip and the difference otherwise).
PoseParameterization ParameterizeClips(const std::vector<MotionClip>& clips);

// All clips' pose vectors stacked in clip order: sum of frames x D, radians.
// Each clip must match `pose` (llctrack::Error naming the clip otherwise).
// `offsets`, when not empty, holds one D-vector per clip, added to each of
// that clip's rows (learn/person_offsets.h).
Eigen::MatrixXd StackPoses(const PoseParameterization& pose, const std::vector<MotionClip>& clips,
                           const std::vector<Eigen::VectorXd>& offsets = {});

}  // namespace llctrack
