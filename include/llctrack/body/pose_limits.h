// Joint limits of the pose vector y (body/pose_vector.h): the range each
// component may take, for the trackers that sample joint angles directly
// (track/particle_filter.h).
//
// Where a range comes from, per component:
//  * A joint component takes its joint's Skeleton limits for that channel
//    (ASF `limits`, mocap/skeleton.h), degrees converted to radians.
//  * A joint without limits (any BVH skeleton) takes the table
//    DefaultBvhJointRange below, stated in the frame of a CMU cgspeed BVH
//    joint (identity axis, rest pose aligned with the world, arms along +-X):
//    anatomical ranges wide enough for walking and everyday motion, checked
//    against the repository's BVH clips (tests/body/pose_limits_test.cc).
//  * root.pitch and root.roll, and joints in neither, are unbounded.
#pragma once

#include <Eigen/Core>
#include <string>

#include "llctrack/body/pose_vector.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// Per component of y (size pose.Dims()), radians; lower <= upper, entries may
// be infinite.
struct PoseLimits {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;

  // True when y (size Dims) lies within [lower - tolerance, upper + tolerance].
  bool Contains(const Eigen::VectorXd& y, double tolerance_rad = 0.0) const;
  // y clamped component-wise into [lower, upper].
  Eigen::VectorXd Clamp(const Eigen::VectorXd& y) const;
};

// The limits of `pose`'s components on `skeleton` (which the
// parameterisation must match: PoseParameterization::Matches).
PoseLimits PoseLimitsFor(const PoseParameterization& pose, const Skeleton& skeleton);

// The range (degrees) of one rotation channel of a canonical joint
// (body/joint_names.h) in the cgspeed BVH frame; unbounded for joints and
// channels the table does not list.
ChannelRange DefaultBvhJointRange(const std::string& canonical_joint, ChannelType channel);

}  // namespace llctrack
