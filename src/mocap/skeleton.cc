#include "llctrack/mocap/skeleton.h"

#include <cmath>
#include <set>

#include "llctrack/util/error.h"

namespace llctrack {

namespace {
constexpr double kDegToRad = M_PI / 180.0;

Eigen::Matrix3d AxisRotation(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kDegToRad, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
}  // namespace

bool IsRotation(ChannelType type) {
  return type == ChannelType::kXRotation || type == ChannelType::kYRotation ||
         type == ChannelType::kZRotation;
}

const char* BvhChannelName(ChannelType type) {
  switch (type) {
    case ChannelType::kXPosition:
      return "Xposition";
    case ChannelType::kYPosition:
      return "Yposition";
    case ChannelType::kZPosition:
      return "Zposition";
    case ChannelType::kXRotation:
      return "Xrotation";
    case ChannelType::kYRotation:
      return "Yrotation";
    case ChannelType::kZRotation:
      return "Zrotation";
  }
  return "?";
}

int ChannelAxis(ChannelType type) {
  switch (type) {
    case ChannelType::kXPosition:
    case ChannelType::kXRotation:
      return 0;
    case ChannelType::kYPosition:
    case ChannelType::kYRotation:
      return 1;
    case ChannelType::kZPosition:
    case ChannelType::kZRotation:
      return 2;
  }
  return 0;
}

int Skeleton::JointIndex(const std::string& joint_name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

int Skeleton::NumChannels() const {
  int n = 0;
  for (const Joint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

int Skeleton::ChannelOffset(int joint) const {
  int n = 0;
  for (int i = 0; i < joint; ++i) n += static_cast<int>(joints[i].channels.size());
  return n;
}

std::vector<int> Skeleton::Children(int joint) const {
  std::vector<int> children;
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].parent == joint) children.push_back(static_cast<int>(i));
  return children;
}

void Skeleton::Validate(const std::string& source) const {
  if (joints.empty()) ThrowFileError(source, "skeleton has no joints");
  if (joints[0].parent != -1) ThrowFileError(source, "first joint is not the root");
  std::set<std::string> names;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (i > 0 && (joints[i].parent < 0 || joints[i].parent >= static_cast<int>(i)))
      ThrowFileError(source, "joint '" + joints[i].name + "' has no valid parent");
    if (!names.insert(joints[i].name).second)
      ThrowFileError(source, "joint name '" + joints[i].name + "' appears twice");
    if (!joints[i].offset_mm.allFinite())
      ThrowFileError(source, "joint '" + joints[i].name + "' has a non-finite offset");
    if (!joints[i].limits.empty() && joints[i].limits.size() != joints[i].channels.size())
      ThrowFileError(source, "joint '" + joints[i].name + "' has " +
                                 std::to_string(joints[i].limits.size()) + " limits for " +
                                 std::to_string(joints[i].channels.size()) + " channels");
    // The subject's bound on a bone (body/subject.h kMaxBoneLengthMm): a
    // skeleton synth films must give a subject.json that track reads.
    constexpr double kMaxOffsetMm = 2000.0;
    const double end_mm = joints[i].end_site_mm ? joints[i].end_site_mm->norm() : 0.0;
    if (!(joints[i].offset_mm.norm() <= kMaxOffsetMm && end_mm <= kMaxOffsetMm))
      ThrowFileError(source, "joint '" + joints[i].name + "' is more than " +
                                 std::to_string(static_cast<int>(kMaxOffsetMm)) +
                                 " mm from its parent: not a human skeleton (or not in mm)");
  }
}

Eigen::Matrix3d JointLocalRotation(const Joint& joint, const double* values) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (IsRotation(joint.channels[c]))
      r = r * AxisRotation(ChannelAxis(joint.channels[c]), values[c]);
  return joint.axis_from_rest * r * joint.axis_from_rest.transpose();
}

void SetJointLocalRotation(const Joint& joint, const Eigen::Matrix3d& local, double* values) {
  std::vector<int> rot;  // indices of rotation channels, in listed order
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (IsRotation(joint.channels[c])) rot.push_back(static_cast<int>(c));
  if (rot.empty()) return;
  const Eigen::Matrix3d m = joint.axis_from_rest.transpose() * local * joint.axis_from_rest;
  if (rot.size() == 3) {
    const int a0 = ChannelAxis(joint.channels[rot[0]]);
    const int a1 = ChannelAxis(joint.channels[rot[1]]);
    const int a2 = ChannelAxis(joint.channels[rot[2]]);
    const Eigen::Vector3d e = m.eulerAngles(a0, a1, a2);
    // Eigen returns the first angle in [0, pi]; pick the equivalent triple
    // nearest the zero pose, which is what mocap data uses.
    Eigen::Vector3d alt(e[0] - M_PI, M_PI - e[1], e[2] - M_PI);
    if (a0 == a2) alt = Eigen::Vector3d(e[0] - M_PI, -e[1], e[2] - M_PI);
    auto wrap = [](Eigen::Vector3d v) {
      for (int i = 0; i < 3; ++i) v[i] = std::remainder(v[i], 2.0 * M_PI);
      return v;
    };
    const Eigen::Vector3d a = wrap(e), b = wrap(alt);
    const Eigen::Vector3d best = a.squaredNorm() <= b.squaredNorm() ? a : b;
    for (int i = 0; i < 3; ++i) values[rot[i]] = best[i] / kDegToRad;
    return;
  }
  // Fewer than three degrees of freedom: solve them one after the other,
  // each as the rotation about its axis that best explains what remains
  // (exact when `local` was produced from such a joint).
  Eigen::Matrix3d remaining = m;
  for (int c : rot) {
    const int axis = ChannelAxis(joint.channels[c]);
    const int i = (axis + 1) % 3, k = (axis + 2) % 3;
    const double angle =
        std::atan2(remaining(k, i) - remaining(i, k), remaining(i, i) + remaining(k, k));
    values[c] = angle / kDegToRad;
    remaining = AxisRotation(axis, -values[c]) * remaining;
  }
}

namespace {
// Adds the multiple of 360 deg that brings `angle` nearest `reference`.
double NearestEquivalentAngle(double angle, double reference) {
  return angle + 360.0 * std::round((reference - angle) / 360.0);
}
}  // namespace

void SetJointLocalRotationNear(const Joint& joint, const Eigen::Matrix3d& local,
                               const double* reference, double* values) {
  std::vector<int> rot;
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (IsRotation(joint.channels[c])) rot.push_back(static_cast<int>(c));
  if (rot.empty()) return;
  SetJointLocalRotation(joint, local, values);
  std::vector<double> first(rot.size());
  for (size_t i = 0; i < rot.size(); ++i)
    first[i] = NearestEquivalentAngle(values[rot[i]], reference[rot[i]]);
  std::vector<double> best = first;
  if (rot.size() == 3) {
    // The second solution of the same rotation: (a + 180, 180 - b, c + 180)
    // for Tait-Bryan orders, (a + 180, -b, c + 180) for proper Euler orders.
    const bool proper = ChannelAxis(joint.channels[rot[0]]) == ChannelAxis(joint.channels[rot[2]]);
    const double second_middle = proper ? -values[rot[1]] : 180.0 - values[rot[1]];
    const std::vector<double> second = {
        NearestEquivalentAngle(values[rot[0]] + 180.0, reference[rot[0]]),
        NearestEquivalentAngle(second_middle, reference[rot[1]]),
        NearestEquivalentAngle(values[rot[2]] + 180.0, reference[rot[2]])};
    auto distance = [&](const std::vector<double>& v) {
      double d = 0;
      for (size_t i = 0; i < 3; ++i) d += (v[i] - reference[rot[i]]) * (v[i] - reference[rot[i]]);
      return d;
    };
    if (distance(second) < distance(first)) best = second;
  }
  for (size_t i = 0; i < rot.size(); ++i) values[rot[i]] = best[i];
}

std::vector<Eigen::Isometry3d> ComputeJointTransforms(const Skeleton& skeleton,
                                                      const Eigen::VectorXd& frame) {
  LLCTRACK_CHECK(frame.size() == skeleton.NumChannels())
      << "frame has " << frame.size() << " channels, skeleton " << skeleton.NumChannels();
  std::vector<Eigen::Isometry3d> world_from_joint(skeleton.joints.size());
  int offset = 0;
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    const double* values = frame.data() + offset;
    Eigen::Vector3d translation = joint.offset_mm;
    for (size_t c = 0; c < joint.channels.size(); ++c)
      if (!IsRotation(joint.channels[c])) translation[ChannelAxis(joint.channels[c])] += values[c];
    Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();
    parent_from_joint.translation() = translation;
    parent_from_joint.linear() = JointLocalRotation(joint, values);
    world_from_joint[j] =
        joint.parent < 0 ? parent_from_joint : world_from_joint[joint.parent] * parent_from_joint;
    offset += static_cast<int>(joint.channels.size());
  }
  return world_from_joint;
}

std::vector<Eigen::Vector3d> ComputeJointPositions(const Skeleton& skeleton,
                                                   const Eigen::VectorXd& frame) {
  const auto transforms = ComputeJointTransforms(skeleton, frame);
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(transforms.size());
  for (const auto& t : transforms) positions.push_back(t.translation());
  return positions;
}

}  // namespace llctrack
