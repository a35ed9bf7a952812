#include "llctrack/learn/round_trip.h"

#include <cmath>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/learn/latent_projection.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kDegreesPerRadian = 180.0 / M_PI;

double MeanMarkerDistance(const Markers& a, const Markers& b) {
  double sum = 0;
  for (int m = 0; m < kNumMarkers; ++m) sum += (a.positions_mm[m] - b.positions_mm[m]).norm();
  return sum / kNumMarkers;
}

}  // namespace

RoundTripError EvaluateRoundTrip(const LatentModel& model, const PoseParameterization& pose,
                                 const Motion& motion, LatentMapping mapping,
                                 const std::string& source) {
  if (pose.Dims() != model.dim()) {
    ThrowFileError(source, "the pose parameterisation has " + std::to_string(pose.Dims()) +
                               " components, the latent model " + std::to_string(model.dim()));
  }
  std::string why;
  if (!pose.Matches(motion.skeleton, &why)) ThrowFileError(source, why);
  const std::vector<PoseState> truth = pose.PoseStates(motion);
  Eigen::MatrixXd poses(truth.size(), pose.Dims());
  for (size_t n = 0; n < truth.size(); ++n) poses.row(n) = truth[n].y.transpose();
  // Marker positions do not depend on the cylinder radii: the default
  // subject for the clip's own skeleton serves.
  const BodyModel body(motion.skeleton, pose, DefaultSubject(motion.skeleton));
  const Eigen::MatrixXd latent = mapping == LatentMapping::kEquation6
                                     ? model.Embed(poses)
                                     : ProjectToLatent(model, body, truth);
  const Eigen::MatrixXd reconstructed = model.Reconstruct(latent);

  std::vector<PoseState> estimate = truth;
  for (size_t n = 0; n < truth.size(); ++n) estimate[n].y = reconstructed.row(n).transpose();
  std::vector<Markers> true_markers, estimated_markers;
  body.Pose(truth, nullptr, &true_markers);
  body.Pose(estimate, nullptr, &estimated_markers);

  RoundTripError error;
  error.frames = static_cast<int>(truth.size());
  error.components = pose.Dims();
  if (error.frames == 0) return error;
  error.rms_deg = kDegreesPerRadian * std::sqrt((reconstructed - poses).squaredNorm() /
                                                static_cast<double>(poses.size()));
  double sum = 0;
  for (size_t n = 0; n < truth.size(); ++n) {
    error.per_frame_marker_mm.push_back(MeanMarkerDistance(true_markers[n], estimated_markers[n]));
    sum += error.per_frame_marker_mm.back();
  }
  error.marker_mm = sum / error.frames;
  return error;
}

RoundTripError CombineRoundTrips(const std::vector<RoundTripError>& parts) {
  RoundTripError total;
  double squared_deg = 0, marker_sum = 0;
  for (const RoundTripError& part : parts) {
    if (part.frames == 0) continue;
    LLCTRACK_CHECK(total.components == 0 || total.components == part.components);
    total.components = part.components;
    total.frames += part.frames;
    squared_deg += part.rms_deg * part.rms_deg * part.frames;
    marker_sum += part.marker_mm * part.frames;
    total.per_frame_marker_mm.insert(total.per_frame_marker_mm.end(),
                                     part.per_frame_marker_mm.begin(),
                                     part.per_frame_marker_mm.end());
  }
  if (total.frames > 0) {
    total.rms_deg = std::sqrt(squared_deg / total.frames);
    total.marker_mm = marker_sum / total.frames;
  }
  return total;
}

}  // namespace llctrack
