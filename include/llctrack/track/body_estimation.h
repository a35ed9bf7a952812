// The body of a person whose skeleton is unknown (track without --subject):
// bone lengths from a height and average proportions (body/body_proportions.h),
// then measured on the first frame's silhouette, where init.json gives the
// pose and the pelvis.
//
//   1. nominal: SkeletonForHeight(proportions, person_height_mm) with
//      DefaultSubject's radii;
//   2. height: one uniform scale s of the whole body (bone lengths and radii,
//      about the pelvis) on the grid [min_scale, max_scale], all of it in one
//      likelihood batch, keeping the lowest cost at `pose` (its pelvis and
//      heading included; with the pelvis's depth given, the image size of the
//      body fixes its scale);
//   3. shape (refine_radii): CalibrateSubject's per-part radii and head
//      length (track/subject_calibration.h) on the scaled body.
// Deterministic.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/body/body_proportions.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/subject_calibration.h"

namespace llctrack {

// Defaults, and where the estimated body's error is:
// docs/decisions/track_body_estimation.md.
struct BodyEstimationOptions {
  // The person's standing height, mm, in [500, 2500]; --person-height.
  double person_height_mm = kDefaultPersonHeightMm;
  // The grid of step 2, as factors of the nominal body; min_scale in
  // (0, 1], max_scale in [1, 2], at most 1000 steps.
  double min_scale = 0.8;
  double max_scale = 1.2;
  double scale_step = 0.005;
  bool refine_radii = true;  // step 3
  // Step 3's fit; its radius_margin (--body-radius-margin) multiplies the
  // fitted radii.
  SubjectCalibrationOptions radii;

  bool Check(std::string* error) const;
};

struct BodyEstimate {
  Skeleton skeleton;          // the estimated skeleton (layout of `proportions`)
  Subject subject;            // its radii, for `skeleton`
  double scale = 1.0;         // step 2's factor of the nominal body
  double height_mm = 0.0;     // person_height_mm x scale
  double cost_nominal = 0.0;  // the frame's cost with the nominal body
  double cost_scaled = 0.0;   // ... after step 2 (<= cost_nominal)
  double cost_final = 0.0;    // ... with `subject` (after step 3)
  int evaluations = 0;        // hypotheses scored

  // {"height_mm", "scale", "cost_nominal", "cost_scaled", "cost_final",
  //  "evaluations"}.
  nlohmann::json ToJson() const;
};

// Step 1 alone, without video: the nominal body of a person of
// person_height_mm (the scale 1, costs 0). Throws llctrack::Error for a bad
// height or proportions of zero height.
BodyEstimate NominalBody(const Skeleton& proportions, double person_height_mm);

// Steps 1-3 on `observation` at `pose` (a pose vector `pose_vector` made for
// the layout of `proportions`). Throws llctrack::Error when the options fail
// Check() or the pose vector does not fit `proportions`.
BodyEstimate EstimateBody(const Observation& observation, const Skeleton& proportions,
                          const PoseParameterization& pose_vector, const PoseState& pose,
                          Likelihood* likelihood, const BodyEstimationOptions& options = {});

}  // namespace llctrack
