// Algorithm 1 of the paper: learning the globally coordinated latent space
// of a motion from its poses (N x D): LLE weights (learn/lle.h), a mixture of
// factor analyzers (learn/mfa.h), their global coordination (learn/llc.h),
// and the latent clusters and mappings (learn/latent_model.h).
#pragma once

#include <Eigen/Core>
#include <string>

#include "llctrack/learn/latent_model.h"
#include "llctrack/learn/llc.h"
#include "llctrack/learn/lle.h"
#include "llctrack/learn/mfa.h"

namespace llctrack {

struct LearnOptions {
  MfaOptions mfa;
  LleOptions lle;
  LlcOptions llc;
  // Standardise every pose coordinate to zero mean and unit variance before
  // learning (the scaling is part of the model). The MFA itself does not
  // care (a diagonal rescaling maps its maximum-likelihood fit onto the
  // other), but Euclidean distances do: the LLE neighbours and the k-means
  // initialisation. Off by default: joint angles share one unit (radians),
  // and their raw distances weight a joint by how much it moves, which is
  // what the marker error sees, whereas unit variance inflates the jitter of
  // nearly fixed joints to the size of the leg swing
  // (docs/decisions/learn_no_standardization.md).
  bool standardize = false;

  bool Check(std::string* error) const;
};

struct LearnSummary {
  int rows = 0;  // N
  int dim = 0;   // D
  MfaSummary mfa;
  LlcSummary llc;
  // Mean log p(y_n) of the training poses under the MFA, in the units of the
  // given poses (the scaling's Jacobian is accounted for).
  double loglik_per_row = 0;
  double seconds = 0;  // wall-clock time of the whole learning
};

// Learns the latent model of `poses` (N x D, one pose per row). Throws
// llctrack::Error for invalid options or data (non-finite values, too few
// rows for the options).
LatentModel LearnLatentModel(const Eigen::MatrixXd& poses, const LearnOptions& options,
                             LearnSummary* summary = nullptr);

}  // namespace llctrack
