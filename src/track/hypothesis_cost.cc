#include "llctrack/track/hypothesis_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool PersonBoxTermOptions::Check(std::string* error) const {
  const CheckFailure fail(error, "track: ");
  if (!(weight >= 0 && std::isfinite(weight))) {
    return fail("person box term weight must be >= 0 (got ", weight, ")");
  }
  if (!(half_width > 0 && std::isfinite(half_width))) {
    return fail("person box term half_width must be > 0 (got ", half_width, ")");
  }
  if (!(half_height > 0 && std::isfinite(half_height))) {
    return fail("person box term half_height must be > 0 (got ", half_height, ")");
  }
  return true;
}

double PersonBoxTermOptions::Cost(const Eigen::Vector2d& pelvis_px,
                                  const cv::Rect2d& box_px) const {
  if (weight == 0 || !(box_px.height > 0) || !pelvis_px.allFinite()) return 0.0;
  const double dx =
      (pelvis_px.x() - (box_px.x + 0.5 * box_px.width)) / (half_width * box_px.height);
  const double dy =
      (pelvis_px.y() - (box_px.y + 0.5 * box_px.height)) / (half_height * box_px.height);
  const double outside = std::max(0.0, std::sqrt(dx * dx + dy * dy) - 1.0);
  return weight * outside * outside;
}

HypothesisCost::HypothesisCost(const BodyModel& body, const PoseDecoder& decoder,
                               Likelihood* likelihood)
    : body_(body), decoder_(decoder), likelihood_(likelihood) {
  LLCTRACK_CHECK(likelihood_ != nullptr);
  if (decoder_.pose_dims() != body_.pose_parameterization().Dims()) {
    throw Error("track: the pose model has " + std::to_string(decoder_.pose_dims()) +
                " joint angles, the body model's pose vector " +
                std::to_string(body_.pose_parameterization().Dims()));
  }
}

double HypothesisCost::LowestPoint(const BodyGeometry& geometry) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const TaperedCylinder& part : geometry.parts) {
    const Eigen::Vector3d axis = part.end_mm - part.start_mm;
    const double length = axis.norm();
    // A cap circle of radius r around an axis with vertical component a_y
    // reaches r sqrt(1 - a_y^2) below its centre.
    const double vertical = length > 0 ? axis.y() / length : 0.0;
    const double horizontal = std::sqrt(std::max(0.0, 1.0 - vertical * vertical));
    lowest = std::min({lowest, part.start_mm.y() - part.start_radius_mm * horizontal,
                       part.end_mm.y() - part.end_radius_mm * horizontal});
  }
  return lowest;
}

void HypothesisCost::Pose(const Eigen::MatrixXd& states, std::vector<PoseState>* poses,
                          std::vector<BodyGeometry>* geometries) const {
  LLCTRACK_CHECK(states.rows() == state_dims());
  const Eigen::MatrixXd y = decoder_.Decode(states.bottomRows(decoder_.coordinate_dims()));
  poses->resize(states.cols());
  for (Eigen::Index k = 0; k < states.cols(); ++k) {
    (*poses)[k].pelvis_mm = states.col(k).segment<3>(kStatePelvisRow);
    (*poses)[k].heading_rad = states(kStateHeadingRow, k);
    (*poses)[k].y = y.col(k);
  }
  if (!ground_y_mm_) {
    if (geometries) body_.Pose(*poses, geometries, nullptr);
    return;
  }
  // The lift needs the bodies even when the caller does not.
  std::vector<BodyGeometry> local;
  if (!geometries) geometries = &local;
  body_.Pose(*poses, geometries, nullptr);
  for (size_t k = 0; k < poses->size(); ++k) {
    BodyGeometry& geometry = (*geometries)[k];
    const double lift = *ground_y_mm_ - LowestPoint(geometry);
    (*poses)[k].pelvis_mm.y() += lift;
    for (TaperedCylinder& part : geometry.parts) {
      part.start_mm.y() += lift;
      part.end_mm.y() += lift;
    }
  }
}

std::vector<PoseState> HypothesisCost::ToPoseStates(const Eigen::MatrixXd& states) const {
  std::vector<PoseState> poses;
  Pose(states, &poses, nullptr);
  return poses;
}

PoseState HypothesisCost::ToPoseState(const Eigen::VectorXd& state) const {
  return ToPoseStates(state).front();
}

Eigen::VectorXd HypothesisCost::ToTrackerState(const PoseState& pose) const {
  Eigen::VectorXd state(state_dims());
  state.segment<3>(kStatePelvisRow) = pose.pelvis_mm;
  state[kStateHeadingRow] = pose.heading_rad;
  state.tail(decoder_.coordinate_dims()) = decoder_.Encode(pose.y);
  return state;
}

Eigen::VectorXd HypothesisCost::Evaluate(const Observation& observation,
                                         const Eigen::MatrixXd& states) {
  Pose(states, &poses_, &geometries_);
  const std::vector<PoseState>& poses = poses_;
  likelihood_->Score(observation, geometries_, &terms_);
  LLCTRACK_CHECK(terms_.size() == poses.size());
  Eigen::VectorXd costs(static_cast<Eigen::Index>(terms_.size()));
  for (size_t k = 0; k < terms_.size(); ++k) costs[static_cast<Eigen::Index>(k)] = terms_[k].total;
  if (observation.person_box_px && person_box_.weight > 0) {
    const Eigen::Isometry3d cam_from_world = observation.camera.CamFromWorld();
    for (size_t k = 0; k < poses.size(); ++k) {
      const Eigen::Vector3d& pelvis = poses[k].pelvis_mm;
      if ((cam_from_world * pelvis).z() <= 0) continue;  // behind: the likelihood sees nothing
      costs[static_cast<Eigen::Index>(k)] +=
          person_box_.Cost(observation.camera.Project(pelvis), *observation.person_box_px);
    }
  }
  evaluations_ += static_cast<long long>(poses.size());
  return costs;
}

BatchCost HypothesisCost::For(const Observation& observation) {
  return
      [this, &observation](const Eigen::MatrixXd& states) { return Evaluate(observation, states); };
}

}  // namespace llctrack
