// The pelvis placed from where the silhouette meets the ground (beyond the
// paper), and how the MHT's re-detection chooses among the silhouette
// placements (track/mht_redetection.h).
//
// The height placement (PelvisFromSilhouette, track/auto_init.h) puts the
// pelvis at the depth along the viewing ray where the projected body is as
// tall as the silhouette's bounding box: a body of the wrong size lands at the
// wrong depth, in proportion to its error. The ground placement instead puts
// the body on the ground (its lowest point at the ground's height, as ground
// contact does, HypothesisCost::SetGround) where its projected box's bottom
// centre (the lowest sole's row, the box's centre column) meets the
// silhouette's: the bottom centre pixel of each box is back-projected onto the
// ground plane, and the body is moved horizontally by the difference until
// the two agree. The walker's ground position then depends on the body's size
// only through the horizontal offset of its feet from its pelvis.
//
// How the re-detection uses the two (SilhouettePlacementOptions::source):
//   height    the height placement times the placement depth scale
//             (PlacementDepthScale, track/mht_redetection.h);
//   ground    the ground placement; the height placement on frames that give
//             none (no ground, feet cut by the image's bottom edge);
//   combined  their average weighted by their inverse variances along the ray
//             (height_sd_mm, ground_sd_mm); the height placement alone where
//             the ground placement gives none.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "llctrack/body/body_model.h"
#include "llctrack/likelihood/observation.h"

namespace llctrack {

enum class PlacementSource { kHeight, kGround, kCombined };

// "height", "ground", "combined"; throws llctrack::Error naming `flag` otherwise.
PlacementSource ParsePlacementSource(const std::string& name, const std::string& flag);
const char* PlacementSourceName(PlacementSource source);

struct SilhouettePlacementOptions {
  // Default: docs/decisions/track_ground_placement.md.
  PlacementSource source = PlacementSource::kHeight;
  // combined: each placement's sd along the viewing ray, mm, > 0 (equal: the
  // better of the pairs tried, docs/decisions/track_ground_placement.md).
  double height_sd_mm = 100.0;
  double ground_sd_mm = 100.0;
  // A silhouette whose lowest row lies within this many rows of the image's
  // bottom edge may have its feet cut off: no ground placement. >= 0.
  int bottom_margin_px = 1;
  // track.json: each measured frame's placements (height, ground), for
  // diagnosis; tracking is the same either way.
  bool record = false;

  bool Check(std::string* error) const;
};

// World position (mm) of the pelvis of a body in `pose` (its pelvis replaced,
// its heading and joint angles kept) standing with its lowest point on the
// horizontal ground y = ground_y_mm (world +Y up), where its projected box's
// bottom centre meets the silhouette bounding box's (see above; a few
// fixed-point rounds, each moving the body by the difference of the two
// bottom centres' ground points). None when `ground_y_mm` is absent, the
// silhouette's lowest row is within bottom_margin_px of the image's bottom
// edge, or a bottom centre's ray does not meet the ground in front of the
// camera (at or above the horizon). Throws llctrack::Error when the
// silhouette is empty.
std::optional<Eigen::Vector3d> PelvisFromGroundContact(const Observation& observation,
                                                       const BodyModel& body, const PoseState& pose,
                                                       std::optional<double> ground_y_mm,
                                                       int bottom_margin_px = 1);

// The placement `options.source` asks for (see above), from the height
// placement `height_mm` (already times the depth scale) and the ground
// placement `ground_mm`, if any; combined: w_h height_mm + w_g ground_mm with
// w proportional to 1 / sd^2 (both placements lie on about the same viewing
// ray, so this is the inverse-variance mean of their depths along it).
Eigen::Vector3d ChoosePlacement(const SilhouettePlacementOptions& options,
                                const Eigen::Vector3d& height_mm,
                                const std::optional<Eigen::Vector3d>& ground_mm);

}  // namespace llctrack
