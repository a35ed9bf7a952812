#include "llctrack/body/subject.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {

namespace {
constexpr const char* kFormat = "llctrack.subject";
constexpr int kVersion = 2;        // bone lengths keyed by bone (BoneLengthsMm)
constexpr int kLegacyVersion = 1;  // keyed by joint (JointOffsetLengthsMm)
constexpr double kMaxHeadLengthScale = 3.0;

// Default radii as fractions of the skeleton's rest height (RestStatureMm),
// from average adult proportions: for a CMU adult of 1.75 m the skeleton
// measures about 1.52 m (its head bone ends below the crown, its toes above
// the sole), and these give e.g. torso 140/150 mm, thigh 84/58 mm, upper arm
// 52/44 mm, head 80/88 mm. Order: BodyPart.
constexpr std::array<PartRadii, kNumBodyParts> kRadiusPerStature = {{
    {0.092, 0.099},  // torso: pelvis, neck base
    {0.053, 0.058},  // head: mid neck, crown
    {0.034, 0.029},  // left upper arm: shoulder, elbow
    {0.028, 0.021},  // left lower arm: elbow, wrist
    {0.034, 0.029},  // right upper arm
    {0.028, 0.021},  // right lower arm
    {0.055, 0.038},  // left upper leg: hip, knee
    {0.037, 0.025},  // left lower leg: knee, ankle
    {0.055, 0.038},  // right upper leg
    {0.037, 0.025},  // right lower leg
    {0.025, 0.020},  // left foot: ankle, toe tip
    {0.025, 0.020},  // right foot
}};

BodyPart PartFromName(const std::string& name, const std::string& source) {
  for (int i = 0; i < kNumBodyParts; ++i)
    if (name == BodyPartName(static_cast<BodyPart>(i))) return static_cast<BodyPart>(i);
  ThrowFileError(source, "unknown body part '" + name + "' in radii_mm");
}

double PositiveNumber(const nlohmann::json& value, const std::string& source,
                      const std::string& what) {
  if (!value.is_number()) ThrowFileError(source, what + " must be a number");
  const double number = value.get<double>();
  if (!std::isfinite(number) || number <= 0.0)
    ThrowFileError(source, what + " must be finite and > 0");
  return number;
}

// A radius of a human body part, mm.
double RadiusMm(const nlohmann::json& value, const std::string& source, const std::string& what) {
  const double radius = PositiveNumber(value, source, what);
  if (radius < kMinRadiusMm || radius > kMaxRadiusMm) {
    ThrowFileError(source, what + " = " + std::to_string(radius) + " mm is not a human radius (" +
                               std::to_string(static_cast<int>(kMinRadiusMm)) + " to " +
                               std::to_string(static_cast<int>(kMaxRadiusMm)) + " mm)");
  }
  return radius;
}

PartRadii RadiiFromJson(const nlohmann::json& value, const std::string& source,
                        const std::string& part) {
  const std::string what = "radii_mm." + part;
  if (!value.is_array() || value.size() != 2)
    ThrowFileError(source, what + " must be an array [start_mm, end_mm]");
  return {RadiusMm(value[0], source, what + "[0]"), RadiusMm(value[1], source, what + "[1]")};
}

std::vector<std::pair<std::string, double>> BoneLengthsFromJson(const nlohmann::json& value,
                                                                const std::string& source) {
  if (!value.is_object()) ThrowFileError(source, "skeleton.bone_lengths_mm must be an object");
  if (value.empty()) ThrowFileError(source, "skeleton.bone_lengths_mm is empty");
  std::vector<std::pair<std::string, double>> lengths;
  for (auto it = value.begin(); it != value.end(); ++it) {
    const std::string what = "skeleton.bone_lengths_mm." + it.key();
    if (!it->is_number()) ThrowFileError(source, what + " must be a number");
    const double length = it->get<double>();
    if (!std::isfinite(length) || length < 0.0)
      ThrowFileError(source, what + " must be finite and >= 0");
    if (length > kMaxBoneLengthMm)
      ThrowFileError(source, what + " = " + std::to_string(length) +
                                 " mm is longer than a human bone (at most " +
                                 std::to_string(static_cast<int>(kMaxBoneLengthMm)) + " mm)");
    lengths.emplace_back(it.key(), length);
  }
  return lengths;
}
}  // namespace

bool Subject::Matches(const Skeleton& skeleton, std::string* why, double tolerance_mm) const {
  const CheckFailure fail(why);
  if (skeleton.name != skeleton_name)
    return fail("skeleton is named '" + skeleton.name + "', the subject was made for '" +
                skeleton_name + "'");
  const auto actual = legacy_offset_keys ? JointOffsetLengthsMm(skeleton) : BoneLengthsMm(skeleton);
  const std::map<std::string, double> expected(bone_lengths_mm.begin(), bone_lengths_mm.end());
  if (actual.size() != expected.size())
    return fail("skeleton has " + std::to_string(actual.size()) + " bone lengths, the subject " +
                std::to_string(expected.size()));
  for (const auto& [name, length] : actual) {
    const auto it = expected.find(name);
    if (it == expected.end()) return fail("the subject has no bone length for '" + name + "'");
    if (std::abs(it->second - length) > tolerance_mm)
      return fail("bone '" + name + "' is " + std::to_string(length) + " mm, the subject's " +
                  std::to_string(it->second) + " mm");
  }
  return true;
}

std::vector<std::pair<std::string, double>> BoneLengthsMm(const Skeleton& skeleton) {
  std::vector<std::pair<std::string, double>> lengths;
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    std::vector<std::pair<std::string, Eigen::Vector3d>> ends;  // (key suffix, bone end)
    for (const int child : skeleton.Children(static_cast<int>(j)))
      ends.emplace_back(skeleton.joints[child].name, skeleton.joints[child].offset_mm);
    if (joint.end_site_mm) ends.emplace_back("end", *joint.end_site_mm);
    bool one_end = true;
    for (const auto& end : ends)
      one_end =
          one_end && (end.second - ends.front().second).norm() <= 1e-9 * (1.0 + end.second.norm());
    if (one_end) {
      lengths.emplace_back(joint.name, ends.empty() ? 0.0 : ends.front().second.norm());
    } else {
      for (const auto& [suffix, end] : ends)
        lengths.emplace_back(joint.name + "->" + suffix, end.norm());
    }
  }
  return lengths;
}

std::vector<std::pair<std::string, double>> JointOffsetLengthsMm(const Skeleton& skeleton) {
  std::vector<std::pair<std::string, double>> lengths;
  for (const Joint& joint : skeleton.joints) {
    lengths.emplace_back(joint.name, joint.offset_mm.norm());
    if (joint.end_site_mm) lengths.emplace_back(joint.name + ".end", joint.end_site_mm->norm());
  }
  return lengths;
}

Subject WithBoneLengthsOf(Subject subject, const Skeleton& skeleton) {
  subject.bone_lengths_mm = BoneLengthsMm(skeleton);
  subject.legacy_offset_keys = false;
  return subject;
}

double RestStatureMm(const Skeleton& skeleton) {
  const auto world_from_joint =
      ComputeJointTransforms(skeleton, Eigen::VectorXd::Zero(skeleton.NumChannels()));
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    std::vector<Eigen::Vector3d> points = {world_from_joint[j].translation()};
    if (skeleton.joints[j].end_site_mm)
      points.push_back(world_from_joint[j] * *skeleton.joints[j].end_site_mm);
    for (const Eigen::Vector3d& p : points) {
      low = std::min(low, p.y());
      high = std::max(high, p.y());
    }
  }
  return high - low;
}

Subject DefaultSubject(const Skeleton& skeleton) {
  Subject subject;
  subject.skeleton_name = skeleton.name;
  subject.bone_lengths_mm = BoneLengthsMm(skeleton);
  const double stature = RestStatureMm(skeleton);
  if (!(stature > 0.0))
    ThrowFileError(skeleton.name.empty() ? "skeleton" : "skeleton '" + skeleton.name + "'",
                   "has zero height at rest: no default body radii");
  for (int i = 0; i < kNumBodyParts; ++i)
    subject.radii[i] = {kRadiusPerStature[i].start_mm * stature,
                        kRadiusPerStature[i].end_mm * stature};
  return subject;
}

nlohmann::json SubjectToJson(const Subject& subject) {
  nlohmann::json lengths = nlohmann::json::object();
  for (const auto& [name, length] : subject.bone_lengths_mm) lengths[name] = length;
  nlohmann::json radii = nlohmann::json::object();
  for (int i = 0; i < kNumBodyParts; ++i)
    radii[BodyPartName(static_cast<BodyPart>(i))] = {subject.radii[i].start_mm,
                                                     subject.radii[i].end_mm};
  return {{"format", kFormat},
          {"version", subject.legacy_offset_keys ? kLegacyVersion : kVersion},
          {"skeleton", {{"name", subject.skeleton_name}, {"bone_lengths_mm", lengths}}},
          {"include_feet", subject.include_feet},
          {"head_length_scale", subject.head_length_scale},
          {"radii_mm", radii}};
}

Subject SubjectFromJson(const nlohmann::json& json, const std::string& source) {
  const nlohmann::json& format = RequireKey(json, "format", source);
  if (format != kFormat) ThrowFileError(source, std::string("format must be '") + kFormat + "'");
  const double version = RequireNumber(json, "version", source);
  if (version != kVersion && version != kLegacyVersion)
    ThrowFileError(source, "unsupported version (expected " + std::to_string(kVersion) + " or " +
                               std::to_string(kLegacyVersion) + ")");
  Subject subject;
  subject.legacy_offset_keys = version == kLegacyVersion;
  const nlohmann::json& skeleton = RequireKey(json, "skeleton", source);
  const nlohmann::json& name = RequireKey(skeleton, "name", source);
  if (!name.is_string()) ThrowFileError(source, "skeleton.name must be a string");
  subject.skeleton_name = name.get<std::string>();
  subject.bone_lengths_mm =
      BoneLengthsFromJson(RequireKey(skeleton, "bone_lengths_mm", source), source);
  const nlohmann::json& feet = RequireKey(json, "include_feet", source);
  if (!feet.is_boolean()) ThrowFileError(source, "include_feet must be true or false");
  subject.include_feet = feet.get<bool>();
  // Optional: files written before it existed mean the bone's own length.
  if (json.contains("head_length_scale")) {
    subject.head_length_scale =
        PositiveNumber(json["head_length_scale"], source, "head_length_scale");
    if (subject.head_length_scale > kMaxHeadLengthScale)
      ThrowFileError(source, "head_length_scale must be at most " +
                                 std::to_string(static_cast<int>(kMaxHeadLengthScale)));
  }

  const nlohmann::json& radii = RequireKey(json, "radii_mm", source);
  if (!radii.is_object()) ThrowFileError(source, "radii_mm must be an object");
  std::array<bool, kNumBodyParts> seen{};
  for (auto it = radii.begin(); it != radii.end(); ++it) {
    const int part = static_cast<int>(PartFromName(it.key(), source));
    subject.radii[part] = RadiiFromJson(*it, source, it.key());
    seen[part] = true;
  }
  for (int i = 0; i < kNumBodyParts; ++i)
    if (!seen[i])
      ThrowFileError(
          source, std::string("radii_mm.") + BodyPartName(static_cast<BodyPart>(i)) + " missing");
  return subject;
}

Subject ReadSubjectJson(const std::string& path) {
  return SubjectFromJson(ReadJsonFile(path), path);
}

void WriteSubjectJson(const std::string& path, const Subject& subject) {
  WriteJsonFile(path, SubjectToJson(subject));
}

}  // namespace llctrack
