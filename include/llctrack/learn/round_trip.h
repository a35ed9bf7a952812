// How well a latent model reproduces poses through the latent space: the
// round trip y -> g -> y (y -> g by Eq. 6 or by projection on the body's
// markers, then LatentModel::Reconstruct), measured on the pose vector and
// on the 15 evaluation markers (body/markers.h).
#pragma once

#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// The y -> g half of the round trip.
enum class LatentMapping {
  kEquation6,         // LatentModel::Embed
  kMarkerProjection,  // ProjectToLatent (learn/latent_projection.h)
};

struct RoundTripError {
  int frames = 0;
  int components = 0;  // D
  // sqrt of the mean over frames and pose components of (y - y_hat)^2, degrees.
  double rms_deg = 0;
  // Mean over frames of the mean distance (mm) between the 15 markers of the
  // true pose and of the reconstructed one.
  double marker_mm = 0;
  std::vector<double> per_frame_marker_mm;  // frames values, in frame order
};

// The round trip of every frame of `motion`. Markers come from forward
// kinematics on the motion's own skeleton (body/body_model.h): each frame's
// true PoseState (pelvis, heading, y) against the same state with y replaced
// by its reconstruction, so the error is the latent model's alone. `pose`
// must match the motion's skeleton layout and the model's dimension (throws
// llctrack::Error otherwise).
RoundTripError EvaluateRoundTrip(const LatentModel& model, const PoseParameterization& pose,
                                 const Motion& motion, LatentMapping mapping,
                                 const std::string& source = "motion");

// Pools several clips' errors as if they were one clip (frame-weighted).
RoundTripError CombineRoundTrips(const std::vector<RoundTripError>& parts);

}  // namespace llctrack
