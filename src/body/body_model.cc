#include "llctrack/body/body_model.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <set>

#include "llctrack/body/joint_names.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {
constexpr double kRadPerDeg = M_PI / 180.0;
// Below this many poses a batch runs serially: the parallel overhead would
// cost more than it saves.
constexpr size_t kParallelBatch = 64;

std::string SkeletonLabel(const Skeleton& skeleton) {
  return skeleton.name.empty() ? std::string("skeleton") : "skeleton '" + skeleton.name + "'";
}

// R_axis(angle) without the generality (and cost) of an angle-axis conversion.
Eigen::Matrix3d ElementaryRotation(int axis, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0:
      r << 1, 0, 0, 0, c, -s, 0, s, c;
      break;
    case 1:
      r << c, 0, s, 0, 1, 0, -s, 0, c;
      break;
    default:
      r << c, -s, 0, s, c, 0, 0, 0, 1;
      break;
  }
  return r;
}

// Scratch transforms for one thread's Pose() calls (sized once per skeleton size).
std::vector<Eigen::Isometry3d>& ThreadScratch(size_t size) {
  thread_local std::vector<Eigen::Isometry3d> scratch;
  if (scratch.size() < size) scratch.resize(size);
  return scratch;
}
}  // namespace

BodyModel::BodyModel(const Skeleton& skeleton, const PoseParameterization& pose,
                     const Subject& subject)
    : skeleton_(skeleton), pose_(pose), subject_(subject) {
  std::string why;
  if (!pose_.Matches(skeleton_, &why))
    ThrowFileError(SkeletonLabel(skeleton_), "the pose parameterisation does not fit: " + why);
  if (!subject_.Matches(skeleton_, &why))
    ThrowFileError(SkeletonLabel(skeleton_), "the subject was made for another skeleton: " + why);
  subject_ = WithBoneLengthsOf(subject_, skeleton_);  // a version-1 file's keys made current
  BuildPoints();
  BuildSteps();
}

void BodyModel::BuildPoints() {
  auto joint = [this](const char* canonical) {
    const int index = FindJoint(skeleton_, canonical);
    if (index < 0)
      ThrowFileError(SkeletonLabel(skeleton_), std::string("has no joint '") + canonical +
                                                   "' (or alias), which the body model needs");
    return index;
  };
  auto origin = [&](const char* canonical) { return AttachedPoint{joint(canonical), {0, 0, 0}}; };
  // The end of a bone: its end site, else `fallback` in the joint's frame.
  auto bone_end = [&](const char* canonical, const Eigen::Vector3d& fallback) {
    const int j = joint(canonical);
    const auto& end_site = skeleton_.joints[j].end_site_mm;
    return AttachedPoint{j, end_site ? *end_site : fallback};
  };
  const int head = joint("head");
  const AttachedPoint crown = bone_end("head", skeleton_.joints[head].offset_mm);
  const AttachedPoint ltoe_tip = bone_end("ltoes", Eigen::Vector3d::Zero());
  const AttachedPoint rtoe_tip = bone_end("rtoes", Eigen::Vector3d::Zero());

  auto add = [&](BodyPart part, AttachedPoint start, AttachedPoint end) {
    parts_.push_back(part);
    part_points_.emplace_back(start, end);
  };
  add(BodyPart::kTorso, origin("root"), origin("lowerneck"));
  add(BodyPart::kHead, origin("upperneck"), crown);
  add(BodyPart::kLeftUpperArm, origin("lhumerus"), origin("lradius"));
  add(BodyPart::kLeftLowerArm, origin("lradius"), origin("lwrist"));
  add(BodyPart::kRightUpperArm, origin("rhumerus"), origin("rradius"));
  add(BodyPart::kRightLowerArm, origin("rradius"), origin("rwrist"));
  add(BodyPart::kLeftUpperLeg, origin("lfemur"), origin("ltibia"));
  add(BodyPart::kLeftLowerLeg, origin("ltibia"), origin("lfoot"));
  add(BodyPart::kRightUpperLeg, origin("rfemur"), origin("rtibia"));
  add(BodyPart::kRightLowerLeg, origin("rtibia"), origin("rfoot"));
  if (subject_.include_feet) {
    add(BodyPart::kLeftFoot, origin("lfoot"), ltoe_tip);
    add(BodyPart::kRightFoot, origin("rfoot"), rtoe_tip);
  }

  auto set_marker = [this](MarkerId id, AttachedPoint point) {
    marker_points_[static_cast<int>(id)] = point;
  };
  set_marker(MarkerId::kPelvis, origin("root"));
  set_marker(MarkerId::kThorax, origin("lowerneck"));
  set_marker(MarkerId::kHead, crown);
  set_marker(MarkerId::kLeftShoulder, origin("lhumerus"));
  set_marker(MarkerId::kLeftElbow, origin("lradius"));
  set_marker(MarkerId::kLeftWrist, origin("lwrist"));
  set_marker(MarkerId::kRightShoulder, origin("rhumerus"));
  set_marker(MarkerId::kRightElbow, origin("rradius"));
  set_marker(MarkerId::kRightWrist, origin("rwrist"));
  set_marker(MarkerId::kLeftHip, origin("lfemur"));
  set_marker(MarkerId::kLeftKnee, origin("ltibia"));
  set_marker(MarkerId::kLeftAnkle, origin("lfoot"));
  set_marker(MarkerId::kRightHip, origin("rfemur"));
  set_marker(MarkerId::kRightKnee, origin("rtibia"));
  set_marker(MarkerId::kRightAnkle, origin("rfoot"));
}

void BodyModel::BuildSteps() {
  // Joints the points hang from, and all their ancestors.
  std::set<int> needed;
  auto need = [&](int j) {
    for (; j >= 0 && needed.insert(j).second; j = skeleton_.joints[j].parent) {
    }
  };
  for (const auto& [start, end] : part_points_) {
    need(start.joint);
    need(end.joint);
  }
  for (const AttachedPoint& point : marker_points_) need(point.joint);

  // y index of each channel that y carries.
  std::vector<int> y_index_of_channel(pose_.NumChannels(), -1);
  for (int k = 0; k < pose_.Dims(); ++k)
    if (pose_.components()[k].channel_index >= 0)
      y_index_of_channel[pose_.components()[k].channel_index] = k;

  const Eigen::VectorXd& fixed = pose_.fixed_channels();
  for (int j : needed) {  // ascending = parents first
    const Joint& joint = skeleton_.joints[j];
    const int offset = skeleton_.ChannelOffset(j);
    JointStep step;
    step.joint = j;
    step.parent = joint.parent;
    step.axis_from_rest = joint.axis_from_rest;
    step.parent_from_joint.translation() = joint.offset_mm;
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const ChannelType type = joint.channels[c];
      const int y_index = y_index_of_channel[offset + c];
      if (!IsRotation(type)) {
        step.parent_from_joint.translation()[ChannelAxis(type)] += fixed[offset + c];
        continue;
      }
      step.constant = step.constant && y_index < 0;
      step.channels.push_back({ChannelAxis(type), y_index, fixed[offset + c] * kRadPerDeg});
    }
    if (j == 0) step.constant = false;  // the root comes from pelvis_mm and the tilt
    if (step.constant)
      step.parent_from_joint.linear() = JointLocalRotation(joint, fixed.data() + offset);
    steps_.push_back(std::move(step));
  }
}

void BodyModel::ComputeTransforms(const PoseState& state,
                                  std::vector<Eigen::Isometry3d>* world) const {
  LLCTRACK_CHECK(state.y.size() == pose_.Dims())
      << "pose vector has " << state.y.size() << " values, model " << pose_.Dims();
  for (const JointStep& step : steps_) {
    Eigen::Isometry3d& world_from_joint = (*world)[step.joint];
    if (step.parent < 0) {  // root: pelvis_mm and Ry(heading) Rx(pitch) Rz(roll)
      world_from_joint.setIdentity();
      world_from_joint.translation() = state.pelvis_mm;
      world_from_joint.linear() = ComposeRootRotation(state.heading_rad, state.y[0], state.y[1]);
      continue;
    }
    if (step.constant) {
      world_from_joint = (*world)[step.parent] * step.parent_from_joint;
      continue;
    }
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    for (const ChannelSource& channel : step.channels)
      rotation *= ElementaryRotation(
          channel.axis, channel.y_index >= 0 ? state.y[channel.y_index] : channel.fixed_rad);
    Eigen::Isometry3d parent_from_joint;
    parent_from_joint.setIdentity();
    parent_from_joint.translation() = step.parent_from_joint.translation();
    parent_from_joint.linear() = step.axis_from_rest * rotation * step.axis_from_rest.transpose();
    world_from_joint = (*world)[step.parent] * parent_from_joint;
  }
}

void BodyModel::Emit(const std::vector<Eigen::Isometry3d>& world_from_joint, BodyGeometry* geometry,
                     Markers* markers) const {
  auto place = [&](const AttachedPoint& point) -> Eigen::Vector3d {
    return world_from_joint[point.joint] * point.local_mm;
  };
  if (geometry != nullptr) {
    geometry->parts.resize(part_points_.size());
    for (size_t i = 0; i < part_points_.size(); ++i) {
      TaperedCylinder& cylinder = geometry->parts[i];
      const PartRadii& radii = subject_.Radii(parts_[i]);
      cylinder.part = parts_[i];
      cylinder.start_mm = place(part_points_[i].first);
      cylinder.end_mm = place(part_points_[i].second);
      if (parts_[i] == BodyPart::kHead)
        cylinder.end_mm =
            cylinder.start_mm + subject_.head_length_scale * (cylinder.end_mm - cylinder.start_mm);
      cylinder.start_radius_mm = radii.start_mm;
      cylinder.end_radius_mm = radii.end_mm;
    }
  }
  if (markers != nullptr)
    for (int m = 0; m < kNumMarkers; ++m) markers->positions_mm[m] = place(marker_points_[m]);
}

void BodyModel::Pose(const PoseState& state, BodyGeometry* geometry, Markers* markers) const {
  std::vector<Eigen::Isometry3d>& world = ThreadScratch(skeleton_.joints.size());
  ComputeTransforms(state, &world);
  Emit(world, geometry, markers);
}

void BodyModel::Pose(const std::vector<PoseState>& states, std::vector<BodyGeometry>* geometries,
                     std::vector<Markers>* markers) const {
  if (geometries != nullptr) geometries->resize(states.size());
  if (markers != nullptr) markers->resize(states.size());
  auto pose_range = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      Pose(states[i], geometries != nullptr ? &(*geometries)[i] : nullptr,
           markers != nullptr ? &(*markers)[i] : nullptr);
  };
  if (states.size() < kParallelBatch) {
    pose_range(0, states.size());
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, states.size()),
                    [&](const tbb::blocked_range<size_t>& r) { pose_range(r.begin(), r.end()); });
}

void BodyModel::PoseChannels(const Eigen::VectorXd& frame_channels, BodyGeometry* geometry,
                             Markers* markers) const {
  Emit(ComputeJointTransforms(skeleton_, frame_channels), geometry, markers);
}

}  // namespace llctrack
