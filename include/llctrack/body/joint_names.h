// Canonical joint names and their aliases, so one body model serves both CMU
// ASF/AMC skeletons ("lfemur") and CMU cgspeed BVH skeletons ("LeftUpLeg").
//
// Canonical names are CMU ASF bone names (the root is "root"). A canonical
// joint is found in a skeleton by its canonical name or any alias, compared
// case-insensitively; the first joint that matches wins.
//
//   canonical   cgspeed BVH      ASF dof         canonical   cgspeed BVH      ASF dof
//   root        Hips             (root)          lclavicle   LeftShoulder     ry rz
//   lhipjoint   LHipJoint        -               lhumerus    LeftArm          rx ry rz
//   lfemur      LeftUpLeg        rx ry rz        lradius     LeftForeArm      rx
//   ltibia      LeftLeg          rx              lwrist      LeftHand         ry
//   lfoot       LeftFoot         rx rz           lhand       LeftFingerBase   rx rz
//   ltoes       LeftToeBase      rx              lfingers    LeftHandIndex1   rx
//   lowerback   LowerBack        rx ry rz        lthumb      LThumb           rx rz
//   upperback   Spine            rx ry rz        (and the same with r / Right / RThumb)
//   thorax      Spine1           rx ry rz
//   lowerneck   Neck             rx ry rz
//   upperneck   Neck1            rx ry rz
//   head        Head             rx ry rz
#pragma once

#include <string>
#include <vector>

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

struct CanonicalJoint {
  const char* name;                  // CMU ASF bone name
  std::vector<std::string> aliases;  // other spellings (cgspeed BVH first)
  // Rotation channels the CMU ASF gives this joint ("dof"), in x, y, z order.
  // Empty for joints without degrees of freedom and for the root.
  std::vector<ChannelType> asf_dofs;
};

// All canonical joints, in ASF bone order (root first).
const std::vector<CanonicalJoint>& CanonicalJoints();

// nullptr when `canonical_name` is not a canonical joint name.
const CanonicalJoint* FindCanonicalJoint(const std::string& canonical_name);

// Index in `skeleton` of the joint with this canonical name (or an alias);
// -1 when the skeleton has no such joint.
int FindJoint(const Skeleton& skeleton, const std::string& canonical_name);

// "rx", "ry", "rz" for rotation channels; "tx", "ty", "tz" for translations.
const char* ShortChannelName(ChannelType type);

}  // namespace llctrack
