#include "llctrack/body/pose_limits.h"

#include <cmath>
#include <map>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

struct AxisRanges {
  ChannelRange x, y, z;
};

// Degrees, cgspeed BVH frames. Flexion signs follow the CMU conversion: the
// knee bends with +X, the hip flexes with -X; the arms hang at Z = -90 (left)
// and +90 (right) deg. Ranges are those of the CMU ASF limits where the two
// frames agree (hips, knees, ankles, spine), and generous anatomical ones for
// the shoulders and forearms, whose BVH frames differ from the ASF's.
const std::map<std::string, AxisRanges>& BvhTable() {
  static const std::map<std::string, AxisRanges> table = {
      {"lowerback", {{-45, 45}, {-45, 45}, {-45, 45}}},
      {"upperback", {{-45, 45}, {-45, 45}, {-45, 45}}},
      {"thorax", {{-45, 45}, {-45, 45}, {-45, 45}}},
      {"lfemur", {{-160, 45}, {-70, 70}, {-70, 70}}},
      {"rfemur", {{-160, 45}, {-70, 70}, {-70, 70}}},
      {"ltibia", {{-10, 170}, {-45, 45}, {-45, 45}}},
      {"rtibia", {{-10, 170}, {-45, 45}, {-45, 45}}},
      {"lfoot", {{-60, 90}, {-70, 70}, {-70, 70}}},
      {"rfoot", {{-60, 90}, {-70, 70}, {-70, 70}}},
      {"lhumerus", {{-150, 150}, {-150, 150}, {-180, 90}}},
      {"rhumerus", {{-150, 150}, {-150, 150}, {-90, 180}}},
      {"lradius", {{-90, 90}, {-170, 10}, {-10, 170}}},
      {"rradius", {{-90, 90}, {-10, 170}, {-170, 10}}},
  };
  return table;
}

}  // namespace

ChannelRange DefaultBvhJointRange(const std::string& canonical_joint, ChannelType channel) {
  const auto it = BvhTable().find(canonical_joint);
  if (it == BvhTable().end() || !IsRotation(channel)) return {};
  switch (channel) {
    case ChannelType::kXRotation:
      return it->second.x;
    case ChannelType::kYRotation:
      return it->second.y;
    default:
      return it->second.z;
  }
}

bool PoseLimits::Contains(const Eigen::VectorXd& y, double tolerance_rad) const {
  LLCTRACK_CHECK(y.size() == lower.size());
  return ((y.array() >= lower.array() - tolerance_rad) &&
          (y.array() <= upper.array() + tolerance_rad))
      .all();
}

Eigen::VectorXd PoseLimits::Clamp(const Eigen::VectorXd& y) const {
  LLCTRACK_CHECK(y.size() == lower.size());
  return y.cwiseMax(lower).cwiseMin(upper);
}

PoseLimits PoseLimitsFor(const PoseParameterization& pose, const Skeleton& skeleton) {
  std::string why;
  if (!pose.Matches(skeleton, &why)) throw Error("joint limits: " + why);
  PoseLimits limits;
  limits.lower = Eigen::VectorXd::Constant(pose.Dims(), -INFINITY);
  limits.upper = Eigen::VectorXd::Constant(pose.Dims(), INFINITY);
  for (int i = 0; i < pose.Dims(); ++i) {
    const PoseComponent& component = pose.components()[i];
    if (component.channel_index < 0) continue;  // root.pitch, root.roll
    const Joint& joint = skeleton.joints[component.joint_index];
    ChannelRange range;
    if (joint.limits.empty()) {
      const std::string canonical = component.name.substr(0, component.name.rfind('.'));
      range = DefaultBvhJointRange(canonical, component.channel);
    } else {
      range = joint.limits[component.channel_index - skeleton.ChannelOffset(component.joint_index)];
    }
    limits.lower[i] = range.min * kRadPerDeg;
    limits.upper[i] = range.max * kRadPerDeg;
  }
  return limits;
}

}  // namespace llctrack
