#include "llctrack/track/hypothesis_cost.h"

#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {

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

std::vector<PoseState> HypothesisCost::ToPoseStates(const Eigen::MatrixXd& states) const {
  LLCTRACK_CHECK(states.rows() == state_dims());
  const Eigen::MatrixXd y = decoder_.Decode(states.bottomRows(decoder_.coordinate_dims()));
  std::vector<PoseState> poses(states.cols());
  for (Eigen::Index k = 0; k < states.cols(); ++k) {
    poses[k].pelvis_mm = states.col(k).segment<3>(kStatePelvisRow);
    poses[k].heading_rad = states(kStateHeadingRow, k);
    poses[k].y = y.col(k);
  }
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
  const std::vector<PoseState> poses = ToPoseStates(states);
  body_.Pose(poses, &geometries_, nullptr);
  likelihood_->Score(observation, geometries_, &terms_);
  LLCTRACK_CHECK(terms_.size() == poses.size());
  Eigen::VectorXd costs(static_cast<Eigen::Index>(terms_.size()));
  for (size_t k = 0; k < terms_.size(); ++k) costs[static_cast<Eigen::Index>(k)] = terms_[k].total;
  evaluations_ += static_cast<long long>(poses.size());
  return costs;
}

BatchCost HypothesisCost::For(const Observation& observation) {
  return [this, &observation](const Eigen::MatrixXd& states) {
    return Evaluate(observation, states);
  };
}

}  // namespace llctrack
