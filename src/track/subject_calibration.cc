#include "llctrack/track/subject_calibration.h"

#include <cmath>
#include <vector>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "track/value_grid.h"

namespace llctrack {
namespace {

constexpr std::array<const char*, kNumCalibrationScales> kScaleNames = {
    "torso", "head", "upper_arms", "lower_arms", "upper_legs", "lower_legs", "feet", "head_length"};
constexpr int kHeadLengthScale = kNumCalibrationScales - 1;

// The radius scale (index into the scales) that sizes `part`.
int RadiusScaleOf(BodyPart part) {
  switch (part) {
    case BodyPart::kTorso:
      return 0;
    case BodyPart::kHead:
      return 1;
    case BodyPart::kLeftUpperArm:
    case BodyPart::kRightUpperArm:
      return 2;
    case BodyPart::kLeftLowerArm:
    case BodyPart::kRightLowerArm:
      return 3;
    case BodyPart::kLeftUpperLeg:
    case BodyPart::kRightUpperLeg:
      return 4;
    case BodyPart::kLeftLowerLeg:
    case BodyPart::kRightLowerLeg:
      return 5;
    case BodyPart::kLeftFoot:
    case BodyPart::kRightFoot:
    case BodyPart::kCount:
      break;
  }
  return 6;
}

using Scales = std::array<double, kNumCalibrationScales>;

Subject Scaled(const Subject& subject, const Scales& scales) {
  Subject scaled = subject;
  for (int i = 0; i < kNumBodyParts; ++i) {
    const double factor = scales[RadiusScaleOf(static_cast<BodyPart>(i))];
    scaled.radii[i].start_mm *= factor;
    scaled.radii[i].end_mm *= factor;
  }
  scaled.head_length_scale *= scales[kHeadLengthScale];
  return scaled;
}

// The geometry of `pose` on the body of `subject`, through BodyModel itself
// so the calibration fits exactly the body the tracker will use.
BodyGeometry GeometryOf(const BodyModel& body, const Subject& subject, const PoseState& pose) {
  const BodyModel scaled(body.skeleton(), body.pose_parameterization(), subject);
  BodyGeometry geometry;
  scaled.Pose(pose, &geometry, nullptr);
  return geometry;
}

}  // namespace

bool SubjectCalibrationOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "subject calibration: ");
  if (!(min_scale > 0.0 && min_scale <= 1.0)) return fail("min_scale must be in (0, 1]");
  if (!(max_scale >= 1.0 && max_scale <= 3.0)) return fail("max_scale must be in [1, 3]");
  // The grid's size bounds each batch: at most 1000 scales per parameter.
  if (!(scale_step > 0.0 && (max_scale - min_scale) / scale_step <= 1000.0))
    return fail("scale_step must be > 0 and at least (max_scale - min_scale) / 1000");
  if (!(sweeps >= 1 && sweeps <= 20)) return fail("sweeps must be in [1, 20]");
  if (!(radius_margin >= 0.5 && radius_margin <= 2.0))
    return fail("radius_margin must be in [0.5, 2]");
  return true;
}

nlohmann::json SubjectCalibration::ToJson() const {
  nlohmann::json named = nlohmann::json::object();
  for (int i = 0; i < kNumCalibrationScales; ++i) named[kScaleNames[i]] = scales[i];
  return {{"cost_before", cost_before},
          {"cost_fit", cost_fit},
          {"cost_after", cost_after},
          {"evaluations", evaluations},
          {"scales", named}};
}

SubjectCalibration CalibrateSubject(const Observation& observation, const BodyModel& body,
                                    const PoseState& pose, Likelihood* likelihood,
                                    const SubjectCalibrationOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  const Subject& given = body.subject();
  const std::vector<double> grid =
      ValueGrid(options.min_scale, options.max_scale, options.scale_step);

  SubjectCalibration result;
  result.scales.fill(1.0);
  double cost = likelihood->ScoreOne(observation, GeometryOf(body, given, pose)).total;
  result.cost_before = cost;
  result.evaluations = 1;
  std::vector<BodyGeometry> batch(grid.size());
  std::vector<CostTerms> costs;
  for (int sweep = 0; sweep < options.sweeps; ++sweep) {
    bool moved = false;
    for (int k = 0; k < kNumCalibrationScales; ++k) {
      for (size_t i = 0; i < grid.size(); ++i) {
        Scales trial = result.scales;
        trial[k] = grid[i];
        batch[i] = GeometryOf(body, Scaled(given, trial), pose);
      }
      likelihood->Score(observation, batch, &costs);
      result.evaluations += static_cast<int>(grid.size());
      for (size_t i = 0; i < grid.size(); ++i) {
        if (costs[i].total < cost) {
          cost = costs[i].total;
          result.scales[k] = grid[i];
          moved = true;
        }
      }
    }
    if (!moved) break;
  }
  result.cost_fit = cost;
  for (int k = 0; k < kHeadLengthScale; ++k) result.scales[k] *= options.radius_margin;
  result.subject = Scaled(given, result.scales);
  result.cost_after =
      likelihood->ScoreOne(observation, GeometryOf(body, result.subject, pose)).total;
  ++result.evaluations;
  return result;
}

}  // namespace llctrack
