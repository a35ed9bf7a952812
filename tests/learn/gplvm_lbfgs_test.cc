#include "learn/gplvm_lbfgs.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace llctrack {
namespace {

TEST(GplvmLbfgs, MinimisesRosenbrock) {
  // f = sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2, minimum 0 at all ones.
  const internal::SmoothObjective rosenbrock = [](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    double f = 0;
    if (g) *g = Eigen::VectorXd::Zero(x.size());
    for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
      const double u = x[i + 1] - x[i] * x[i], v = 1 - x[i];
      f += 100 * u * u + v * v;
      if (g) {
        (*g)[i] += -400 * u * x[i] - 2 * v;
        (*g)[i + 1] += 200 * u;
      }
    }
    return f;
  };
  for (const int n : {2, 10}) {
    Eigen::VectorXd x = Eigen::VectorXd::Constant(n, -1.2);
    x[n - 1] = 1;
    internal::LbfgsOptions options;
    options.max_iterations = 500;
    const internal::LbfgsResult result = internal::MinimizeLbfgs(rosenbrock, options, &x);
    EXPECT_TRUE(result.converged) << result.message;
    EXPECT_LT((x - Eigen::VectorXd::Ones(n)).norm(), 1e-5) << "n = " << n;
    EXPECT_LT(result.final_value, 1e-10);
    EXPECT_GT(result.initial_value, result.final_value);
  }
}

TEST(GplvmLbfgs, BacktracksOutOfUndefinedRegion) {
  // f = (x - 2)^2 - ln(1 - x^2), +inf outside (-1, 1): the first unit step
  // from 0 lands at x = 1, where f is undefined.
  const internal::SmoothObjective barrier = [](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    const double s = 1 - x[0] * x[0];
    if (!(s > 0)) return std::numeric_limits<double>::infinity();
    if (g) *g = Eigen::VectorXd::Constant(1, 2 * (x[0] - 2) + 2 * x[0] / s);
    return (x[0] - 2) * (x[0] - 2) - std::log(s);
  };
  // Independent answer: bisection on f'(x) = 0 over (0, 1).
  double lo = 0, hi = 1 - 1e-12;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((2 * (mid - 2) + 2 * mid / (1 - mid * mid)) < 0 ? lo : hi) = mid;
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  internal::MinimizeLbfgs(barrier, internal::LbfgsOptions{}, &x);
  EXPECT_NEAR(x[0], lo, 1e-7);
}

}  // namespace
}  // namespace llctrack
