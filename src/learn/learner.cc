#include "llctrack/learn/learner.h"

#include <chrono>
#include <cmath>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool LearnOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  std::string problem;
  if (!mfa.Check(&problem)) return fail("mfa: ", problem);
  if (!lle.Check(&problem)) return fail("lle: ", problem);
  if (!llc.Check(&problem)) return fail("llc: ", problem);
  return true;
}

LatentModel LearnLatentModel(const Eigen::MatrixXd& poses, const LearnOptions& options,
                             LearnSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string problem;
  if (!options.Check(&problem)) throw Error("learning options: " + problem);
  if (poses.rows() == 0 || poses.cols() == 0) throw Error("learning: no training poses");
  if (!poses.allFinite())
    throw Error("learning: the training poses contain NaN or infinite values");

  PoseScaling scaling =
      options.standardize ? PoseScaling::Standardizing(poses) : PoseScaling::Identity(poses.cols());
  const Eigen::MatrixXd scaled = scaling.Apply(poses);
  LearnSummary local;
  LearnSummary& out = summary ? *summary : local;
  out = LearnSummary();
  out.rows = static_cast<int>(poses.rows());
  out.dim = static_cast<int>(poses.cols());

  // Algorithm 1: LLE weights from Y, the MFA, its posterior on Y (r_ns, z_ns),
  // then the coordination.
  const auto weights = ComputeLleWeights(scaled, options.lle);
  Mfa mfa = FitMfa(scaled, options.mfa, &out.mfa);
  const MfaPosterior posterior = mfa.Posterior(scaled);
  const Coordination coordination = CoordinateMfa(posterior, weights, options.llc, &out.llc);
  LatentModel model =
      LatentModel::FromCoordination(scaling, std::move(mfa), posterior, coordination);

  // log p(y) = log p(x) - sum_i log scale_i for x = (y - c) ./ scale.
  out.loglik_per_row = posterior.log_likelihood.mean() - scaling.scale.array().log().sum();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return model;
}

}  // namespace llctrack
