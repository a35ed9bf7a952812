#include "llctrack/track/body_estimation.h"

#include <cmath>
#include <vector>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool BodyEstimationOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "body estimation: ");
  if (!(person_height_mm >= 500 && person_height_mm <= 2500))
    return fail("person_height_mm must be in [500, 2500]");
  if (!(min_scale > 0.0 && min_scale <= 1.0)) return fail("min_scale must be in (0, 1]");
  if (!(max_scale >= 1.0 && max_scale <= 2.0)) return fail("max_scale must be in [1, 2]");
  if (!(scale_step > 0.0 && (max_scale - min_scale) / scale_step <= 1000.0))
    return fail("scale_step must be > 0 and at least (max_scale - min_scale) / 1000");
  return radii.Check(error);
}

nlohmann::json BodyEstimate::ToJson() const {
  return {{"height_mm", height_mm},     {"scale", scale},           {"cost_nominal", cost_nominal},
          {"cost_scaled", cost_scaled}, {"cost_final", cost_final}, {"evaluations", evaluations}};
}

BodyEstimate NominalBody(const Skeleton& proportions, double person_height_mm) {
  BodyEstimate estimate;
  estimate.skeleton = SkeletonForHeight(proportions, person_height_mm);
  estimate.subject = DefaultSubject(estimate.skeleton);
  estimate.height_mm = person_height_mm;
  return estimate;
}

BodyEstimate EstimateBody(const Observation& observation, const Skeleton& proportions,
                          const PoseParameterization& pose_vector, const PoseState& pose,
                          Likelihood* likelihood, const BodyEstimationOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  const BodyEstimate nominal = NominalBody(proportions, options.person_height_mm);
  // Grid points from their index, so the scale reads as the grid's value.
  std::vector<double> grid;
  const int steps = static_cast<int>(
      std::floor((options.max_scale - options.min_scale) / options.scale_step + 1e-9));
  for (int i = 0; i <= steps; ++i) grid.push_back(options.min_scale + i * options.scale_step);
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
  estimate.cost_final = estimate.cost_scaled;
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
