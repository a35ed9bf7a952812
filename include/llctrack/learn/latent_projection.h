// y -> g for poses the model was not trained on: the latent point whose
// reconstructed pose puts the body's 15 markers nearest to where the given
// pose puts them.
//
// Eq. 6 (LatentModel::Embed) maps y through the MFA responsibilities r_s(y).
// For a training pose those are sharp and right; for a pose of another
// person they are decided by whatever differs most in units of the noise
// model, which for a walk is the person's posture, not the gait phase:
// posture offsets between people cancel in the world but are large in units
// of the MFA's noise. Measuring the fit where
// it matters, on the body, is what a tracker does when it scores a latent
// point by the image of the posed body (docs/decisions/learn_latent_projection.md).
//
// Method: Levenberg-Marquardt on g (d' unknowns, 3 x 15 marker residuals,
// forward-difference Jacobian), started from the best of Eq. 6 and the
// cluster means. Hand-written rather than Ceres' Solver:
// docs/decisions/ceres_optimisers.md.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/latent_model.h"

namespace llctrack {

struct LatentProjectionOptions {
  // Levenberg-Marquardt iterations at most.
  int max_iterations = 30;
  // Stop when an iteration lowers the summed squared marker distance by less
  // than this fraction.
  double relative_tolerance = 1e-6;
  // Forward-difference step of the Jacobian, latent units (G has unit
  // covariance over the training frames, so this is 1e-4 standard deviations).
  double jacobian_step = 1e-4;
};

// g (d' values) for one pose state: state.y is the pose to project; its
// pelvis and heading place both bodies. `body` must be built on the pose
// parameterisation of `model`'s training (same Dims()).
Eigen::VectorXd ProjectToLatent(const LatentModel& model, const BodyModel& body,
                                const PoseState& state,
                                const LatentProjectionOptions& options = {});

// Every state, in parallel: states.size() x d'.
Eigen::MatrixXd ProjectToLatent(const LatentModel& model, const BodyModel& body,
                                const std::vector<PoseState>& states,
                                const LatentProjectionOptions& options = {});

}  // namespace llctrack
