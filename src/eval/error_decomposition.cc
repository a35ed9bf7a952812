#include "llctrack/eval/error_decomposition.h"

#include <algorithm>
#include <cmath>

#include "llctrack/eval/marker_error.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

int PelvisIndex(const MarkerTable& table, const std::string& source) {
  const auto it = std::find(table.marker_names.begin(), table.marker_names.end(), "pelvis");
  if (it == table.marker_names.end()) ThrowFileError(source, "has no 'pelvis' marker");
  return static_cast<int>(it - table.marker_names.begin());
}

// Unit direction from the camera towards `target`, horizontal where it can be.
Eigen::Vector3d RayTowards(const Eigen::Vector3d& camera_center, const Eigen::Vector3d& target) {
  Eigen::Vector3d ray = target - camera_center;
  const Eigen::Vector3d horizontal(ray.x(), 0.0, ray.z());
  if (horizontal.norm() >= 1.0) return horizontal.normalized();
  return ray.norm() > 0 ? ray.normalized() : Eigen::Vector3d::UnitZ();
}

// Mean over markers of |truth - (estimate - shift)|.
double ShiftedMarkerError(const std::vector<Eigen::Vector3d>& truth,
                          const std::vector<Eigen::Vector3d>& estimate,
                          const std::vector<int>& order, const Eigen::Vector3d& shift) {
  double sum = 0.0;
  for (size_t m = 0; m < truth.size(); ++m) sum += (truth[m] - (estimate[order[m]] - shift)).norm();
  return sum / static_cast<double>(truth.size());
}

}  // namespace

nlohmann::json ErrorDecomposition::ToJson() const {
  return {{"frames", frames},
          {"pelvis_mm", pelvis_mm},
          {"along_ray_bias_mm", along_ray_bias_mm},
          {"along_ray_mm", along_ray_mm},
          {"along_ray_sd_mm", along_ray_sd_mm},
          {"across_ray_mm", across_ray_mm},
          {"vertical_bias_mm", vertical_bias_mm},
          {"pelvis_aligned_mm", pelvis_aligned_mm},
          {"depth_corrected_mm", depth_corrected_mm},
          {"per_frame_along_ray_mm", per_frame_along_ray_mm}};
}

ErrorDecomposition DecomposeMarkerError(const MarkerTable& truth, const MarkerTable& estimate,
                                        const Eigen::Vector3d& camera_center_mm,
                                        const std::string& truth_source,
                                        const std::string& estimate_source) {
  const std::vector<int> order = MatchMarkerTables(truth, estimate, truth_source, estimate_source);
  const int pelvis = PelvisIndex(truth, truth_source);
  ErrorDecomposition result;
  result.frames = truth.NumFrames();
  if (result.frames == 0) return result;
  double along_squares = 0.0;
  for (int f = 0; f < truth.NumFrames(); ++f) {
    const Eigen::Vector3d& true_pelvis = truth.positions[f][pelvis];
    const Eigen::Vector3d offset = estimate.positions[f][order[pelvis]] - true_pelvis;
    const Eigen::Vector3d ray = RayTowards(camera_center_mm, true_pelvis);
    const double along = offset.dot(ray);
    const Eigen::Vector3d rest = offset - along * ray;
    result.per_frame_along_ray_mm.push_back(along);
    result.pelvis_mm += offset.norm();
    result.along_ray_bias_mm += along;
    result.along_ray_mm += std::abs(along);
    along_squares += along * along;
    result.across_ray_mm += std::hypot(rest.x(), rest.z());
    result.vertical_bias_mm += rest.y();
    result.pelvis_aligned_mm +=
        ShiftedMarkerError(truth.positions[f], estimate.positions[f], order, offset);
    result.depth_corrected_mm +=
        ShiftedMarkerError(truth.positions[f], estimate.positions[f], order, along * ray);
  }
  const double n = result.frames;
  for (double* mean :
       {&result.pelvis_mm, &result.along_ray_bias_mm, &result.along_ray_mm, &result.across_ray_mm,
        &result.vertical_bias_mm, &result.pelvis_aligned_mm, &result.depth_corrected_mm}) {
    *mean /= n;
  }
  result.along_ray_sd_mm = std::sqrt(
      std::max(0.0, along_squares / n - result.along_ray_bias_mm * result.along_ray_bias_mm));
  return result;
}

}  // namespace llctrack
