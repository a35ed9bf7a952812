// Measuring the subject's shape on the first frame, where the pose is known.
//
// subject.json's radii are average proportions (DefaultSubject) unless
// someone measured the person, and a person's widths differ from those by
// 10-25 %; the head cylinder ends where the skeleton's head bone does, below
// the crown and the hair. Monocular depth comes from the body's apparent
// size, so a wrong shape is a wrong depth. With init.json the first frame's
// pose and pelvis are given (the paper's set-up), which leaves the shape as
// the only unknown of that frame's likelihood: CalibrateSubject minimises the
// likelihood cost over
//
//   one radius scale per body part, left and right sharing one (torso, head,
//   upper arms, lower arms, upper legs, lower legs, feet), and
//   the head cylinder's length (Subject::head_length_scale),
//
// by coordinate descent: each sweep tries every scale of the grid
// [min_scale, max_scale] for one parameter at a time, all of them in one
// likelihood batch, and keeps the best; a parameter moves only when that
// lowers the cost. Deterministic. Whether tracking uses it:
// docs/decisions/track_subject_calibration.md.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"

namespace llctrack {

struct SubjectCalibrationOptions {
  // Each parameter's grid, as a factor of the given subject's value.
  double min_scale = 0.6;
  double max_scale = 1.5;
  double scale_step = 0.025;
  int sweeps = 3;  // passes over the 8 parameters
  // Every fitted radius is multiplied by this after the fit (the head
  // length is not), > 0: the fit is made at the true pose, a tracker
  // follows approximate ones. Default: docs/decisions/track_subject_calibration.md.
  double radius_margin = 1.1;

  bool Check(std::string* error) const;
};

// The parameters, in this order: the radius scales of torso, head, upper
// arms, lower arms, upper legs, lower legs and feet, then the head length's.
inline constexpr int kNumCalibrationScales = 8;

struct SubjectCalibration {
  Subject subject;  // the given subject with the scales applied
  // Factors applied to the given subject: the fit's, radii x radius_margin.
  std::array<double, kNumCalibrationScales> scales{};
  double cost_before = 0.0;  // the first frame's cost with the given subject
  double cost_fit = 0.0;     // ... with the fitted one (<= cost_before)
  double cost_after = 0.0;   // ... with `subject` (the margin applied)
  int evaluations = 0;       // hypotheses scored

  // {"cost_before", "cost_fit", "cost_after", "evaluations",
  //  "scales": {name: factor}}.
  nlohmann::json ToJson() const;
};

// The subject of `body`, fitted to `observation` at `pose` (its pelvis and
// heading included). Throws llctrack::Error when the options fail Check().
SubjectCalibration CalibrateSubject(const Observation& observation, const BodyModel& body,
                                    const PoseState& pose, Likelihood* likelihood,
                                    const SubjectCalibrationOptions& options = {});

}  // namespace llctrack
