// Anatomical landmarks of a mocap skeleton, for drawing the synthetic person.
//
// The synthetic person (synth/body_mesh.h) is deliberately NOT the tracker's
// cylinder model: it is built from these landmarks, which include points the
// tracker does not model (toe tips, hand tips, head top, neck base). Joints
// are found by canonical name; see FindLandmarkJoints.
//
// Units and frames: world millimetres, Y up (mocap/skeleton.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// A point on a skeleton: the origin of joint `joint`, or (when `end_site` is
// set) the end of that joint's bone, i.e. world_from_joint * end_offset_mm.
struct SkeletonPoint {
  int joint = -1;
  bool end_site = false;
  Eigen::Vector3d end_offset_mm = Eigen::Vector3d::Zero();  // in the joint's frame

  Eigen::Vector3d Evaluate(const std::vector<Eigen::Isometry3d>& world_from_joint) const;
};

// One side of the body (left or right).
template <typename T>
struct Sided {
  T left;
  T right;
};

// Where each landmark comes from on a given skeleton.
struct LandmarkJoints {
  SkeletonPoint pelvis, lower_spine, chest, neck_base, head_base, head_top;
  Sided<SkeletonPoint> hip, knee, ankle, toe, toe_tip;
  Sided<SkeletonPoint> shoulder, elbow, wrist, hand_tip;
};

// Finds the landmark joints by canonical name (body/joint_names.h, so CMU ASF
// and cgspeed BVH spellings both work):
//   pelvis     root         lower spine  upperback    chest     thorax
//   neck base  lowerneck    head base    head (its bone end = head top)
//   hip        lfemur       knee         ltibia       ankle     lfoot
//   toe        ltoes (its bone end = toe tip)
//   shoulder   lhumerus     elbow        lradius      wrist     lwrist
//   hand tip   the bone end at the end of the wrist's first-child chain
// (and the r spellings). A bone end is the joint's end site when it has one,
// else its first child's offset. Throws llctrack::Error "source: skeleton has
// no joint for the <landmark> (expected ...)" when one is missing.
LandmarkJoints FindLandmarkJoints(const Skeleton& skeleton, const std::string& source);

// Landmark positions of one posed frame, world mm.
struct BodyLandmarks {
  Eigen::Vector3d pelvis, lower_spine, chest, neck_base, head_base, head_top;
  Sided<Eigen::Vector3d> hip, knee, ankle, toe, toe_tip;
  Sided<Eigen::Vector3d> shoulder, elbow, wrist, hand_tip;

  // Unit vectors of the body (world): from the right to the left hip/shoulder,
  // and the facing direction (left x up, Y-up right-handed world).
  Eigen::Vector3d PelvisLeft() const;
  Eigen::Vector3d ChestLeft() const;
  Eigen::Vector3d SpineUp() const;  // pelvis -> neck base
};

BodyLandmarks EvaluateLandmarks(const LandmarkJoints& joints,
                                const std::vector<Eigen::Isometry3d>& world_from_joint);

// world_from_joint at a fractional frame index of `motion` (clamped to the
// clip): rotations slerped and translations interpolated linearly between the
// two neighbouring frames. Used for motion-blur sub-frames between video frames.
std::vector<Eigen::Isometry3d> JointTransformsAt(const Motion& motion, double frame);

}  // namespace llctrack
