#include "llctrack/body/pose_vector.h"

#include <cmath>
#include <set>

#include "llctrack/body/joint_names.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/eigen_vector.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {
constexpr double kRadPerDeg = M_PI / 180.0;
constexpr double kDegPerRad = 180.0 / M_PI;
// Layout comparisons: ASF axes of different CMU subjects differ by ~1e-13.
constexpr double kAxisTolerance = 1e-6;
constexpr double kOffsetToleranceMm = 1e-6;

std::string SkeletonLabel(const Skeleton& skeleton) {
  return skeleton.name.empty() ? std::string("skeleton") : "skeleton '" + skeleton.name + "'";
}

// Index within the joint of its channel of `type`; -1 when absent.
int FindChannel(const Joint& joint, ChannelType type) {
  for (size_t c = 0; c < joint.channels.size(); ++c)
    if (joint.channels[c] == type) return static_cast<int>(c);
  return -1;
}

int CountRotations(const Joint& joint) {
  int n = 0;
  for (ChannelType type : joint.channels) n += IsRotation(type) ? 1 : 0;
  return n;
}

// The part of a skeleton the parameterisation depends on: names, tree,
// channels, rotation axes and the root offset. Bone offsets are subject
// specific and irrelevant to y, so they are dropped (a model learned on one
// subject applies to another with the same layout).
Skeleton LayoutOf(const Skeleton& skeleton) {
  Skeleton layout = skeleton;
  for (size_t j = 1; j < layout.joints.size(); ++j) {
    layout.joints[j].offset_mm.setZero();
    layout.joints[j].end_site_mm.reset();
  }
  if (!layout.joints.empty()) layout.joints[0].end_site_mm.reset();
  return layout;
}

void CheckRoot(const Skeleton& skeleton) {
  if (skeleton.joints.empty()) ThrowFileError(SkeletonLabel(skeleton), "has no joints");
  const Joint& root = skeleton.joints[0];
  const bool has_positions = FindChannel(root, ChannelType::kXPosition) >= 0 &&
                             FindChannel(root, ChannelType::kYPosition) >= 0 &&
                             FindChannel(root, ChannelType::kZPosition) >= 0;
  if (!has_positions || CountRotations(root) != 3)
    ThrowFileError(SkeletonLabel(skeleton), "root joint '" + root.name +
                                                "' needs X/Y/Z position and three rotation "
                                                "channels for a pose vector");
}

double CircularMeanDegrees(double sum_sin, double sum_cos) {
  return std::atan2(sum_sin, sum_cos) * kDegPerRad;
}

nlohmann::json MatrixToJson(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

// --- strict JSON readers for FromJson -------------------------------------

const nlohmann::json& Key(const nlohmann::json& object, const std::string& key,
                          const std::string& source, const std::string& where) {
  if (!object.is_object()) ThrowFileError(source, where + " must be a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) ThrowFileError(source, where + ": key '" + key + "' missing");
  return *it;
}

double Number(const nlohmann::json& value, const std::string& source, const std::string& what) {
  if (!value.is_number()) ThrowFileError(source, what + " must be a number");
  const double number = value.get<double>();
  if (!std::isfinite(number)) ThrowFileError(source, what + " is not finite");
  return number;
}

std::string String(const nlohmann::json& value, const std::string& source,
                   const std::string& what) {
  if (!value.is_string()) ThrowFileError(source, what + " must be a string");
  return value.get<std::string>();
}

const nlohmann::json& Array(const nlohmann::json& value, const std::string& source,
                            const std::string& what, int expected_size = -1) {
  if (!value.is_array()) ThrowFileError(source, what + " must be an array");
  if (expected_size >= 0 && static_cast<int>(value.size()) != expected_size)
    ThrowFileError(source, what + " must have " + std::to_string(expected_size) + " entries, has " +
                               std::to_string(value.size()));
  return value;
}

std::vector<std::string> StringArray(const nlohmann::json& value, const std::string& source,
                                     const std::string& what) {
  std::vector<std::string> strings;
  for (const auto& item : Array(value, source, what)) strings.push_back(String(item, source, what));
  return strings;
}

ChannelType ChannelFromBvhName(const std::string& name, const std::string& source) {
  for (ChannelType type :
       {ChannelType::kXPosition, ChannelType::kYPosition, ChannelType::kZPosition,
        ChannelType::kXRotation, ChannelType::kYRotation, ChannelType::kZRotation})
    if (name == BvhChannelName(type)) return type;
  ThrowFileError(source, "unknown channel '" + name + "'");
}

Eigen::Matrix3d MatrixFromJson(const nlohmann::json& value, const std::string& source,
                               const std::string& what) {
  Eigen::Matrix3d m;
  const nlohmann::json& rows = Array(value, source, what, 3);
  for (int r = 0; r < 3; ++r) {
    const nlohmann::json& row = Array(rows[r], source, what + " row", 3);
    for (int c = 0; c < 3; ++c) m(r, c) = Number(row[c], source, what + " entry");
  }
  return m;
}

Joint JointFromJson(const nlohmann::json& value, const std::string& source) {
  Joint joint;
  joint.name = String(Key(value, "name", source, "joint"), source, "joint name");
  const std::string where = "joint '" + joint.name + "'";
  const double parent = Number(Key(value, "parent", source, where), source, where + " parent");
  if (parent != std::floor(parent)) ThrowFileError(source, where + " parent must be an integer");
  joint.parent = static_cast<int>(parent);
  for (const std::string& channel :
       StringArray(Key(value, "channels", source, where), source, where + " channels"))
    joint.channels.push_back(ChannelFromBvhName(channel, source));
  joint.axis_from_rest = MatrixFromJson(Key(value, "axis_from_rest", source, where), source,
                                        where + " axis_from_rest");
  return joint;
}
}  // namespace

void DecomposeRootRotation(const Eigen::Matrix3d& r, double* heading_rad, double* pitch_rad,
                           double* roll_rad) {
  // Ry(h) Rx(p) Rz(r): row 1 is [cp sr, cp cr, -sp], column 2 is [sh cp, -sp, ch cp]^T.
  *pitch_rad = std::atan2(-r(1, 2), std::hypot(r(1, 0), r(1, 1)));
  *roll_rad = std::atan2(r(1, 0), r(1, 1));
  *heading_rad = std::atan2(r(0, 2), r(2, 2));
}

Eigen::Matrix3d ComposeRootRotation(double heading_rad, double pitch_rad, double roll_rad) {
  return (Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

std::vector<std::string> DefaultPoseJoints() {
  return {"lowerback", "upperback", "lhumerus", "lradius", "rhumerus", "rradius",
          "lfemur",    "ltibia",    "lfoot",    "rfemur",  "rtibia",   "rfoot"};
}

bool PoseParameterizationOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  std::set<std::string> seen;
  for (const std::string& name : joints) {
    const CanonicalJoint* canonical = FindCanonicalJoint(name);
    std::string problem;
    if (canonical == nullptr)
      problem = "'" + name + "' is not a canonical joint name";
    else if (name == "root")
      problem = "'root' must not be listed: its pitch and roll are always in y";
    else if (canonical->asf_dofs.empty())
      problem = "joint '" + name + "' has no degrees of freedom";
    else if (!seen.insert(name).second)
      problem = "joint '" + name + "' is listed twice";
    if (!problem.empty()) return fail(problem);
  }
  return true;
}

PoseParameterization PoseParameterization::ForSkeleton(const Skeleton& skeleton,
                                                       const PoseParameterizationOptions& options) {
  return Build(LayoutOf(skeleton), options);
}

PoseParameterization PoseParameterization::Build(const Skeleton& layout,
                                                 const PoseParameterizationOptions& options) {
  std::string error;
  if (!options.Check(&error)) ThrowFileError("pose parameterisation options", error);
  CheckRoot(layout);
  PoseParameterization p;
  p.options_ = options;
  p.layout_ = layout;
  p.num_channels_ = layout.NumChannels();
  p.determined_.assign(p.num_channels_, false);
  for (size_t c = 0; c < layout.joints[0].channels.size(); ++c) p.determined_[c] = true;
  const std::string root = layout.joints[0].name;
  p.components_.push_back({"root.pitch", root, 0, ChannelType::kXRotation, -1});
  p.components_.push_back({"root.roll", root, 0, ChannelType::kZRotation, -1});
  for (const std::string& name : options.joints) {
    const int j = FindJoint(layout, name);
    if (j < 0) ThrowFileError(SkeletonLabel(layout), "has no joint '" + name + "' (or alias)");
    const Joint& joint = layout.joints[j];
    for (ChannelType dof : FindCanonicalJoint(name)->asf_dofs) {
      const int c = FindChannel(joint, dof);
      if (c < 0)
        ThrowFileError(SkeletonLabel(layout),
                       "joint '" + joint.name + "' has no " + BvhChannelName(dof) + " channel");
      const int channel_index = layout.ChannelOffset(j) + c;
      p.components_.push_back(
          {name + "." + ShortChannelName(dof), joint.name, j, dof, channel_index});
      p.determined_[channel_index] = true;
    }
  }
  p.fixed_channels_ = Eigen::VectorXd::Zero(p.num_channels_);
  return p;
}

std::vector<std::string> PoseParameterization::ComponentNames() const {
  std::vector<std::string> names;
  for (const PoseComponent& component : components_) names.push_back(component.name);
  return names;
}

int PoseParameterization::ComponentIndex(const std::string& name) const {
  for (size_t i = 0; i < components_.size(); ++i)
    if (components_[i].name == name) return static_cast<int>(i);
  return -1;
}

PoseState PoseParameterization::FromChannels(const Eigen::VectorXd& frame) const {
  LLCTRACK_CHECK(frame.size() == num_channels_)
      << "frame has " << frame.size() << " channels, parameterisation " << num_channels_;
  const Joint& root = layout_.joints[0];
  PoseState state;
  state.pelvis_mm = root.offset_mm;
  for (size_t c = 0; c < root.channels.size(); ++c)
    if (!IsRotation(root.channels[c])) state.pelvis_mm[ChannelAxis(root.channels[c])] += frame[c];
  double pitch = 0.0, roll = 0.0;
  DecomposeRootRotation(JointLocalRotation(root, frame.data()), &state.heading_rad, &pitch, &roll);
  state.y.resize(Dims());
  state.y[0] = pitch;
  state.y[1] = roll;
  for (int k = 2; k < Dims(); ++k) state.y[k] = frame[components_[k].channel_index] * kRadPerDeg;
  return state;
}

Eigen::VectorXd PoseParameterization::ToChannels(const PoseState& state) const {
  Eigen::VectorXd frame;
  ToChannels(state, &frame);
  return frame;
}

void PoseParameterization::ToChannels(const PoseState& state, Eigen::VectorXd* frame) const {
  LLCTRACK_CHECK(state.y.size() == Dims())
      << "pose vector has " << state.y.size() << " values, parameterisation " << Dims();
  *frame = fixed_channels_;
  const Joint& root = layout_.joints[0];
  for (size_t c = 0; c < root.channels.size(); ++c)
    if (!IsRotation(root.channels[c])) {
      const int axis = ChannelAxis(root.channels[c]);
      (*frame)[c] = state.pelvis_mm[axis] - root.offset_mm[axis];
    }
  SetJointLocalRotation(root, ComposeRootRotation(state.heading_rad, state.y[0], state.y[1]),
                        frame->data());
  for (int k = 2; k < Dims(); ++k) (*frame)[components_[k].channel_index] = state.y[k] * kDegPerRad;
}

std::vector<PoseState> PoseParameterization::PoseStates(const Motion& motion) const {
  std::string why;
  if (!Matches(motion.skeleton, &why))
    ThrowFileError(SkeletonLabel(motion.skeleton),
                   "does not fit the pose parameterisation: " + why);
  std::vector<PoseState> states;
  states.reserve(motion.NumFrames());
  for (int f = 0; f < motion.NumFrames(); ++f) {
    PoseState state = FromChannels(motion.frames.row(f).transpose());
    if (f > 0) {
      const PoseState& previous = states.back();
      state.heading_rad = UnwrapNear(state.heading_rad, previous.heading_rad);
      for (int k = 0; k < Dims(); ++k) state.y[k] = UnwrapNear(state.y[k], previous.y[k]);
    }
    states.push_back(std::move(state));
  }
  return states;
}

Eigen::MatrixXd PoseParameterization::PoseMatrix(const Motion& motion) const {
  const std::vector<PoseState> states = PoseStates(motion);
  Eigen::MatrixXd y(static_cast<int>(states.size()), Dims());
  for (size_t n = 0; n < states.size(); ++n) y.row(static_cast<int>(n)) = states[n].y.transpose();
  return y;
}

void PoseParameterization::SetFixedChannels(const Eigen::VectorXd& frame) {
  LLCTRACK_CHECK(frame.size() == num_channels_)
      << "frame has " << frame.size() << " channels, parameterisation " << num_channels_;
  LLCTRACK_CHECK(frame.allFinite()) << "fixed channel values must be finite";
  fixed_channels_ = frame;
}

void PoseParameterization::SetFixedValuesFromMotion(const Motion& motion) {
  SetFixedValuesFromMotions(std::vector<const Motion*>{&motion});
}

void PoseParameterization::SetFixedValuesFromMotions(const std::vector<Motion>& motions) {
  std::vector<const Motion*> pointers;
  for (const Motion& motion : motions) pointers.push_back(&motion);
  SetFixedValuesFromMotions(pointers);
}

void PoseParameterization::SetFixedValuesFromMotions(const std::vector<const Motion*>& motions) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(num_channels_);  // translations
  Eigen::VectorXd sum_sin = sum, sum_cos = sum;                // rotations
  long count = 0;
  for (const Motion* motion : motions) {
    std::string why;
    if (!Matches(motion->skeleton, &why))
      ThrowFileError(SkeletonLabel(motion->skeleton),
                     "does not fit the pose parameterisation: " + why);
    sum += motion->frames.colwise().sum().transpose();
    sum_sin += (motion->frames * kRadPerDeg).array().sin().matrix().colwise().sum().transpose();
    sum_cos += (motion->frames * kRadPerDeg).array().cos().matrix().colwise().sum().transpose();
    count += motion->NumFrames();
  }
  if (count == 0) ThrowFileError("fixed pose values", "no motion frames to average");
  int c = 0;
  for (const Joint& joint : layout_.joints)
    for (ChannelType type : joint.channels) {
      if (!determined_[c])
        fixed_channels_[c] = IsRotation(type) ? CircularMeanDegrees(sum_sin[c], sum_cos[c])
                                              : sum[c] / static_cast<double>(count);
      ++c;
    }
}

bool PoseParameterization::IsDetermined(int channel_index) const {
  LLCTRACK_CHECK(channel_index >= 0 && channel_index < num_channels_) << channel_index;
  return determined_[channel_index];
}

nlohmann::json PoseParameterization::ToJson() const {
  nlohmann::json joints = nlohmann::json::array();
  for (const Joint& joint : layout_.joints) {
    nlohmann::json channels = nlohmann::json::array();
    for (ChannelType type : joint.channels) channels.push_back(BvhChannelName(type));
    joints.push_back({{"name", joint.name},
                      {"parent", joint.parent},
                      {"channels", channels},
                      {"axis_from_rest", MatrixToJson(joint.axis_from_rest)}});
  }
  const Eigen::Vector3d& root_offset = layout_.joints[0].offset_mm;
  return {{"skeleton", layout_.name},
          {"joints", joints},
          {"root_offset_mm", {root_offset.x(), root_offset.y(), root_offset.z()}},
          {"retained_joints", options_.joints},
          {"components", ComponentNames()},
          {"fixed_channels", ToStdVector(fixed_channels_)}};
}

PoseParameterization PoseParameterization::FromJson(const nlohmann::json& json,
                                                    const std::string& source) {
  const std::string where = "pose parameterisation";
  Skeleton layout;
  layout.name = String(Key(json, "skeleton", source, where), source, "skeleton name");
  for (const auto& joint : Array(Key(json, "joints", source, where), source, "joints"))
    layout.joints.push_back(JointFromJson(joint, source));
  layout.Validate(source);
  const nlohmann::json& offset =
      Array(Key(json, "root_offset_mm", source, where), source, "root_offset_mm", 3);
  for (int i = 0; i < 3; ++i)
    layout.joints[0].offset_mm[i] = Number(offset[i], source, "root_offset_mm entry");

  PoseParameterizationOptions options;
  options.joints =
      StringArray(Key(json, "retained_joints", source, where), source, "retained_joints");
  PoseParameterization p;
  try {
    p = Build(layout, options);
  } catch (const Error& e) {
    ThrowFileError(source, e.what());
  }
  const std::vector<std::string> names =
      StringArray(Key(json, "components", source, where), source, "components");
  if (names != p.ComponentNames())
    ThrowFileError(source, "components do not follow from the retained joints and layout");
  const nlohmann::json& fixed =
      Array(Key(json, "fixed_channels", source, where), source, "fixed_channels", p.num_channels_);
  for (int c = 0; c < p.num_channels_; ++c)
    p.fixed_channels_[c] = Number(fixed[c], source, "fixed_channels entry");
  return p;
}

bool PoseParameterization::Matches(const Skeleton& skeleton, std::string* why) const {
  const CheckFailure fail(why);
  if (layout_.joints.empty()) return fail("the pose parameterisation is empty");
  if (skeleton.joints.size() != layout_.joints.size())
    return fail("skeleton has " + std::to_string(skeleton.joints.size()) + " joints, expected " +
                std::to_string(layout_.joints.size()));
  for (size_t j = 0; j < layout_.joints.size(); ++j) {
    const Joint& expected = layout_.joints[j];
    const Joint& actual = skeleton.joints[j];
    const std::string label = "joint " + std::to_string(j) + " ('" + actual.name + "')";
    if (actual.name != expected.name) return fail(label + " should be '" + expected.name + "'");
    if (actual.parent != expected.parent) return fail(label + " has another parent");
    if (actual.channels != expected.channels) return fail(label + " has other channels");
    if ((actual.axis_from_rest - expected.axis_from_rest).cwiseAbs().maxCoeff() > kAxisTolerance)
      return fail(label + " has another rotation axis");
  }
  if ((skeleton.joints[0].offset_mm - layout_.joints[0].offset_mm).norm() > kOffsetToleranceMm)
    return fail("the root has another rest offset");
  return true;
}

}  // namespace llctrack
