// The pose vector y: the joint-angle parameterisation the learning (LLC, the
// paper's Sec. 3.2) and the trackers work in, and its exact mapping to and
// from a skeleton's channel values. Full description: docs/pose_vector.md.
//
// A frame of mocap channels splits into three parts (PoseState):
//  * pelvis_mm   — the root joint's world position (mm): the paper's P_t,
//                  tracked separately from y ("we ignore the global translation").
//  * heading_rad — the root's yaw about world +Y (radians), also tracked
//                  separately, so that y does not depend on walking direction.
//  * y           — D joint angles in radians (the paper's 28-dim y).
//
// Root rotation. The root's world rotation is decomposed, exactly both ways for
// |pitch| < 90 deg, as
//     world_from_root = Ry(heading) * Rx(pitch) * Rz(roll)
// (column vectors, right-hand rule; heading = 0 is the root's rest orientation).
// y keeps pitch and roll (components "root.pitch", "root.roll").
//
// Joint components. Every other component is one rotation channel of one
// joint, copied as is (degrees -> radians): component "lfemur.rx" is the value
// of lfemur's X-rotation channel. Joints are named canonically (CMU ASF names)
// and found in a skeleton by name or alias (body/joint_names.h), so CMU ASF
// and cgspeed BVH skeletons both work. y takes the channels that CMU's ASF
// gives the joint: a BVH knee ("LeftLeg", 3 channels) contributes only its
// Xrotation, like the ASF's "ltibia rx"; its other channels are held fixed.
//
// Default components (D = 28), in this order:
//   root.pitch root.roll                          2
//   lowerback.rx .ry .rz   upperback.rx .ry .rz   6
//   lhumerus.rx .ry .rz    lradius.rx             4
//   rhumerus.rx .ry .rz    rradius.rx             4
//   lfemur.rx .ry .rz      ltibia.rx              4
//   lfoot.rx .rz                                  2
//   rfemur.rx .ry .rz      rtibia.rx              4
//   rfoot.rx .rz                                  2
// The neck/head chain is dropped: over CMU walking its channels vary by less
// than 2 deg (s.d.), which moves the head by about 1 cm, while every other
// candidate moves a limb or the shoulders more. Add "lowerneck" to
// PoseParameterizationOptions::joints for D = 31.
//
// Fixed values. Every channel that y does not carry (fingers, wrists, toes,
// clavicles, thorax, neck, head, a BVH joint's extra channels) takes a fixed
// value stored in the parameterisation: zero by default, typically the
// training set's mean (SetFixedValuesFromMotion). Root channels are never
// fixed: they come from (pelvis_mm, heading_rad, root.pitch, root.roll).
//
// Exactness: for |pitch| < 90 deg, ToChannels(FromChannels(f)) reproduces every
// channel y carries and the root's position and rotation exactly (to rounding);
// the root's Euler channels may come back as an equivalent triple (differing by
// multiples of 360 deg). Dropped channels come back as their fixed values.
//
// Continuity: PoseStates()/PoseMatrix() unwrap heading and every y component
// along a motion, so consecutive frames never differ by a 2*pi jump.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// One pose, split for tracking: the paper's X_t = (P_t, y) plus the heading.
struct PoseState {
  Eigen::Vector3d pelvis_mm = Eigen::Vector3d::Zero();  // root joint, world mm
  double heading_rad = 0.0;                             // yaw about world +Y
  Eigen::VectorXd y;  // D joint angles, radians, in PoseParameterization order
};

// One entry of y.
struct PoseComponent {
  std::string name;   // "root.pitch", "root.roll", or "<canonical joint>.r{x,y,z}"
  std::string joint;  // the skeleton's own name of the joint ("lfemur", "LeftUpLeg")
  int joint_index = -1;
  // For joint components: the channel copied. For root.pitch / root.roll:
  // kXRotation / kZRotation (the axis of the tilt), channel_index = -1.
  ChannelType channel = ChannelType::kXRotation;
  int channel_index = -1;  // index into a frame's channel vector
};

// The default retained joints (canonical names), giving D = 28.
std::vector<std::string> DefaultPoseJoints();

struct PoseParameterizationOptions {
  // Canonical joint names (body/joint_names.h) whose ASF rotation channels y
  // keeps, in y order after root.pitch and root.roll. "root" must not appear
  // (its tilt is always kept). Default: DefaultPoseJoints().
  std::vector<std::string> joints = DefaultPoseJoints();

  bool Check(std::string* error) const;
};

class PoseParameterization {
 public:
  // An empty parameterisation (Dims() == 0); use ForSkeleton or FromJson.
  PoseParameterization() = default;

  // Throws llctrack::Error when the options are invalid, the skeleton's root
  // lacks X/Y/Z position and three rotation channels, a retained joint is
  // missing, or it lacks one of the channels its ASF has.
  static PoseParameterization ForSkeleton(const Skeleton& skeleton,
                                          const PoseParameterizationOptions& options = {});

  int Dims() const { return static_cast<int>(components_.size()); }
  const std::vector<PoseComponent>& components() const { return components_; }
  std::vector<std::string> ComponentNames() const;
  // Index in y of a component by name; -1 when absent.
  int ComponentIndex(const std::string& name) const;
  const PoseParameterizationOptions& options() const { return options_; }
  // The channel layout (joint names, channels, axes; offsets are not kept)
  // this parameterisation was made for.
  int NumChannels() const { return num_channels_; }

  // Frame channel values (degrees / mm, Skeleton layout) -> pose state.
  // The frame must have NumChannels() values (checked).
  PoseState FromChannels(const Eigen::VectorXd& frame) const;
  // Pose state -> a full frame: retained and root channels from the state,
  // every other channel its fixed value. state.y must have Dims() values.
  Eigen::VectorXd ToChannels(const PoseState& state) const;
  // The same into *frame (resized when needed; no allocation when sized).
  void ToChannels(const PoseState& state, Eigen::VectorXd* frame) const;

  // Every frame of a motion, unwrapped along time (see Continuity above).
  // The motion's skeleton must match (throws llctrack::Error otherwise).
  std::vector<PoseState> PoseStates(const Motion& motion) const;
  // N x D: row n = y of frame n (unwrapped), radians.
  Eigen::MatrixXd PoseMatrix(const Motion& motion) const;

  // The values of dropped channels, as a full frame (NumChannels() values;
  // entries of retained and root channels are ignored).
  const Eigen::VectorXd& fixed_channels() const { return fixed_channels_; }
  void SetFixedChannels(const Eigen::VectorXd& frame);
  // Fixed values := per-channel mean over all frames of the motions (circular
  // mean for rotation channels). Motions must match; at least one frame.
  void SetFixedValuesFromMotion(const Motion& motion);
  void SetFixedValuesFromMotions(const std::vector<const Motion*>& motions);
  void SetFixedValuesFromMotions(const std::vector<Motion>& motions);
  // True for channels y or the root determines; false for fixed channels.
  bool IsDetermined(int channel_index) const;

  // JSON object with the layout, the options, the component names and the
  // fixed values (see docs/pose_vector.md). FromJson throws llctrack::Error
  // "source: problem" for anything missing, mistyped or inconsistent.
  nlohmann::json ToJson() const;
  static PoseParameterization FromJson(const nlohmann::json& json, const std::string& source);

  // True when `skeleton` has the joint names and channel layout (and root
  // axis) this parameterisation was made for; otherwise false with a
  // one-line reason in *why (when non-null).
  bool Matches(const Skeleton& skeleton, std::string* why) const;

 private:
  static PoseParameterization Build(const Skeleton& layout,
                                    const PoseParameterizationOptions& options);

  PoseParameterizationOptions options_;
  Skeleton layout_;  // names, channels, axes of the skeleton (offsets zeroed)
  int num_channels_ = 0;
  std::vector<PoseComponent> components_;
  std::vector<bool> determined_;  // per channel
  Eigen::VectorXd fixed_channels_;
};

// The root tilt decomposition, exposed for tests and tools:
// world_from_root = Ry(heading) * Rx(pitch) * Rz(roll), angles in radians.
void DecomposeRootRotation(const Eigen::Matrix3d& world_from_root, double* heading_rad,
                           double* pitch_rad, double* roll_rad);
Eigen::Matrix3d ComposeRootRotation(double heading_rad, double pitch_rad, double roll_rad);

}  // namespace llctrack
