#include "llctrack/track/ground_placement.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "track/projected_box.h"

namespace llctrack {
namespace {

// Fixed-point rounds of PelvisFromGroundContact; each moves the body by the
// remaining difference of the two ground points.
constexpr int kRounds = 6;

// Where the ray through a distorted pixel meets the horizontal ground
// y = ground_y_mm in front of the camera.
std::optional<Eigen::Vector3d> GroundPoint(const Camera& camera, double ground_y_mm,
                                           const Eigen::Vector2d& pixel) {
  return PlanePointAtPixel(camera, Eigen::Vector4d(0.0, 1.0, 0.0, -ground_y_mm), pixel);
}

}  // namespace

PlacementSource ParsePlacementSource(const std::string& name, const std::string& flag) {
  if (name == "height") return PlacementSource::kHeight;
  if (name == "ground") return PlacementSource::kGround;
  if (name == "combined") return PlacementSource::kCombined;
  throw Error(flag + ": unknown placement '" + name + "' (height, ground or combined)");
}

const char* PlacementSourceName(PlacementSource source) {
  switch (source) {
    case PlacementSource::kGround:
      return "ground";
    case PlacementSource::kCombined:
      return "combined";
    case PlacementSource::kHeight:
      break;
  }
  return "height";
}

bool SilhouettePlacementOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(height_sd_mm > 0 && std::isfinite(height_sd_mm)) ||
      !(ground_sd_mm > 0 && std::isfinite(ground_sd_mm))) {
    return fail("placement: height_sd_mm and ground_sd_mm must be finite and > 0");
  }
  if (bottom_margin_px < 0) return fail("placement: bottom_margin_px must be >= 0");
  return true;
}

std::optional<Eigen::Vector3d> PelvisFromGroundContact(const Observation& observation,
                                                       const BodyModel& body, const PoseState& pose,
                                                       std::optional<double> ground_y_mm,
                                                       int bottom_margin_px) {
  if (observation.silhouette_area_px == 0) {
    throw Error("ground placement: the silhouette is empty (no person to place)");
  }
  if (!ground_y_mm) return std::nullopt;
  const cv::Rect rect = cv::boundingRect(observation.silhouette);
  const int lowest_row = rect.y + rect.height - 1;
  if (lowest_row >= observation.height() - 1 - bottom_margin_px) return std::nullopt;
  const Camera& camera = observation.camera;
  // The box's bottom edge (the lowest pixels' lower side) at its centre column.
  const Eigen::Vector2d silhouette_foot(rect.x + 0.5 * (rect.width - 1), lowest_row + 0.5);
  const std::optional<Eigen::Vector3d> target = GroundPoint(camera, *ground_y_mm, silhouette_foot);
  if (!target) return std::nullopt;

  PoseState placed = pose;
  placed.pelvis_mm = *target;
  BodyGeometry geometry;
  for (int round = 0; round < kRounds; ++round) {
    body.Pose(placed, &geometry, nullptr);
    const double lift = *ground_y_mm - HypothesisCost::LowestPoint(geometry);
    placed.pelvis_mm.y() += lift;
    for (TaperedCylinder& part : geometry.parts) {
      part.start_mm.y() += lift;
      part.end_mm.y() += lift;
    }
    const track_internal::PixelBox box = track_internal::ProjectedBox(camera, geometry);
    if (!box.valid) return std::nullopt;
    const std::optional<Eigen::Vector3d> foot =
        GroundPoint(camera, *ground_y_mm, Eigen::Vector2d(box.Center().x(), box.bottom));
    if (!foot) return std::nullopt;
    placed.pelvis_mm.x() += target->x() - foot->x();
    placed.pelvis_mm.z() += target->z() - foot->z();
  }
  // The last move keeps the height: the lift of a pose is the same anywhere.
  return placed.pelvis_mm;
}

Eigen::Vector3d ChoosePlacement(const SilhouettePlacementOptions& options,
                                const Eigen::Vector3d& height_mm,
                                const std::optional<Eigen::Vector3d>& ground_mm) {
  if (options.source == PlacementSource::kHeight || !ground_mm) return height_mm;
  if (options.source == PlacementSource::kGround) return *ground_mm;
  const double height_weight = 1.0 / (options.height_sd_mm * options.height_sd_mm);
  const double ground_weight = 1.0 / (options.ground_sd_mm * options.ground_sd_mm);
  return (height_weight * height_mm + ground_weight * *ground_mm) / (height_weight + ground_weight);
}

}  // namespace llctrack
