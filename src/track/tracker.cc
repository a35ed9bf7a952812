#include "llctrack/track/tracker.h"

#include <cmath>
#include <limits>

#include "llctrack/util/error.h"

namespace llctrack {

Eigen::VectorXd EvaluateBatch(const BatchCost& cost, const Eigen::MatrixXd& states) {
  Eigen::VectorXd costs = cost(states);
  LLCTRACK_CHECK(costs.size() == states.cols())
      << "cost returned " << costs.size() << " values for " << states.cols() << " states";
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    if (std::isnan(costs[i])) costs[i] = std::numeric_limits<double>::infinity();
  }
  return costs;
}

void Tracker::RestoreState(const std::any& /*state*/) {
  LLCTRACK_CHECK(false) << method() << " does not restore a saved state";
}

}  // namespace llctrack
