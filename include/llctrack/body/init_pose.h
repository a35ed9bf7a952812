// init.json: the tracker's starting pose (frame 0) as a PoseState, with y's
// components named so the file stays readable and checkable
// (docs/formats/init.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "llctrack/body/pose_vector.h"

namespace llctrack {

// Magnitudes an init file must keep: each pelvis coordinate within
// kMaxInitPelvisMm of the world origin, the heading and every y_rad value
// within kMaxInitAngleRad.
inline constexpr double kMaxInitPelvisMm = 1e5;
inline constexpr double kMaxInitAngleRad = 100.0;

// y_rad must name exactly the components of `pose` (any order); pelvis_mm has
// 3 numbers; every number finite and within the bounds above. Anything else
// throws llctrack::Error "source: problem" (missing key, wrong type, wrong
// size, unknown or missing component, NaN / infinity, out of range, wrong
// format or version).
PoseState InitPoseFromJson(const nlohmann::json& json, const PoseParameterization& pose,
                           const std::string& source);
PoseState ReadInitJson(const std::string& path, const PoseParameterization& pose);

// state.y must have pose.Dims() finite values (checked).
nlohmann::json InitPoseToJson(const PoseState& state, const PoseParameterization& pose);
void WriteInitJson(const std::string& path, const PoseState& state,
                   const PoseParameterization& pose);  // atomic

}  // namespace llctrack
