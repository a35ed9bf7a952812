#include "llctrack/track/mht_ray_search.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "llctrack/track/mht.h"
#include "llctrack/util/check_failure.h"
#include "track/mht_samples.h"

namespace llctrack {

bool MhtRaySearchOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "mht: ");
  if (modes < 1) return fail("ray_search modes must be >= 1 (got ", modes, ")");
  if (steps < 1) return fail("ray_search steps must be >= 1 (got ", steps, ")");
  if (samples_per_offset < 1) {
    return fail("ray_search samples_per_offset must be >= 1 (got ", samples_per_offset, ")");
  }
  if (!(step_mm > 0 && std::isfinite(step_mm))) {
    return fail("ray_search step_mm must be > 0 (got ", step_mm, ")");
  }
  if (!(ray_sd_mm > 0 && std::isfinite(ray_sd_mm))) {
    return fail("ray_search ray_sd_mm must be > 0 (got ", ray_sd_mm, ")");
  }
  return true;
}

Eigen::Vector3d HorizontalRay(const Eigen::Vector3d& camera_center_mm,
                              const Eigen::Vector3d& pelvis_mm) {
  constexpr double kMinHorizontalMm = 1.0;
  Eigen::Vector3d ray = pelvis_mm - camera_center_mm;
  ray.y() = 0;
  const double length = ray.norm();
  return length > kMinHorizontalMm ? Eigen::Vector3d(ray / length) : Eigen::Vector3d::Zero();
}

std::vector<double> RayOffsetsMm(const MhtRaySearchOptions& options) {
  std::vector<double> offsets;
  for (int k = 1; k <= options.steps; ++k) {
    offsets.push_back(k * options.step_mm);
    offsets.push_back(-k * options.step_mm);
  }
  return offsets;
}

double PelvisStepSquared(const Eigen::Vector3d& step_mm, const Eigen::Vector3d& ray,
                         double across_var, double along_var) {
  const double along = step_mm.dot(ray);
  const double across_squared = std::max(0.0, step_mm.squaredNorm() - along * along);
  return across_squared / across_var + along * along / along_var;
}

double MhtTracker::PelvisPriorSquared(int mode_index, const Eigen::Vector3d& step_mm) const {
  const double pelvis_var = std::max(options_.pelvis_sd_mm * options_.pelvis_sd_mm, 1e-12);
  if (!options_.ray_search.enabled || !camera_center_mm_) {
    return step_mm.squaredNorm() / pelvis_var;
  }
  const Eigen::Vector3d ray =
      HorizontalRay(*camera_center_mm_, modes_[mode_index].state.segment<3>(kStatePelvisRow));
  const double sd = options_.ray_search.ray_sd_mm;
  return PelvisStepSquared(step_mm, ray, pelvis_var, sd * sd);
}

// Each searched mode's predicted state moved by every offset, then seeds
// around each moved state (SampleAround at the seeds' spread, the pelvis
// around the moved one): the mode's prediction is where the along-ray error
// sits, so the moves start there.
void MhtTracker::AppendRaySeeds(Eigen::MatrixXd* batch, std::vector<int>* owner,
                                std::mt19937_64& rng) const {
  const MhtRaySearchOptions& search = options_.ray_search;
  if (!search.enabled || !camera_center_mm_) return;
  std::vector<int> order(modes_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return modes_[a].weight > modes_[b].weight; });
  order.resize(std::min<size_t>(order.size(), static_cast<size_t>(search.modes)));
  const std::vector<double> offsets = RayOffsetsMm(search);
  for (int m : order) {
    const Eigen::VectorXd& predicted = modes_[m].state;
    const Eigen::Vector3d ray =
        HorizontalRay(*camera_center_mm_, predicted.segment<3>(kStatePelvisRow));
    if (ray.isZero()) continue;
    for (double offset : offsets) {
      Eigen::VectorXd moved = predicted;
      moved.segment<3>(kStatePelvisRow) += offset * ray;
      mht_internal::AppendColumns(moved, batch);
      if (search.samples_per_offset > 1) {
        mht_internal::AppendColumns(
            SampleAround(m, moved, 1.0, search.samples_per_offset - 1, false, rng), batch);
      }
      owner->insert(owner->end(), search.samples_per_offset, m);
    }
  }
}

}  // namespace llctrack
