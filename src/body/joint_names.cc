#include "llctrack/body/joint_names.h"

#include <algorithm>
#include <cctype>

namespace llctrack {

namespace {
constexpr ChannelType kX = ChannelType::kXRotation;
constexpr ChannelType kY = ChannelType::kYRotation;
constexpr ChannelType kZ = ChannelType::kZRotation;

bool EqualsIgnoringCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

int FindByName(const Skeleton& skeleton, const std::string& name) {
  for (size_t i = 0; i < skeleton.joints.size(); ++i)
    if (EqualsIgnoringCase(skeleton.joints[i].name, name)) return static_cast<int>(i);
  return -1;
}
}  // namespace

const std::vector<CanonicalJoint>& CanonicalJoints() {
  // The dof lists are CMU's ASF ones (identical for every CMU subject).
  static const std::vector<CanonicalJoint> joints = {
      {"root", {"Hips", "pelvis"}, {}},
      {"lhipjoint", {"LHipJoint"}, {}},
      {"lfemur", {"LeftUpLeg"}, {kX, kY, kZ}},
      {"ltibia", {"LeftLeg"}, {kX}},
      {"lfoot", {"LeftFoot"}, {kX, kZ}},
      {"ltoes", {"LeftToeBase"}, {kX}},
      {"rhipjoint", {"RHipJoint"}, {}},
      {"rfemur", {"RightUpLeg"}, {kX, kY, kZ}},
      {"rtibia", {"RightLeg"}, {kX}},
      {"rfoot", {"RightFoot"}, {kX, kZ}},
      {"rtoes", {"RightToeBase"}, {kX}},
      {"lowerback", {"LowerBack"}, {kX, kY, kZ}},
      {"upperback", {"Spine"}, {kX, kY, kZ}},
      {"thorax", {"Spine1"}, {kX, kY, kZ}},
      {"lowerneck", {"Neck"}, {kX, kY, kZ}},
      {"upperneck", {"Neck1"}, {kX, kY, kZ}},
      {"head", {"Head"}, {kX, kY, kZ}},
      {"lclavicle", {"LeftShoulder"}, {kY, kZ}},
      {"lhumerus", {"LeftArm"}, {kX, kY, kZ}},
      {"lradius", {"LeftForeArm"}, {kX}},
      {"lwrist", {"LeftHand"}, {kY}},
      {"lhand", {"LeftFingerBase"}, {kX, kZ}},
      {"lfingers", {"LeftHandIndex1"}, {kX}},
      {"lthumb", {"LThumb"}, {kX, kZ}},
      {"rclavicle", {"RightShoulder"}, {kY, kZ}},
      {"rhumerus", {"RightArm"}, {kX, kY, kZ}},
      {"rradius", {"RightForeArm"}, {kX}},
      {"rwrist", {"RightHand"}, {kY}},
      {"rhand", {"RightFingerBase"}, {kX, kZ}},
      {"rfingers", {"RightHandIndex1"}, {kX}},
      {"rthumb", {"RThumb"}, {kX, kZ}},
  };
  return joints;
}

const CanonicalJoint* FindCanonicalJoint(const std::string& canonical_name) {
  for (const CanonicalJoint& joint : CanonicalJoints())
    if (canonical_name == joint.name) return &joint;
  return nullptr;
}

int FindJoint(const Skeleton& skeleton, const std::string& canonical_name) {
  const int direct = FindByName(skeleton, canonical_name);
  if (direct >= 0) return direct;
  const CanonicalJoint* canonical = FindCanonicalJoint(canonical_name);
  if (canonical == nullptr) return -1;
  for (const std::string& alias : canonical->aliases) {
    const int index = FindByName(skeleton, alias);
    if (index >= 0) return index;
  }
  return -1;
}

const char* ShortChannelName(ChannelType type) {
  switch (type) {
    case ChannelType::kXPosition:
      return "tx";
    case ChannelType::kYPosition:
      return "ty";
    case ChannelType::kZPosition:
      return "tz";
    case ChannelType::kXRotation:
      return "rx";
    case ChannelType::kYRotation:
      return "ry";
    case ChannelType::kZRotation:
      return "rz";
  }
  return "?";
}

}  // namespace llctrack
