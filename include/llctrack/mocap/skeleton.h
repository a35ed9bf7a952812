// One skeleton/motion representation for every mocap format llctrack reads
// (BVH, ASF/AMC). Readers convert into it; writers convert out of it.
//
// Conventions (all readers guarantee them):
//  * World frame: Y up, millimetres, right-handed (CMU's and BVH's convention).
//  * A joint sits at the *start* of its bone. `offset_mm` is the joint's rest
//    position relative to its parent joint, expressed in the parent's
//    rest-pose frame, which is aligned with the world at rest (BVH semantics).
//  * `axis_from_rest` is the fixed pre-rotation of the joint's degrees of freedom
//    (ASF's `axis` C). BVH joints have the identity. The joint's local rotation
//    is   local = axis_from_rest * R(channels) * axis_from_rest^T.
//  * Rotation channels compose in their listed order, first listed outermost:
//    channels [Z, Y, X] mean R = Rz * Ry * Rx (column vectors). This is BVH's
//    rule; the ASF/AMC reader lists AMC's `dof rx ry rz` as [Z, Y, X].
//  * Motion values: rotations in degrees, translations in millimetres.
//  * Joint world transform:
//      world_from_joint = world_from_parent * Translate(offset_mm) * local
//    and for the root, the translation channels add to offset_mm.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace llctrack {

enum class ChannelType { kXPosition, kYPosition, kZPosition, kXRotation, kYRotation, kZRotation };

bool IsRotation(ChannelType type);
// BVH spelling: "Xposition", ..., "Zrotation".
const char* BvhChannelName(ChannelType type);
// 0, 1, 2 for X, Y, Z.
int ChannelAxis(ChannelType type);

// The allowed range of one channel's value: degrees for rotations, mm for
// translations; min <= max, either may be infinite.
struct ChannelRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct Joint {
  std::string name;
  int parent = -1;  // index into Skeleton::joints; -1 for the root
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axis_from_rest = Eigen::Matrix3d::Identity();
  std::vector<ChannelType> channels;
  // Bone end of a leaf joint (BVH "End Site"), relative to the joint.
  std::optional<Eigen::Vector3d> end_site_mm;
  // Joint limits, parallel to `channels` (limits[i] bounds channels[i]), or
  // empty when the file states none. ASF: the bone's `limits` (the reader
  // reorders them with the dofs); BVH states none.
  std::vector<ChannelRange> limits;
};

// Joints are stored parents first (joints[i].parent < i), root at index 0.
struct Skeleton {
  std::string name;
  std::vector<Joint> joints;
  // Millimetres per length unit of the file the skeleton was read from
  // (ASF: 25.4 / `:units length`; BVH: the unit chosen). The skeleton itself
  // is always in mm; readers of companion files (AMC root translation) scale
  // by this. 1 for skeletons built in code.
  double file_unit_mm = 1.0;

  int JointIndex(const std::string& name) const;  // -1 when absent
  int NumChannels() const;
  // Index of the first channel of joint j in a frame's channel vector.
  int ChannelOffset(int joint) const;
  std::vector<int> Children(int joint) const;
  // Throws llctrack::Error when parents are out of order or names repeat.
  void Validate(const std::string& source) const;
};

// The largest channel values a motion file may hold (ReadBvh, ReadAmc refuse
// more): a translation of 10 km from the origin, and a rotation of 10^5
// degrees (a wound-up angle of about 280 turns).
inline constexpr double kMaxMotionTranslationMm = 1e7;
inline constexpr double kMaxMotionAngleDeg = 1e5;

// F frames x Skeleton::NumChannels() values, row f = frame f.
struct Motion {
  Skeleton skeleton;
  double fps = 120.0;
  Eigen::MatrixXd frames;

  int NumFrames() const { return static_cast<int>(frames.rows()); }
};

// Rotation of one joint relative to its parent (local = C * R(channels) * C^T),
// from the joint's slice of a frame's channel values.
Eigen::Matrix3d JointLocalRotation(const Joint& joint, const double* channel_values);

// Rotation channels of a joint for a given local rotation: the inverse of
// JointLocalRotation for joints with three rotation channels (exact), and a
// projection onto the joint's axes for joints with fewer. Translation channels
// are left untouched.
void SetJointLocalRotation(const Joint& joint, const Eigen::Matrix3d& local,
                           double* channel_values);

// As SetJointLocalRotation, but among the channel values that give the same
// rotation (each angle +-360 deg; for three channels also the second Euler
// solution) picks those nearest `reference_values` — a slice laid out like
// channel_values, typically the previous frame — so angle curves stay
// continuous over time. Translation channels are left untouched.
void SetJointLocalRotationNear(const Joint& joint, const Eigen::Matrix3d& local,
                               const double* reference_values, double* channel_values);

// world_from_joint for every joint of one frame (size = number of joints).
std::vector<Eigen::Isometry3d> ComputeJointTransforms(const Skeleton& skeleton,
                                                      const Eigen::VectorXd& frame_channels);

// World positions (mm) of every joint, one frame.
std::vector<Eigen::Vector3d> ComputeJointPositions(const Skeleton& skeleton,
                                                   const Eigen::VectorXd& frame_channels);

}  // namespace llctrack
