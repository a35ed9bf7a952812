#include "llctrack/track/body_estimation.h"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "llctrack/body/joint_names.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "track/value_grid.h"

namespace llctrack {

namespace {

// The bones (canonical joint names, body/joint_names.h) of each segment.
const std::array<std::vector<const char*>, kNumLengthSegments>& SegmentBones() {
  static const std::array<std::vector<const char*>, kNumLengthSegments> bones = {{
      {"lfemur", "ltibia", "rfemur", "rtibia"},
      {"lowerback", "upperback", "thorax"},
      {"lowerneck", "upperneck", "head"},
      {"lhumerus", "lradius", "rhumerus", "rradius"},
  }};
  return bones;
}

}  // namespace

Skeleton WithSegmentScaled(const Skeleton& skeleton, int segment, double factor) {
  LLCTRACK_CHECK(segment >= 0 && segment < kNumLengthSegments);
  LLCTRACK_CHECK(factor > 0 && std::isfinite(factor));
  Skeleton scaled = skeleton;
  for (const char* bone : SegmentBones()[segment]) {
    const int j = FindJoint(skeleton, bone);
    if (j < 0) continue;
    if (scaled.joints[j].end_site_mm) *scaled.joints[j].end_site_mm *= factor;
    for (Joint& child : scaled.joints)
      if (child.parent == j) child.offset_mm *= factor;
  }
  return scaled;
}

Skeleton WithHipJointsTurned(const Skeleton& skeleton, double angle_rad) {
  LLCTRACK_CHECK(std::isfinite(angle_rad));
  Skeleton turned = skeleton;
  for (const char* bone : {"lhipjoint", "rhipjoint"}) {
    const int j = FindJoint(skeleton, bone);
    if (j < 0) continue;
    const auto turn = [angle_rad](Eigen::Vector3d* v) {
      // Left of the body (x > 0) turns clockwise about z, the right counter-clockwise.
      const double angle = v->x() >= 0 ? -angle_rad : angle_rad;
      *v = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * *v;
    };
    if (turned.joints[j].end_site_mm) turn(&*turned.joints[j].end_site_mm);
    for (Joint& child : turned.joints)
      if (child.parent == j) turn(&child.offset_mm);
  }
  return turned;
}

bool BodyEstimationOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "body estimation: ");
  if (!(person_height_mm >= 500 && person_height_mm <= 2500))
    return fail("person_height_mm must be in [500, 2500]");
  if (!(min_scale > 0.0 && min_scale <= 1.0)) return fail("min_scale must be in (0, 1]");
  if (!(max_scale >= 1.0 && max_scale <= 2.0)) return fail("max_scale must be in [1, 2]");
  if (!(scale_step > 0.0 && (max_scale - min_scale) / scale_step <= 1000.0))
    return fail("scale_step must be > 0 and at least (max_scale - min_scale) / 1000");
  if (!(length_min_scale > 0.0 && length_min_scale <= 1.0))
    return fail("length_min_scale must be in (0, 1]");
  if (!(length_max_scale >= 1.0 && length_max_scale <= 2.0))
    return fail("length_max_scale must be in [1, 2]");
  if (!(length_scale_step > 0.0 &&
        (length_max_scale - length_min_scale) / length_scale_step <= 1000.0))
    return fail(
        "length_scale_step must be > 0 and at least (length_max_scale - length_min_scale) / "
        "1000");
  if (!(length_sweeps >= 1 && length_sweeps <= 20)) return fail("length_sweeps must be in [1, 20]");
  if (!(hip_max_angle_deg >= 0 && hip_max_angle_deg <= 45))
    return fail("hip_max_angle_deg must be in [0, 45]");
  if (!(hip_angle_step_deg > 0 && 2 * hip_max_angle_deg / hip_angle_step_deg <= 1000))
    return fail("hip_angle_step_deg must be > 0 and at least hip_max_angle_deg / 500");
  return radii.Check(error);
}

nlohmann::json BodyEstimate::ToJson() const {
  nlohmann::json json = {{"height_mm", height_mm},       {"scale", scale},
                         {"cost_nominal", cost_nominal}, {"cost_scaled", cost_scaled},
                         {"cost_final", cost_final},     {"evaluations", evaluations}};
  if (lengths_fitted) {
    json["cost_lengths"] = cost_lengths;
    nlohmann::json named = nlohmann::json::object();
    for (int k = 0; k < kNumLengthSegments; ++k) named[kLengthSegments[k]] = length_scales[k];
    json["length_scales"] = named;
  }
  if (hips_fitted) {
    json["cost_hips"] = cost_hips;
    json["hip_angle_deg"] = hip_angle_deg;
  }
  return json;
}

BodyEstimate NominalBody(const Skeleton& proportions, double person_height_mm) {
  BodyEstimate estimate;
  estimate.skeleton = SkeletonForHeight(proportions, person_height_mm);
  estimate.subject = DefaultSubject(estimate.skeleton);
  estimate.height_mm = person_height_mm;
  return estimate;
}

namespace {

// Step 3 on `estimate` (its skeleton and subject after step 2): the segments'
// length factors by coordinate descent, the radii kept.
void FitLengths(const Observation& observation, const PoseParameterization& pose_vector,
                const PoseState& pose, Likelihood* likelihood, const BodyEstimationOptions& options,
                BodyEstimate* estimate) {
  const std::vector<double> grid =
      ValueGrid(options.length_min_scale, options.length_max_scale, options.length_scale_step);
  const Skeleton scaled = estimate->skeleton;
  const auto skeleton_for = [&](const std::array<double, kNumLengthSegments>& factors) {
    Skeleton skeleton = scaled;
    for (int k = 0; k < kNumLengthSegments; ++k)
      if (factors[k] != 1.0) skeleton = WithSegmentScaled(skeleton, k, factors[k]);
    return skeleton;
  };
  double cost = estimate->cost_scaled;
  std::array<double, kNumLengthSegments>& factors = estimate->length_scales;
  std::vector<BodyGeometry> batch(grid.size());
  std::vector<CostTerms> costs;
  for (int sweep = 0; sweep < options.length_sweeps; ++sweep) {
    bool moved = false;
    for (int k = 0; k < kNumLengthSegments; ++k) {
      for (size_t i = 0; i < grid.size(); ++i) {
        std::array<double, kNumLengthSegments> trial = factors;
        trial[k] = grid[i];
        const Skeleton skeleton = skeleton_for(trial);
        const BodyModel body(skeleton, pose_vector, WithBoneLengthsOf(estimate->subject, skeleton));
        body.Pose(pose, &batch[i], nullptr);
      }
      likelihood->Score(observation, batch, &costs);
      estimate->evaluations += static_cast<int>(grid.size());
      for (size_t i = 0; i < grid.size(); ++i) {
        if (costs[i].total < cost) {
          cost = costs[i].total;
          factors[k] = grid[i];
          moved = true;
        }
      }
    }
    if (!moved) break;
  }
  estimate->skeleton = skeleton_for(factors);
  estimate->subject = WithBoneLengthsOf(estimate->subject, estimate->skeleton);
  estimate->cost_lengths = cost;
  estimate->lengths_fitted = true;
}

// Step 3b on `estimate` (after step 3): the hip joints' angle, the radii
// kept.
void FitHipDirections(const Observation& observation, const PoseParameterization& pose_vector,
                      const PoseState& pose, Likelihood* likelihood,
                      const BodyEstimationOptions& options, BodyEstimate* estimate) {
  const std::vector<double> grid =
      ValueGrid(-options.hip_max_angle_deg, options.hip_max_angle_deg, options.hip_angle_step_deg);
  const Skeleton fitted = estimate->skeleton;
  std::vector<BodyGeometry> batch(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    const Skeleton skeleton = WithHipJointsTurned(fitted, grid[i] * M_PI / 180.0);
    const BodyModel body(skeleton, pose_vector, WithBoneLengthsOf(estimate->subject, skeleton));
    body.Pose(pose, &batch[i], nullptr);
  }
  std::vector<CostTerms> costs;
  likelihood->Score(observation, batch, &costs);
  estimate->evaluations += static_cast<int>(grid.size());
  double cost = estimate->cost_lengths;
  for (size_t i = 0; i < grid.size(); ++i) {
    if (costs[i].total < cost) {
      cost = costs[i].total;
      estimate->hip_angle_deg = grid[i];
    }
  }
  estimate->skeleton = WithHipJointsTurned(fitted, estimate->hip_angle_deg * M_PI / 180.0);
  estimate->subject = WithBoneLengthsOf(estimate->subject, estimate->skeleton);
  estimate->cost_hips = cost;
  estimate->hips_fitted = true;
}

}  // namespace

BodyEstimate EstimateBody(const Observation& observation, const Skeleton& proportions,
                          const PoseParameterization& pose_vector, const PoseState& pose,
                          Likelihood* likelihood, const BodyEstimationOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  const BodyEstimate nominal = NominalBody(proportions, options.person_height_mm);
  std::vector<double> grid = ValueGrid(options.min_scale, options.max_scale, options.scale_step);
  grid.push_back(1.0);  // the nominal body itself, scored last

  std::vector<BodyGeometry> batch(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    const BodyModel body(ScaledSkeleton(nominal.skeleton, grid[i]), pose_vector,
                         ScaledSubject(nominal.subject, nominal.skeleton, grid[i]));
    body.Pose(pose, &batch[i], nullptr);
  }
  std::vector<CostTerms> costs;
  likelihood->Score(observation, batch, &costs);

  BodyEstimate estimate = nominal;
  estimate.evaluations = static_cast<int>(grid.size());
  estimate.cost_nominal = costs.back().total;
  size_t best = grid.size() - 1;
  for (size_t i = 0; i + 1 < grid.size(); ++i)
    if (costs[i].total < costs[best].total) best = i;
  estimate.scale = grid[best];
  estimate.cost_scaled = costs[best].total;
  estimate.height_mm = options.person_height_mm * estimate.scale;
  estimate.skeleton = ScaledSkeleton(nominal.skeleton, estimate.scale);
  estimate.subject = ScaledSubject(nominal.subject, nominal.skeleton, estimate.scale);
  estimate.cost_lengths = estimate.cost_scaled;
  if (options.fit_lengths)
    FitLengths(observation, pose_vector, pose, likelihood, options, &estimate);
  estimate.cost_hips = estimate.cost_lengths;
  if (options.fit_hip_directions)
    FitHipDirections(observation, pose_vector, pose, likelihood, options, &estimate);
  estimate.cost_final = estimate.cost_hips;
  if (options.refine_radii) {
    const BodyModel scaled(estimate.skeleton, pose_vector, estimate.subject);
    const SubjectCalibration shape =
        CalibrateSubject(observation, scaled, pose, likelihood, options.radii);
    estimate.subject = shape.subject;
    estimate.cost_final = shape.cost_after;
    estimate.evaluations += shape.evaluations;
  }
  return estimate;
}

}  // namespace llctrack
