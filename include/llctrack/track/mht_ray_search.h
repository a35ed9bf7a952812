// The MHT's joint pelvis-depth and pose search along the viewing ray (beyond
// the paper). One camera sees a walker's distance worst: a mode whose pelvis
// is off along the ray keeps sampling poses around that pelvis, and the pose
// adapts to it. Each measured frame, the `modes` heaviest predicted modes
// also seed at their predicted state moved along the horizontal viewing ray
// (camera centre to predicted pelvis, world +Y up, projected on the ground)
// by +-step_mm, ..., +-steps x step_mm; with ground contact
// (track/hypothesis_cost.h) every such hypothesis still stands on the
// ground, so a move changes the body's image size and its feet's image row.
// These seeds join the mode's samples in the frame's first likelihood batch,
// and the local search's rounds refine the pose around whichever samples
// score best, so pelvis and pose move together.
//
// Prior. What keeps the search from chasing noise is the prediction prior of
// each sample's energy (MhtTracker::Energies, Eq. 11): with the search on,
// the pelvis step from the prediction has sd ray_sd_mm along the horizontal
// ray and MhtOptions::pelvis_sd_mm across it, for every sample of every mode.
// Defaults: docs/decisions/track_ray_search.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace llctrack {

struct MhtRaySearchOptions {
  bool enabled = false;   // false: the MHT as without it (tracks unchanged)
  int modes = 2;          // heaviest predicted modes searched per frame, >= 1
  int steps = 2;          // offsets per side, >= 1
  double step_mm = 50.0;  // spacing of the offsets along the ray, mm, > 0
  // Seeds per offset, >= 1: the moved predicted state, then seeds around it
  // (g from the mode's cluster, pelvis +- pelvis_sd_mm).
  int samples_per_offset = 2;
  // The prediction prior's sd of the pelvis step along the horizontal ray,
  // mm, > 0.
  double ray_sd_mm = 40.0;

  bool Check(std::string* error) const;
  // Likelihood evaluations the search adds per frame (at most).
  int ExtraEvaluations() const { return modes * 2 * steps * samples_per_offset; }
};

// The unit horizontal direction (world, y = 0) from `camera_center_mm` to
// `pelvis_mm`; zero when the pelvis is (nearly) straight above or below the
// camera.
Eigen::Vector3d HorizontalRay(const Eigen::Vector3d& camera_center_mm,
                              const Eigen::Vector3d& pelvis_mm);

// The search's offsets along the ray, mm: +s, -s, +2s, -2s, ... (s = step_mm).
std::vector<double> RayOffsetsMm(const MhtRaySearchOptions& options);

// The squared Mahalanobis length of a pelvis step `step_mm` (world) under a
// Gaussian of variance `along_var` along the unit vector `ray` and
// `across_var` in the other directions (both mm^2, > 0). A zero `ray` gives
// the isotropic |step|^2 / across_var.
double PelvisStepSquared(const Eigen::Vector3d& step_mm, const Eigen::Vector3d& ray,
                         double across_var, double along_var);

}  // namespace llctrack
