#include "llctrack/synth/landmarks.h"

#include <algorithm>
#include <cmath>

#include "llctrack/body/joint_names.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

SkeletonPoint JointOrigin(const Skeleton& skeleton, const std::string& source, const char* landmark,
                          const char* canonical_joint) {
  SkeletonPoint point;
  point.joint = FindJoint(skeleton, canonical_joint);
  if (point.joint < 0) {
    const CanonicalJoint* joint = FindCanonicalJoint(canonical_joint);
    const std::string alias = joint && !joint->aliases.empty() ? joint->aliases.front() : "";
    ThrowFileError(source, std::string("skeleton has no joint for the ") + landmark +
                               " (expected '" + canonical_joint + "'" +
                               (alias.empty() ? "" : " or '" + alias + "'") + ")");
  }
  return point;
}

// The far end of joint j's bone: its end site, or else its first child.
SkeletonPoint BoneEnd(const Skeleton& skeleton, const std::string& source, int joint,
                      const char* landmark) {
  SkeletonPoint point;
  point.joint = joint;
  point.end_site = true;
  const Joint& j = skeleton.joints[joint];
  if (j.end_site_mm) {
    point.end_offset_mm = *j.end_site_mm;
    return point;
  }
  const std::vector<int> children = skeleton.Children(joint);
  if (children.empty())
    ThrowFileError(source, "joint '" + j.name + "' (" + landmark + ") has no bone end");
  point.end_offset_mm = skeleton.joints[children.front()].offset_mm;
  return point;
}

// Follows first children from `joint` down to a leaf and returns the leaf's bone end.
SkeletonPoint ChainTip(const Skeleton& skeleton, const std::string& source, int joint,
                       const char* landmark) {
  for (std::vector<int> children = skeleton.Children(joint); !children.empty();
       children = skeleton.Children(joint))
    joint = children.front();
  return BoneEnd(skeleton, source, joint, landmark);
}

Eigen::Vector3d SafeNormalized(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double norm = v.norm();
  return norm > 1e-9 ? Eigen::Vector3d(v / norm) : fallback;
}

}  // namespace

Eigen::Vector3d SkeletonPoint::Evaluate(
    const std::vector<Eigen::Isometry3d>& world_from_joint) const {
  const Eigen::Isometry3d& frame = world_from_joint[joint];
  return end_site ? Eigen::Vector3d(frame * end_offset_mm) : Eigen::Vector3d(frame.translation());
}

LandmarkJoints FindLandmarkJoints(const Skeleton& skeleton, const std::string& source) {
  const auto origin = [&](const char* landmark, const char* canonical_joint) {
    return JointOrigin(skeleton, source, landmark, canonical_joint);
  };
  LandmarkJoints lm;
  lm.pelvis = origin("pelvis", "root");
  lm.lower_spine = origin("lower spine", "upperback");
  lm.chest = origin("chest", "thorax");
  lm.neck_base = origin("neck base", "lowerneck");
  lm.head_base = origin("head", "head");
  lm.head_top = BoneEnd(skeleton, source, lm.head_base.joint, "head top");

  lm.hip = {origin("left hip", "lfemur"), origin("right hip", "rfemur")};
  lm.knee = {origin("left knee", "ltibia"), origin("right knee", "rtibia")};
  lm.ankle = {origin("left ankle", "lfoot"), origin("right ankle", "rfoot")};
  lm.toe = {origin("left toe", "ltoes"), origin("right toe", "rtoes")};
  lm.toe_tip = {BoneEnd(skeleton, source, lm.toe.left.joint, "left toe tip"),
                BoneEnd(skeleton, source, lm.toe.right.joint, "right toe tip")};

  lm.shoulder = {origin("left shoulder", "lhumerus"), origin("right shoulder", "rhumerus")};
  lm.elbow = {origin("left elbow", "lradius"), origin("right elbow", "rradius")};
  lm.wrist = {origin("left wrist", "lwrist"), origin("right wrist", "rwrist")};
  lm.hand_tip = {ChainTip(skeleton, source, lm.wrist.left.joint, "left hand tip"),
                 ChainTip(skeleton, source, lm.wrist.right.joint, "right hand tip")};
  return lm;
}

BodyLandmarks EvaluateLandmarks(const LandmarkJoints& joints,
                                const std::vector<Eigen::Isometry3d>& world_from_joint) {
  const auto at = [&](const SkeletonPoint& p) { return p.Evaluate(world_from_joint); };
  const auto sided = [&](const Sided<SkeletonPoint>& p) {
    return Sided<Eigen::Vector3d>{at(p.left), at(p.right)};
  };
  BodyLandmarks b;
  b.pelvis = at(joints.pelvis);
  b.lower_spine = at(joints.lower_spine);
  b.chest = at(joints.chest);
  b.neck_base = at(joints.neck_base);
  b.head_base = at(joints.head_base);
  b.head_top = at(joints.head_top);
  b.hip = sided(joints.hip);
  b.knee = sided(joints.knee);
  b.ankle = sided(joints.ankle);
  b.toe = sided(joints.toe);
  b.toe_tip = sided(joints.toe_tip);
  b.shoulder = sided(joints.shoulder);
  b.elbow = sided(joints.elbow);
  b.wrist = sided(joints.wrist);
  b.hand_tip = sided(joints.hand_tip);
  return b;
}

Eigen::Vector3d BodyLandmarks::SpineUp() const {
  return SafeNormalized(neck_base - pelvis, Eigen::Vector3d::UnitY());
}

Eigen::Vector3d BodyLandmarks::PelvisLeft() const {
  // Orthogonal to the spine, so the torso frame built from it is a rotation.
  const Eigen::Vector3d up = SpineUp();
  const Eigen::Vector3d across = hip.left - hip.right;
  return SafeNormalized(across - across.dot(up) * up, up.unitOrthogonal());
}

Eigen::Vector3d BodyLandmarks::ChestLeft() const {
  const Eigen::Vector3d up = SafeNormalized(head_base - chest, SpineUp());
  const Eigen::Vector3d across = shoulder.left - shoulder.right;
  return SafeNormalized(across - across.dot(up) * up, PelvisLeft());
}

std::vector<Eigen::Isometry3d> JointTransformsAt(const Motion& motion, double frame) {
  LLCTRACK_CHECK(motion.NumFrames() > 0) << "empty motion";
  const int last = motion.NumFrames() - 1;
  frame = std::clamp(frame, 0.0, static_cast<double>(last));
  const int a = static_cast<int>(std::floor(frame));
  const int b = std::min(a + 1, last);
  const double alpha = frame - a;
  std::vector<Eigen::Isometry3d> from =
      ComputeJointTransforms(motion.skeleton, motion.frames.row(a).transpose());
  if (alpha < 1e-12 || a == b) return from;
  const std::vector<Eigen::Isometry3d> to =
      ComputeJointTransforms(motion.skeleton, motion.frames.row(b).transpose());
  for (size_t j = 0; j < from.size(); ++j) {
    const Eigen::Quaterniond qa(from[j].linear());
    const Eigen::Quaterniond qb(to[j].linear());
    const Eigen::Vector3d t = (1.0 - alpha) * from[j].translation() + alpha * to[j].translation();
    from[j].linear() = qa.slerp(alpha, qb).toRotationMatrix();
    from[j].translation() = t;
  }
  return from;
}

}  // namespace llctrack
