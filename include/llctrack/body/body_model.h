// The tracker's body model: a subject's kinematic tree (bone lengths from its
// skeleton's offsets, mm) posed by forward kinematics into tapered cylinders
// (BodyGeometry) and the 15 evaluation markers (Markers), world millimetres.
//
// Cylinders (start -> end, canonical joints of body/joint_names.h; a joint
// sits at the start of its bone):
//   torso        root (pelvis)        -> lowerneck (base of the neck)
//   head         upperneck (mid neck) -> end of the head bone (crown)
//   upper arm    lhumerus (shoulder)  -> lradius (elbow)       (and right)
//   lower arm    lradius (elbow)      -> lwrist (wrist)
//   upper leg    lfemur (hip)         -> ltibia (knee)
//   lower leg    ltibia (knee)        -> lfoot (ankle)
//   foot         lfoot (ankle)        -> end of the toes (toe tip); optional
// "End of a bone" is the leaf joint's end site; a head without one ends one
// upperneck->head length beyond the head joint, toes without one at the toes
// joint. Parts are listed in BodyPart order (feet last, when included).
// Radii come from the Subject (subject.json).
//
// Forward kinematics follows mocap/skeleton.h exactly (it equals
// ComputeJointTransforms on the channels PoseParameterization::ToChannels
// gives), but evaluates only the joints the cylinders and markers need and
// reuses constant local transforms of joints whose channels are fixed.
// Pose() is thread-safe and allocation-free once the outputs have their size.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/body/markers.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/body/subject.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

class BodyModel {
 public:
  // Throws llctrack::Error when the skeleton lacks a joint the body needs, or
  // when `pose` or `subject` was made for a skeleton of another layout or
  // other bone lengths.
  BodyModel(const Skeleton& skeleton, const PoseParameterization& pose, const Subject& subject);

  const Skeleton& skeleton() const { return skeleton_; }
  const PoseParameterization& pose_parameterization() const { return pose_; }
  const Subject& subject() const { return subject_; }
  int NumParts() const { return static_cast<int>(part_points_.size()); }

  // One pose. Either output may be null. state.y must have pose().Dims() values.
  void Pose(const PoseState& state, BodyGeometry* geometry, Markers* markers) const;
  // Many poses (e.g. all hypotheses of a frame), in parallel for large
  // batches; outputs are resized to states.size(). Either may be null.
  void Pose(const std::vector<PoseState>& states, std::vector<BodyGeometry>* geometries,
            std::vector<Markers>* markers) const;
  // A full mocap frame (skeleton channel layout, degrees / mm) with every
  // channel as given, dropped ones included: the truth for synthetic data.
  void PoseChannels(const Eigen::VectorXd& frame_channels, BodyGeometry* geometry,
                    Markers* markers) const;

 private:
  // A point rigidly attached to a joint: world = world_from_joint * local.
  struct AttachedPoint {
    int joint = 0;
    Eigen::Vector3d local_mm = Eigen::Vector3d::Zero();
  };
  // One rotation channel of a joint whose value varies with the pose.
  struct ChannelSource {
    int axis = 0;      // 0, 1, 2 for X, Y, Z
    int y_index = -1;  // component of y, or -1 for a fixed value
    double fixed_rad = 0.0;
  };
  // How to evaluate one needed joint's parent_from_joint.
  struct JointStep {
    int joint = 0;
    int parent = -1;
    bool constant = true;  // all channels fixed: parent_from_joint precomputed
    Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();
    Eigen::Matrix3d axis_from_rest = Eigen::Matrix3d::Identity();
    std::vector<ChannelSource> channels;  // rotation channels, listed order
  };

  void BuildPoints();
  void BuildSteps();
  void ComputeTransforms(const PoseState& state, std::vector<Eigen::Isometry3d>* world) const;
  void Emit(const std::vector<Eigen::Isometry3d>& world_from_joint, BodyGeometry* geometry,
            Markers* markers) const;

  Skeleton skeleton_;
  PoseParameterization pose_;
  Subject subject_;
  std::vector<std::pair<AttachedPoint, AttachedPoint>> part_points_;  // per emitted part
  std::vector<BodyPart> parts_;
  std::array<AttachedPoint, kNumMarkers> marker_points_;
  std::vector<JointStep> steps_;  // needed joints, parents first
};

}  // namespace llctrack
