// WriteAsf: the inverse of ReadAsf's conversion (asf_amc.h).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

std::string Number(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

std::string Triple(const Eigen::Vector3d& v) {
  return Number(v.x()) + " " + Number(v.y()) + " " + Number(v.z());
}

// Angles (deg) ax ay az with rotation = Rz(az) * Ry(ay) * Rx(ax) (ASF "XYZ").
Eigen::Vector3d XyzAngles(const Eigen::Matrix3d& rotation) {
  const Eigen::Vector3d zyx = rotation.eulerAngles(2, 1, 0) * kDegPerRad;
  return {zyx[2], zyx[1], zyx[0]};
}

// Channel indices in the file's dof order: rotations reversed, translations
// in their slots (asf_amc.h).
std::vector<size_t> FileOrder(const std::vector<ChannelType>& channels) {
  std::vector<size_t> rotations, order;
  for (size_t i = 0; i < channels.size(); ++i)
    if (IsRotation(channels[i])) rotations.push_back(i);
  for (size_t i = 0; i < channels.size(); ++i) {
    if (!IsRotation(channels[i])) {
      order.push_back(i);
    } else {
      order.push_back(rotations.back());
      rotations.pop_back();
    }
  }
  return order;
}

std::string DofName(ChannelType type, bool upper) {
  static const char* kLower[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  static const char* kUpper[] = {"TX", "TY", "TZ", "RX", "RY", "RZ"};
  return (upper ? kUpper : kLower)[static_cast<int>(type)];
}

}  // namespace

void WriteAsf(const std::string& path, const Skeleton& skeleton) {
  skeleton.Validate(path);
  const std::string label = path + ": cannot write skeleton '" + skeleton.name + "' as ASF: ";
  const Joint& root = skeleton.joints[0];
  if (!root.offset_mm.isZero() || root.end_site_mm) throw Error(label + "the root has an offset");
  for (const Joint& joint : skeleton.joints) {
    for (const ChannelType type : joint.channels)
      if (&joint != &root && !IsRotation(type))
        throw Error(label + "joint '" + joint.name + "' has a translation channel");
  }
  std::string out = ":version 1.10\n:name " + skeleton.name +
                    "\n:units\n  mass 1.0\n  length 25.4\n  angle deg\n"
                    ":documentation\n  written by llctrack (1 length unit = 1 mm)\n:root\n"
                    "  order";
  for (size_t i : FileOrder(root.channels)) out += " " + DofName(root.channels[i], true);
  out += "\n  axis XYZ\n  position 0 0 0\n  orientation " + Triple(XyzAngles(root.axis_from_rest)) +
         "\n:bonedata\n";
  std::string hierarchy = ":hierarchy\n  begin\n";
  for (size_t j = 1; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    const std::vector<int> children = skeleton.Children(static_cast<int>(j));
    // The bone runs from the joint to where its children start (all at one
    // point, ASF has one bone vector) or to its end site.
    Eigen::Vector3d bone = Eigen::Vector3d::Zero();
    if (children.empty()) {
      if (joint.end_site_mm) bone = *joint.end_site_mm;
    } else {
      bone = skeleton.joints[children[0]].offset_mm;
      for (int child : children)
        if ((skeleton.joints[child].offset_mm - bone).norm() > 1e-9)
          throw Error(label + "the children of '" + joint.name + "' start at different points");
      if (joint.end_site_mm) throw Error(label + "'" + joint.name + "' has children and an end");
    }
    if (joint.parent == 0 && !joint.offset_mm.isZero())
      throw Error(label + "'" + joint.name + "' does not start at the root");
    const double length = bone.norm();
    const Eigen::Vector3d direction =
        length > 0 ? Eigen::Vector3d(bone / length) : Eigen::Vector3d::UnitY();
    out += "  begin\n    id " + std::to_string(j) + "\n    name " + joint.name +
           "\n    direction " + Triple(direction) + "\n    length " + Number(length) +
           "\n    axis " + Triple(XyzAngles(joint.axis_from_rest)) + " XYZ\n";
    if (!joint.channels.empty()) {
      out += "    dof";
      for (size_t i : FileOrder(joint.channels)) out += " " + DofName(joint.channels[i], false);
      out += "\n";
      if (!joint.limits.empty()) {
        out += "    limits";
        for (size_t i : FileOrder(joint.channels))
          out += " (" + Number(joint.limits[i].min) + " " + Number(joint.limits[i].max) + ")";
        out += "\n";
      }
    }
    out += "  end\n";
  }
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const std::vector<int> children = skeleton.Children(static_cast<int>(j));
    if (children.empty()) continue;
    hierarchy += "    " + skeleton.joints[j].name;
    for (int child : children) hierarchy += " " + skeleton.joints[child].name;
    hierarchy += "\n";
  }
  out += hierarchy + "  end\n";
  WriteFileAtomically(path, out);
}

}  // namespace llctrack
