#include "llctrack/body/markers.h"

namespace llctrack {

const char* MarkerName(MarkerId id) {
  switch (id) {
    case MarkerId::kPelvis:
      return "pelvis";
    case MarkerId::kThorax:
      return "thorax";
    case MarkerId::kHead:
      return "head";
    case MarkerId::kLeftShoulder:
      return "lshoulder";
    case MarkerId::kLeftElbow:
      return "lelbow";
    case MarkerId::kLeftWrist:
      return "lwrist";
    case MarkerId::kRightShoulder:
      return "rshoulder";
    case MarkerId::kRightElbow:
      return "relbow";
    case MarkerId::kRightWrist:
      return "rwrist";
    case MarkerId::kLeftHip:
      return "lhip";
    case MarkerId::kLeftKnee:
      return "lknee";
    case MarkerId::kLeftAnkle:
      return "lankle";
    case MarkerId::kRightHip:
      return "rhip";
    case MarkerId::kRightKnee:
      return "rknee";
    case MarkerId::kRightAnkle:
      return "rankle";
    case MarkerId::kCount:
      break;
  }
  return "unknown";
}

const std::vector<std::string>& MarkerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (int m = 0; m < kNumMarkers; ++m) list.push_back(MarkerName(static_cast<MarkerId>(m)));
    return list;
  }();
  return names;
}

}  // namespace llctrack
