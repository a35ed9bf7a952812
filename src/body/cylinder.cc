#include "llctrack/body/cylinder.h"

namespace llctrack {

const char* BodyPartName(BodyPart part) {
  switch (part) {
    case BodyPart::kTorso:
      return "torso";
    case BodyPart::kHead:
      return "head";
    case BodyPart::kLeftUpperArm:
      return "left_upper_arm";
    case BodyPart::kLeftLowerArm:
      return "left_lower_arm";
    case BodyPart::kRightUpperArm:
      return "right_upper_arm";
    case BodyPart::kRightLowerArm:
      return "right_lower_arm";
    case BodyPart::kLeftUpperLeg:
      return "left_upper_leg";
    case BodyPart::kLeftLowerLeg:
      return "left_lower_leg";
    case BodyPart::kRightUpperLeg:
      return "right_upper_leg";
    case BodyPart::kRightLowerLeg:
      return "right_lower_leg";
    case BodyPart::kLeftFoot:
      return "left_foot";
    case BodyPart::kRightFoot:
      return "right_foot";
    case BodyPart::kCount:
      break;
  }
  return "unknown";
}

}  // namespace llctrack
