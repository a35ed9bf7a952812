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
// lowers the cost. Deterministic.
//
// Measured on CMU 39 clips 01/05/09 x 4 synthetic cameras (320 x 240 raster,
// the true pose of every 10th frame): the true pose's cost over the clip
// fell from 1.05 to 0.86 on average, and the minimum of the cost along the
// viewing ray moved from 48 to 30 mm from the true depth. The MHT's error
// did not clearly follow (`llctrack track --calibrate-subject`, off by
// default; see radius_margin and docs/PERFORMANCE.md): with its tracked, not
// true, poses the depth error stays 50-60 mm along the viewing ray.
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
  // length is not). The fit is made at the true pose, while a tracker
  // follows approximate poses (the latent model's floor on CMU 39 is 31 mm),
  // whose cylinders a silhouette matches better a little wider than the
  // person. MHT over CMU 39 clips 01/05/09 x 4 cameras x seeds 1-3 (36 runs):
  // 1.0 69.6 mm, 1.05 69.7, 1.1 63.4, 1.15 66.7, 1.2 68.0; the default body
  // (uncalibrated) x 1.1: 87.7 (x 1.0: 69.4). On the 10 other clips x 4
  // cameras (seed 1), 1.1 gave 72.4 mm against 72.7 uncalibrated: the
  // choice on three clips did not carry over beyond the seed-to-seed spread.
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
