// A toy tracking problem with a known optimum, for testing the trackers
// without a renderer: the cost of a hypothesis is a quadratic bowl around a
// moving target state, cost = 0.5 sum_i ((x_i - target_i) / scale_i)^2, so with
// temperature 1 the "likelihood" is an exact Gaussian around the target.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/learn/latent_model.h"
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/tracker.h"

namespace llctrack::testing {

struct ToyProblem {
  std::vector<Eigen::VectorXd> targets;  // one state per frame
  Eigen::VectorXd scale;                 // per state row
  int evaluations = 0;                   // hypotheses scored so far
  int batches = 0;                       // calls of the cost

  BatchCost CostAt(int frame) {
    return [this, frame](const Eigen::MatrixXd& states) {
      ++batches;
      evaluations += static_cast<int>(states.cols());
      const Eigen::MatrixXd d =
          (states.colwise() - targets[frame]).array().colwise() / scale.array();
      return Eigen::VectorXd(0.5 * d.colwise().squaredNorm().transpose());
    };
  }
};

// `count` unit-covariance latent clusters of equal weight on the first axis
// of a 2-D latent space, 4 apart, the first at the origin.
inline std::vector<LatentCluster> ToyClustersOnALine(int count) {
  std::vector<LatentCluster> clusters(count);
  for (int s = 0; s < count; ++s) {
    clusters[s].mean = Eigen::Vector2d(4.0 * s, 0.0);
    clusters[s].covariance = Eigen::Matrix2d::Identity();
    clusters[s].weight = 1.0 / count;
  }
  return clusters;
}

inline std::vector<LatentCluster> TwoToyClusters() { return ToyClustersOnALine(2); }

// Walker dynamics: forward (+z heading frame) 1300 mm/s, a slight turn.
inline GlobalDynamics ToyWalkerDynamics(double interval_s) {
  std::array<Ar1Component, 4> c;
  c[0] = {0.0, 0.5, 30.0};
  c[1] = {0.0, 0.5, 30.0};
  c[2] = {1300.0, 0.9, 60.0};
  c[3] = {0.1, 0.9, 0.02};
  return GlobalDynamics(c, interval_s);
}

// Targets whose pelvis/heading follow `dynamics` (mean motion, no noise) and
// whose pose coordinates are given per frame.
inline std::vector<Eigen::VectorXd> WalkerTargets(const GlobalDynamics& dynamics,
                                                  const std::vector<Eigen::VectorXd>& poses) {
  std::vector<Eigen::VectorXd> targets;
  Eigen::MatrixXd state = Eigen::VectorXd::Zero(StateDims(static_cast<int>(poses[0].size())));
  state(1, 0) = 950;
  Eigen::MatrixXd motion = dynamics.MeanMotion();
  std::mt19937_64 unused(0);
  for (const Eigen::VectorXd& pose : poses) {
    state.col(0).tail(pose.size()) = pose;
    targets.push_back(state.col(0));
    dynamics.Propagate(0.0, unused, &state, &motion);
  }
  return targets;
}

// The toy problem of a walker with ToyWalkerDynamics at 30 frames/s whose
// pose follows `poses` (2-D), the state's scale that of the MHT tests.
inline ToyProblem ToyWalkerProblem(const std::vector<Eigen::VectorXd>& poses) {
  ToyProblem problem;
  problem.targets = WalkerTargets(ToyWalkerDynamics(1.0 / 30), poses);
  problem.scale = Eigen::VectorXd(StateDims(2));
  problem.scale << 15, 15, 15, 0.04, 0.1, 0.1;
  return problem;
}

}  // namespace llctrack::testing
