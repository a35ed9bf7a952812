// The tracker's body geometry: tapered cylinders in world millimetres.
//
// This is the hand-off between the body model (which poses cylinders by
// forward kinematics) and everything that draws or projects them (the OSMesa
// renderer, the analytic likelihood, the overlay tool).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace llctrack {

// Body part labels; the renderer writes label + 1 into its label image (0 is
// background). The order is fixed: files and shaders rely on it.
enum class BodyPart : int {
  kTorso = 0,
  kHead,
  kLeftUpperArm,
  kLeftLowerArm,
  kRightUpperArm,
  kRightLowerArm,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kRightUpperLeg,
  kRightLowerLeg,
  kLeftFoot,
  kRightFoot,
  kCount
};
inline constexpr int kNumBodyParts = static_cast<int>(BodyPart::kCount);
const char* BodyPartName(BodyPart part);

// A truncated cone between two points (a "tapered cylinder"), closed by flat
// caps. Radii in mm, points in world mm.
struct TaperedCylinder {
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_mm = Eigen::Vector3d::Zero();
  double start_radius_mm = 0.0;
  double end_radius_mm = 0.0;
  BodyPart part = BodyPart::kTorso;

  static TaperedCylinder Between(BodyPart part, const Eigen::Vector3d& start_mm,
                                 const Eigen::Vector3d& end_mm, double start_radius_mm,
                                 double end_radius_mm) {
    return {start_mm, end_mm, start_radius_mm, end_radius_mm, part};
  }
};

// One posed body: the cylinders of every part it has (feet are optional).
struct BodyGeometry {
  std::vector<TaperedCylinder> parts;
};

}  // namespace llctrack
