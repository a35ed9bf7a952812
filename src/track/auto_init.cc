#include "llctrack/track/auto_init.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "llctrack/track/sampling.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "track/projected_box.h"

namespace llctrack {
namespace {

using track_internal::PixelBox;
using track_internal::ProjectedBox;
using track_internal::ViewingRay;

constexpr double kPi = 3.14159265358979323846;
// Depths (mm) searched along the viewing ray.
constexpr double kNearestDepthMm = 300.0;
constexpr double kFarthestDepthMm = 60000.0;

// Depth along `ray` at which the body's projected height equals `height_px`.
double DepthForHeight(const Camera& camera, const BodyModel& body, PoseState pose,
                      const Eigen::Vector3d& ray, double height_px) {
  const Eigen::Vector3d center = camera.CenterInWorld();
  BodyGeometry geometry;
  auto projected_height = [&](double depth) {
    pose.pelvis_mm = center + depth * ray;
    body.Pose(pose, &geometry, nullptr);
    const PixelBox box = ProjectedBox(camera, geometry);
    return box.valid ? box.Height() : std::numeric_limits<double>::infinity();
  };
  double near = kNearestDepthMm, far = kFarthestDepthMm;
  if (projected_height(far) >= height_px) return far;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double middle = std::sqrt(near * far);  // depth is a scale: bisect its log
    if (projected_height(middle) > height_px) {
      near = middle;
    } else {
      far = middle;
    }
  }
  return std::sqrt(near * far);
}

// A frame-0 search: nothing moves between the MHT's "frames".
GlobalDynamics StaticDynamics() {
  return GlobalDynamics(std::array<Ar1Component, GlobalDynamics::kMotionDims>{}, 1.0);
}

}  // namespace

bool AutoInitOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (headings < 1) return fail("auto init: headings must be >= 1");
  if (keep < 1) return fail("auto init: keep must be >= 1");
  if (refine_rounds < 0) return fail("auto init: refine_rounds must be >= 0");
  if (!(pelvis_sd_mm >= 0) || !(heading_sd_rad >= 0)) {
    return fail("auto init: pelvis_sd_mm and heading_sd_rad must be >= 0");
  }
  if (!(shrink > 0 && shrink <= 1)) return fail("auto init: shrink must be in (0, 1]");
  return true;
}

Eigen::Vector3d PelvisFromSilhouette(const Observation& observation, const BodyModel& body,
                                     const PoseState& pose) {
  if (observation.silhouette_area_px == 0) {
    throw Error("auto init: the first frame's silhouette is empty (no person to place)");
  }
  // The frame-resolution box when measured, else the likelihood
  // silhouette's (both in cv::Rect's convention: pixel i spans [i, i + 1]).
  const cv::Rect2d rect = observation.frame_box_px
                              ? *observation.frame_box_px
                              : cv::Rect2d(cv::boundingRect(observation.silhouette));
  // Pixel centres run from rect.y to rect.y + height - 1; the pixels' area
  // spans half a pixel more on each side.
  const Eigen::Vector2d box_center(rect.x + 0.5 * (rect.width - 1),
                                   rect.y + 0.5 * (rect.height - 1));
  const double box_height = rect.height;
  const Camera& camera = observation.camera;
  Eigen::Vector2d aim = box_center;
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  BodyGeometry geometry;
  PoseState placed = pose;
  // The pelvis is not the box's centre: aim the ray, place, measure the
  // projected box's offset, re-aim. Three rounds settle it to a pixel.
  for (int round = 0; round < 4; ++round) {
    const Eigen::Vector3d ray = ViewingRay(camera, aim);
    const double depth = DepthForHeight(camera, body, pose, ray, box_height);
    pelvis = camera.CenterInWorld() + depth * ray;
    placed.pelvis_mm = pelvis;
    body.Pose(placed, &geometry, nullptr);
    const PixelBox box = ProjectedBox(camera, geometry);
    if (!box.valid) break;
    aim += box_center - box.Center();
  }
  return pelvis;
}

PoseState AutoInitialize(const Observation& observation, const BodyModel& body,
                         const LatentModel& latent, HypothesisCost* cost,
                         const AutoInitOptions& options, const MhtOptions& mht,
                         std::mt19937_64& rng, AutoInitReport* report) {
  return cost->ToPoseState(
      AutoInitializeState(observation, body, latent, cost, options, mht, rng, report));
}

Eigen::VectorXd AutoInitializeState(const Observation& observation, const BodyModel& body,
                                    const LatentModel& latent, HypothesisCost* cost,
                                    const AutoInitOptions& options, const MhtOptions& mht,
                                    std::mt19937_64& rng, AutoInitReport* report) {
  std::string error;
  if (!options.Check(&error) || !mht.Check(&error)) throw Error(error);
  const int clusters = static_cast<int>(latent.clusters().size());
  const int dims = latent.latent_dim();
  // Step 1: every cluster centre at every heading, pelvis from the silhouette.
  Eigen::MatrixXd centres(clusters, dims);
  for (int s = 0; s < clusters; ++s) centres.row(s) = latent.clusters()[s].mean.transpose();
  const Eigen::MatrixXd centre_poses = latent.Reconstruct(centres);
  Eigen::MatrixXd candidates(StateDims(dims), clusters * options.headings);
  // The placements are independent: each column on whichever thread.
  tbb::parallel_for(0, clusters * options.headings, [&](int column) {
    const int s = column / options.headings, h = column % options.headings;
    PoseState pose;
    pose.heading_rad = -kPi + 2.0 * kPi * h / options.headings;
    pose.y = centre_poses.row(s).transpose();
    candidates.col(column).segment<3>(kStatePelvisRow) =
        PelvisFromSilhouette(observation, body, pose);
    candidates(kStateHeadingRow, column) = pose.heading_rad;
    candidates.col(column).tail(dims) = centres.row(s).transpose();
  });
  const Eigen::VectorXd costs = EvaluateBatch(cost->For(observation), candidates);
  std::vector<Eigen::VectorXd> kept;
  for (int index : LowestCostIndices(costs, options.keep)) kept.push_back(candidates.col(index));
  std::vector<double> rounds;
  // Step 2: MHT refinement with shrinking global spreads.
  double scale = 1.0;
  for (int round = 0; round < options.refine_rounds; ++round) {
    MhtOptions refine = mht;
    refine.modes = static_cast<int>(kept.size());
    refine.pelvis_sd_mm = options.pelvis_sd_mm * scale;
    refine.heading_sd_rad = options.heading_sd_rad * scale;
    MhtTracker tracker(refine, latent.clusters(), StaticDynamics());
    tracker.InitializeModes(kept);
    const FrameEstimate estimate = tracker.Update(cost->For(observation), rng);
    std::vector<std::pair<double, Eigen::VectorXd>> ranked;
    for (const MhtMode& mode : tracker.modes()) {
      if (mode.evaluated) ranked.emplace_back(mode.cost, mode.state);
    }
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    if (ranked.empty() || ranked.front().first > estimate.cost) {
      ranked.insert(ranked.begin(), {estimate.cost, estimate.state});
    }
    kept.clear();
    for (const auto& item : ranked) {
      if (static_cast<int>(kept.size()) < options.keep) kept.push_back(item.second);
    }
    rounds.push_back(ranked.front().first);
    scale *= options.shrink;
  }
  if (report) {
    report->candidates = static_cast<int>(candidates.cols());
    report->best_candidate_cost = costs.minCoeff();
    report->refined_costs = std::move(rounds);
  }
  return kept.front();
}

}  // namespace llctrack
