// Where a monocular track's 15-marker error comes from, relative to the
// camera that filmed it.
//
// Each frame's estimate is compared with the truth twice: its pelvis marker
// (the root) against the true pelvis, split into three directions, and its
// pose with that pelvis offset taken away. The directions are the camera's
// horizontal viewing ray towards the true pelvis ("along": depth, what one
// camera sees worst; + means farther from the camera than the truth), the
// horizontal direction across it, and the vertical (world +Y up, as
// everywhere in llctrack). All distances in mm. What it shows on the
// synthetic clips: docs/RESULTS.md (the "pose alone" and "along the viewing
// ray" rows).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/eval/marker_table.h"

namespace llctrack {

struct ErrorDecomposition {
  int frames = 0;
  // Pelvis marker offset (estimate - truth), mean over frames.
  double pelvis_mm = 0;          // |offset|
  double along_ray_bias_mm = 0;  // signed: + farther from the camera
  double along_ray_mm = 0;       // |along|
  double along_ray_sd_mm = 0;    // sd over frames of the signed along-ray offset
  double across_ray_mm = 0;      // |horizontal offset across the ray|
  double vertical_bias_mm = 0;   // signed: + above the truth
  // The 15-marker error (as eval's mean_mm) with each frame's pelvis offset
  // removed from every estimated marker: the pose's own error.
  double pelvis_aligned_mm = 0;
  // The same with only the along-ray part of the offset removed: the error
  // the track would have with its depth right.
  double depth_corrected_mm = 0;
  std::vector<double> per_frame_along_ray_mm;  // signed, in frame order

  nlohmann::json ToJson() const;
};

// Both tables must list the same frames and marker names (as for
// CompareMarkers, whose errors name `truth_source` / `estimate_source`), and
// both must have a "pelvis" marker (else llctrack::Error naming the file).
// `camera_center_mm`: the camera's optical centre in world mm
// (Camera::CenterInWorld()). A true pelvis straight below or above the
// camera has no horizontal ray; there the full 3-D ray is used.
ErrorDecomposition DecomposeMarkerError(const MarkerTable& truth, const MarkerTable& estimate,
                                        const Eigen::Vector3d& camera_center_mm,
                                        const std::string& truth_source = "truth",
                                        const std::string& estimate_source = "estimate");

}  // namespace llctrack
