#include "llctrack/learn/latent_projection.h"

#include <tbb/parallel_for.h>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using MarkerVector = Eigen::Matrix<double, 3 * kNumMarkers, 1>;

MarkerVector MarkerCoordinates(const BodyModel& body, const PoseState& state) {
  Markers markers;
  body.Pose(state, nullptr, &markers);
  MarkerVector coordinates;
  for (int m = 0; m < kNumMarkers; ++m) coordinates.segment<3>(3 * m) = markers.positions_mm[m];
  return coordinates;
}

// Marker residuals of latent points against fixed target markers.
class MarkerResidual {
 public:
  MarkerResidual(const LatentModel& model, const BodyModel& body, const PoseState& target)
      : model_(model), body_(body), state_(target), target_(MarkerCoordinates(body, target)) {}

  MarkerVector operator()(const Eigen::VectorXd& latent) {
    state_.y = model_.Reconstruct(latent.transpose()).row(0).transpose();
    return MarkerCoordinates(body_, state_) - target_;
  }

 private:
  const LatentModel& model_;
  const BodyModel& body_;
  PoseState state_;  // the target's pelvis and heading; y is overwritten
  MarkerVector target_;
};

Eigen::VectorXd BestStart(const LatentModel& model, const PoseState& state,
                          MarkerResidual& residual) {
  Eigen::VectorXd best = model.Embed(state.y.transpose()).row(0).transpose();
  double best_cost = residual(best).squaredNorm();
  for (const LatentCluster& cluster : model.clusters()) {
    const double cost = residual(cluster.mean).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = cluster.mean;
    }
  }
  return best;
}

Eigen::MatrixXd Jacobian(MarkerResidual& residual, const Eigen::VectorXd& latent,
                         const MarkerVector& at_latent, double step) {
  Eigen::MatrixXd jacobian(at_latent.size(), latent.size());
  for (Eigen::Index k = 0; k < latent.size(); ++k) {
    Eigen::VectorXd shifted = latent;
    shifted[k] += step;
    jacobian.col(k) = (residual(shifted) - at_latent) / step;
  }
  return jacobian;
}

}  // namespace

Eigen::VectorXd ProjectToLatent(const LatentModel& model, const BodyModel& body,
                                const PoseState& state, const LatentProjectionOptions& options) {
  LLCTRACK_CHECK(state.y.size() == model.dim());
  MarkerResidual residual(model, body, state);
  Eigen::VectorXd latent = BestStart(model, state, residual);
  MarkerVector r = residual(latent);
  double cost = r.squaredNorm();
  double damping = 1e-3;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    const Eigen::MatrixXd jacobian = Jacobian(residual, latent, r, options.jacobian_step);
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    bool improved = false;
    double previous_cost = cost;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() *= 1.0 + damping;
      damped.diagonal().array() += 1e-12;
      const Eigen::VectorXd candidate = latent - damped.ldlt().solve(gradient);
      const MarkerVector candidate_r = residual(candidate);
      if (candidate_r.allFinite() && candidate_r.squaredNorm() < cost) {
        latent = candidate;
        r = candidate_r;
        cost = r.squaredNorm();
        damping *= 0.3;
        improved = true;
      } else {
        damping *= 10.0;
      }
    }
    if (!improved || previous_cost - cost < options.relative_tolerance * previous_cost) break;
  }
  return latent;
}

Eigen::MatrixXd ProjectToLatent(const LatentModel& model, const BodyModel& body,
                                const std::vector<PoseState>& states,
                                const LatentProjectionOptions& options) {
  Eigen::MatrixXd latent(states.size(), model.latent_dim());
  tbb::parallel_for(size_t{0}, states.size(), [&](size_t n) {
    latent.row(n) = ProjectToLatent(model, body, states[n], options).transpose();
  });
  return latent;
}

}  // namespace llctrack
