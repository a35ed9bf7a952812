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
//   3. lengths (fit_lengths): one length factor per segment (kLengthSegments:
//      the legs' thigh and shin bones, the spine's three bones, the neck's
//      two and the head bone, the arms' upper and lower bones), each scaling
//      its bones' vectors (their directions kept), by coordinate descent on
//      the grid [length_min_scale, length_max_scale] (the range is the prior
//      on how far a person's proportions are from the average ones);
//      a factor moves only when that lowers the cost;
//   3b. hip joints (fit_hip_directions): the rest direction of both hip-joint
//      bones (pelvis to hip), turned about the body's forward (z) axis by one
//      angle, mirrored left and right (positive: the hips lower and closer
//      together), on the grid [-hip_max_angle_deg, hip_max_angle_deg];
//   4. shape (refine_radii): CalibrateSubject's per-part radii and head
//      length (track/subject_calibration.h) on the scaled body.
// Deterministic.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/body/body_proportions.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/subject_calibration.h"

namespace llctrack {

// Step 3's segments by name (track.json's "length_scales"): the thighs and
// shins; the spine's three bones; the neck's two and the head bone; the
// upper and lower arms.
inline constexpr int kNumLengthSegments = 4;
inline constexpr std::array<const char*, kNumLengthSegments> kLengthSegments = {
    "legs", "torso", "neck_head", "arms"};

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
  // Step 3, off by default; its grid as factors of the scaled body's bone
  // lengths: length_min_scale in (0, 1], length_max_scale in [1, 2], at
  // most 1000 steps; length_sweeps in [1, 20] passes over the segments.
  bool fit_lengths = false;
  double length_min_scale = 0.85;
  double length_max_scale = 1.15;
  double length_scale_step = 0.01;
  int length_sweeps = 2;
  // Step 3b, off by default; its grid, degrees: hip_max_angle_deg in
  // [0, 45], hip_angle_step_deg > 0, at most 1000 steps.
  bool fit_hip_directions = false;
  double hip_max_angle_deg = 15.0;
  double hip_angle_step_deg = 1.5;
  bool refine_radii = true;  // step 4
  // Step 4's fit: CalibrateSubject's defaults but its radius_margin 1 (the
  // fitted radii themselves; --calibrate-subject keeps 1.1). The margin
  // (--body-radius-margin) multiplies the fitted radii.
  SubjectCalibrationOptions radii = [] {
    SubjectCalibrationOptions fitted;
    fitted.radius_margin = 1.0;
    return fitted;
  }();

  bool Check(std::string* error) const;
};

struct BodyEstimate {
  Skeleton skeleton;          // the estimated skeleton (layout of `proportions`)
  Subject subject;            // its radii, for `skeleton`
  double scale = 1.0;         // step 2's factor of the nominal body
  double height_mm = 0.0;     // person_height_mm x scale
  double cost_nominal = 0.0;  // the frame's cost with the nominal body
  double cost_scaled = 0.0;   // ... after step 2 (<= cost_nominal)
  // Step 3's factor per segment (kLengthSegments; all 1 when not fitted,
  // and for a segment whose bones the skeleton lacks).
  std::array<double, kNumLengthSegments> length_scales{1.0, 1.0, 1.0, 1.0};
  bool lengths_fitted = false;  // whether step 3 ran
  double cost_lengths = 0.0;    // ... after step 3 (<= cost_scaled)
  bool hips_fitted = false;     // whether step 3b ran
  double hip_angle_deg = 0.0;   // step 3b's angle (0 when not fitted)
  double cost_hips = 0.0;       // ... after step 3b (<= cost_lengths)
  double cost_final = 0.0;      // ... with `subject` (after step 4)
  int evaluations = 0;          // hypotheses scored

  // {"height_mm", "scale", "cost_nominal", "cost_scaled", "cost_final",
  //  "evaluations"}, and with step 3 "cost_lengths" and "length_scales":
  //  {segment: factor}, and with step 3b "cost_hips" and "hip_angle_deg".
  nlohmann::json ToJson() const;
};

// Step 1 alone, without video: the nominal body of a person of
// person_height_mm (the scale 1, costs 0). Throws llctrack::Error for a bad
// height or proportions of zero height.
BodyEstimate NominalBody(const Skeleton& proportions, double person_height_mm);

// `skeleton` with the bones of segment `segment` (index into
// kLengthSegments) scaled by `factor` (> 0): every offset of the bones'
// child joints and their end sites; bones the skeleton lacks are skipped.
Skeleton WithSegmentScaled(const Skeleton& skeleton, int segment, double factor);

// `skeleton` with both hip-joint bones (canonical lhipjoint, rhipjoint)
// turned about the z axis by angle_rad, mirrored: the left one (x > 0) by
// -angle_rad, the right one by +angle_rad, so a positive angle lowers both
// hip joints. Bones the skeleton lacks are skipped.
Skeleton WithHipJointsTurned(const Skeleton& skeleton, double angle_rad);

// Steps 1-4 on `observation` at `pose` (a pose vector `pose_vector` made for
// the layout of `proportions`). Throws llctrack::Error when the options fail
// Check() or the pose vector does not fit `proportions`.
BodyEstimate EstimateBody(const Observation& observation, const Skeleton& proportions,
                          const PoseParameterization& pose_vector, const PoseState& pose,
                          Likelihood* likelihood, const BodyEstimationOptions& options = {});

}  // namespace llctrack
