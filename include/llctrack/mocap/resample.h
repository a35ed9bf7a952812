// Changing a motion's frame rate, and making its angle curves continuous.
#pragma once

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// Resamples `motion` (at motion.fps) to `target_fps` (CMU captures at 120
// fps, the videos run at 30). Output frame k is the pose at time k /
// target_fps; there are ceil(frames * target_fps / fps) of them (316 frames
// at 120 -> 79 at 30), so the last one lies within the source's span. Where
// the time falls on a source frame (always, for 120 -> 30: frame k = source
// frame 4k) that frame is copied exactly; otherwise translations are
// interpolated linearly and each joint's local rotation by quaternion slerp,
// converted back with SetJointLocalRotationNear (nearest the linearly
// interpolated angles, so curves stay continuous). Throws llctrack::Error when
// target_fps or motion.fps is not positive and finite.
Motion ResampleMotion(const Motion& motion, double target_fps);

// The pose a fraction `w` in [0, 1] of the way from frame `a` to frame `b`
// (channel vectors of `skeleton`). Joints with three rotation channels: slerp
// of the local rotation (converted back nearest the linearly interpolated
// angles); joints with fewer: linear in their angles, each moved within 180
// deg of a's first (their rotations stay on the joint's own axes);
// translations: linear.
Eigen::VectorXd InterpolatePoses(const Skeleton& skeleton, const Eigen::VectorXd& a,
                                 const Eigen::VectorXd& b, double w);

// Removes 360-degree jumps from every rotation channel over time: each value
// is moved by a multiple of 360 deg to lie within 180 deg of the previous
// frame's. The pose of every frame is unchanged.
void UnwrapAngles(Motion* motion);

}  // namespace llctrack
