#include "llctrack/body/init_pose.h"

#include <cmath>
#include <vector>

#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {

namespace {
constexpr const char* kFormat = "llctrack.init";
constexpr int kVersion = 1;

double FiniteNumber(const nlohmann::json& value, const std::string& source,
                    const std::string& what) {
  if (!value.is_number()) ThrowFileError(source, what + " must be a number");
  const double number = value.get<double>();
  if (!std::isfinite(number)) ThrowFileError(source, what + " is not finite");
  return number;
}
}  // namespace

PoseState InitPoseFromJson(const nlohmann::json& json, const PoseParameterization& pose,
                           const std::string& source) {
  if (RequireKey(json, "format", source) != kFormat)
    ThrowFileError(source, std::string("format must be '") + kFormat + "'");
  if (RequireNumber(json, "version", source) != kVersion)
    ThrowFileError(source, "unsupported version (expected " + std::to_string(kVersion) + ")");
  PoseState state;
  const nlohmann::json& pelvis = RequireKey(json, "pelvis_mm", source);
  if (!pelvis.is_array() || pelvis.size() != 3)
    ThrowFileError(source, "pelvis_mm must be an array of 3 numbers");
  for (int i = 0; i < 3; ++i) state.pelvis_mm[i] = FiniteNumber(pelvis[i], source, "pelvis_mm");
  if (!(state.pelvis_mm.cwiseAbs().maxCoeff() <= kMaxInitPelvisMm)) {
    ThrowFileError(source, "pelvis_mm is more than " +
                               std::to_string(static_cast<int>(kMaxInitPelvisMm)) +
                               " mm from the world origin");
  }
  state.heading_rad = RequireNumber(json, "heading_rad", source);
  if (!(std::abs(state.heading_rad) <= kMaxInitAngleRad)) {
    ThrowFileError(source, "heading_rad must be in [-" +
                               std::to_string(static_cast<int>(kMaxInitAngleRad)) + ", " +
                               std::to_string(static_cast<int>(kMaxInitAngleRad)) + "] radians");
  }

  const nlohmann::json& y = RequireKey(json, "y_rad", source);
  if (!y.is_object()) ThrowFileError(source, "y_rad must be an object {component: radians}");
  state.y.resize(pose.Dims());
  std::vector<bool> seen(pose.Dims(), false);
  for (auto it = y.begin(); it != y.end(); ++it) {
    const int k = pose.ComponentIndex(it.key());
    if (k < 0)
      ThrowFileError(source,
                     "y_rad has component '" + it.key() + "', which the pose vector does not have");
    state.y[k] = FiniteNumber(*it, source, "y_rad." + it.key());
    if (!(std::abs(state.y[k]) <= kMaxInitAngleRad))
      ThrowFileError(source, "y_rad." + it.key() + " must be in [-" +
                                 std::to_string(static_cast<int>(kMaxInitAngleRad)) + ", " +
                                 std::to_string(static_cast<int>(kMaxInitAngleRad)) + "] radians");
    seen[k] = true;
  }
  for (int k = 0; k < pose.Dims(); ++k)
    if (!seen[k])
      ThrowFileError(source, "y_rad lacks component '" + pose.components()[k].name + "' (has " +
                                 std::to_string(y.size()) + " of " + std::to_string(pose.Dims()) +
                                 ")");
  return state;
}

PoseState ReadInitJson(const std::string& path, const PoseParameterization& pose) {
  return InitPoseFromJson(ReadJsonFile(path), pose, path);
}

nlohmann::json InitPoseToJson(const PoseState& state, const PoseParameterization& pose) {
  LLCTRACK_CHECK(state.y.size() == pose.Dims())
      << "pose vector has " << state.y.size() << " values, parameterisation " << pose.Dims();
  nlohmann::json y = nlohmann::json::object();
  for (int k = 0; k < pose.Dims(); ++k) y[pose.components()[k].name] = state.y[k];
  return {{"format", kFormat},
          {"version", kVersion},
          {"pelvis_mm", {state.pelvis_mm.x(), state.pelvis_mm.y(), state.pelvis_mm.z()}},
          {"heading_rad", state.heading_rad},
          {"y_rad", y}};
}

void WriteInitJson(const std::string& path, const PoseState& state,
                   const PoseParameterization& pose) {
  WriteJsonFile(path, InitPoseToJson(state, pose));
}

}  // namespace llctrack
