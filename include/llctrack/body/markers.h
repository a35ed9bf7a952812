// The 15 evaluation markers (paper Sec. 4, after Sigal et al. [28]: "15 markers
// which correspond roughly to the locations of the joints and 'ends' of the
// limbs"), in world millimetres.
//
// Canonical names, in this fixed order (the column order of truth_markers.csv
// and markers.csv), and where each sits (canonical joints, body/joint_names.h):
//   pelvis     the root joint (CMU: centre between the hips)
//   thorax     base of the neck, the top of the torso cylinder (lowerneck / Neck)
//   head       top of the head, the end of the head cylinder (end of the head bone)
//   lshoulder  lhumerus / LeftArm         rshoulder  rhumerus / RightArm
//   lelbow     lradius / LeftForeArm      relbow     rradius / RightForeArm
//   lwrist     lwrist / LeftHand          rwrist     rwrist / RightHand
//   lhip       lfemur / LeftUpLeg         rhip       rfemur / RightUpLeg
//   lknee      ltibia / LeftLeg           rknee      rtibia / RightLeg
//   lankle     lfoot / LeftFoot           rankle     rfoot / RightFoot
// (a joint "sits at the start of its bone": lradius is the elbow, etc.)
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace llctrack {

enum class MarkerId : int {
  kPelvis = 0,
  kThorax,
  kHead,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kLeftHip,
  kLeftKnee,
  kLeftAnkle,
  kRightHip,
  kRightKnee,
  kRightAnkle,
  kCount
};
inline constexpr int kNumMarkers = static_cast<int>(MarkerId::kCount);

// "pelvis", "thorax", "head", "lshoulder", ...
const char* MarkerName(MarkerId id);
// All 15 names in MarkerId order.
const std::vector<std::string>& MarkerNames();

// One pose's markers, world mm, indexed by MarkerId.
struct Markers {
  std::array<Eigen::Vector3d, kNumMarkers> positions_mm;

  const Eigen::Vector3d& operator[](MarkerId id) const {
    return positions_mm[static_cast<int>(id)];
  }
  Eigen::Vector3d& operator[](MarkerId id) { return positions_mm[static_cast<int>(id)]; }
  // As a vector (e.g. for MarkerTable::AddFrame), in MarkerId order.
  std::vector<Eigen::Vector3d> ToVector() const {
    return std::vector<Eigen::Vector3d>(positions_mm.begin(), positions_mm.end());
  }
};

}  // namespace llctrack
