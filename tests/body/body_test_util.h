// Shared fixtures for the body tests: a hand-made stick skeleton whose
// positions can be worked out on paper, and the bundled CMU motions.
#pragma once

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/skeleton.h"
#include "test_paths.h"

namespace llctrack::testing {

inline Joint MakeJoint(const std::string& name, int parent, Eigen::Vector3d offset,
                       std::vector<ChannelType> channels) {
  Joint joint;
  joint.name = name;
  joint.parent = parent;
  joint.offset_mm = offset;
  joint.channels = std::move(channels);
  return joint;
}

// A stick figure with every joint the body model and the default pose vector
// need, axis-aligned bones and ASF-style channel lists:
//   root (origin) ; lowerback (0) -> upperback (+100 y) -> lowerneck (+100 y)
//   -> upperneck (+50 y) -> head (+50 y), head end site +100 y.
//   lhumerus at upperback + (150, 100, 0), lradius +250 x, lwrist +200 x
//   (mirrored on the right).
//   lfemur at root + (100, 0, 0), ltibia -400 y, lfoot -400 y, ltoes +150 z,
//   toes end site +50 z (mirrored on the right).
// rtibia has axis_from_rest = Ry(90 deg), so its rx rotates about world -Z.
inline Skeleton MakeStickSkeleton() {
  using CT = ChannelType;
  const std::vector<CT> xyz = {CT::kZRotation, CT::kYRotation, CT::kXRotation};
  const std::vector<CT> x = {CT::kXRotation};
  const std::vector<CT> xz = {CT::kZRotation, CT::kXRotation};
  Skeleton s;
  s.name = "stick";
  s.joints.push_back(MakeJoint("root", -1, {0, 0, 0},
                               {CT::kXPosition, CT::kYPosition, CT::kZPosition, CT::kZRotation,
                                CT::kYRotation, CT::kXRotation}));
  s.joints.push_back(MakeJoint("lowerback", 0, {0, 0, 0}, xyz));    // 1
  s.joints.push_back(MakeJoint("upperback", 1, {0, 100, 0}, xyz));  // 2
  s.joints.push_back(MakeJoint("lowerneck", 2, {0, 100, 0}, xyz));  // 3
  s.joints.push_back(MakeJoint("upperneck", 3, {0, 50, 0}, xyz));   // 4
  s.joints.push_back(MakeJoint("head", 4, {0, 50, 0}, xyz));        // 5
  s.joints.back().end_site_mm = Eigen::Vector3d(0, 100, 0);
  s.joints.push_back(MakeJoint("lhumerus", 2, {150, 100, 0}, xyz));   // 6
  s.joints.push_back(MakeJoint("lradius", 6, {250, 0, 0}, x));        // 7
  s.joints.push_back(MakeJoint("lwrist", 7, {200, 0, 0}, {}));        // 8
  s.joints.push_back(MakeJoint("rhumerus", 2, {-150, 100, 0}, xyz));  // 9
  s.joints.push_back(MakeJoint("rradius", 9, {-250, 0, 0}, x));       // 10
  s.joints.push_back(MakeJoint("rwrist", 10, {-200, 0, 0}, {}));      // 11
  s.joints.push_back(MakeJoint("lfemur", 0, {100, 0, 0}, xyz));       // 12
  s.joints.push_back(MakeJoint("ltibia", 12, {0, -400, 0}, x));       // 13
  s.joints.push_back(MakeJoint("lfoot", 13, {0, -400, 0}, xz));       // 14
  s.joints.push_back(MakeJoint("ltoes", 14, {0, 0, 150}, x));         // 15
  s.joints.back().end_site_mm = Eigen::Vector3d(0, 0, 50);
  s.joints.push_back(MakeJoint("rfemur", 0, {-100, 0, 0}, xyz));  // 16
  s.joints.push_back(MakeJoint("rtibia", 16, {0, -400, 0}, x));   // 17
  s.joints.back().axis_from_rest =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.joints.push_back(MakeJoint("rfoot", 17, {0, -400, 0}, xz));  // 18
  s.joints.push_back(MakeJoint("rtoes", 18, {0, 0, 150}, x));    // 19
  s.joints.back().end_site_mm = Eigen::Vector3d(0, 0, 50);
  s.Validate("stick");
  return s;
}

// Each bone's length (mm) of an ASF file by bone name, read from its text
// alone (every `name` and `length` of :bonedata, times 25.4 / `:units length`
// as the CMU files' lengths are in inches over that factor): an account of
// the file independent of ReadAsf.
inline std::map<std::string, double> AsfBoneLengthsFromText(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, double> lengths;
  double unit_mm = 0.0;
  std::string section, line, name;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    if (key[0] == ':') section = key;
    if (section == ":units" && key == "length") {
      double per_inch = 0.0;
      words >> per_inch;
      unit_mm = 25.4 / per_inch;
    }
    if (section != ":bonedata") continue;
    if (key == "name") words >> name;
    if (key == "length") words >> lengths[name];
  }
  for (auto& [bone, length] : lengths) length *= unit_mm;
  return lengths;
}

// Every bundled CMU AMC file (subjects 07 and 39).
inline std::vector<std::string> AllCmuAmcPaths() {
  std::vector<std::string> paths;
  for (const char* trial : {"01", "02", "09", "10", "11"})
    paths.push_back(AssetPath(std::string("cmu/amc/07/07_") + trial + ".amc"));
  for (const char* trial :
       {"01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "12", "13", "14"})
    paths.push_back(AssetPath(std::string("cmu/amc/39/39_") + trial + ".amc"));
  return paths;
}

// Rotates a whole motion about the world Y axis through the origin.
inline Motion YawMotion(const Motion& motion, double yaw_rad) {
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Motion rotated = motion;
  const Joint& root = motion.skeleton.joints[0];
  for (int f = 0; f < motion.NumFrames(); ++f) {
    Eigen::VectorXd frame = motion.frames.row(f).transpose();
    Eigen::Vector3d position = root.offset_mm;
    for (size_t c = 0; c < root.channels.size(); ++c)
      if (!IsRotation(root.channels[c])) position[ChannelAxis(root.channels[c])] += frame[c];
    const Eigen::Vector3d moved = yaw * position - root.offset_mm;
    for (size_t c = 0; c < root.channels.size(); ++c)
      if (!IsRotation(root.channels[c])) frame[c] = moved[ChannelAxis(root.channels[c])];
    SetJointLocalRotation(root, yaw * JointLocalRotation(root, frame.data()), frame.data());
    rotated.frames.row(f) = frame.transpose();
  }
  return rotated;
}

}  // namespace llctrack::testing
