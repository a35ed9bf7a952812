#include "learn/gplvm_lbfgs.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <utility>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack::internal {
namespace {

// One point on the search line x + alpha * direction.
struct Trial {
  double alpha = 0;
  double value = 0;
  double slope = 0;  // d f(x + alpha d) / d alpha
  Eigen::VectorXd x;
  Eigen::VectorXd gradient;

  bool finite() const { return std::isfinite(value) && std::isfinite(slope); }
};

// Minimiser of the cubic through (a, fa, ga) and (b, fb, gb) (Nocedal & Wright
// Eq. 3.59), kept at least 10% of the interval away from both ends; bisection
// when the cubic has no minimiser or an end is undefined.
double InterpolateStep(const Trial& a, const Trial& b) {
  const double low = std::min(a.alpha, b.alpha);
  const double high = std::max(a.alpha, b.alpha);
  const double midpoint = 0.5 * (low + high);
  if (!a.finite() || !b.finite()) return midpoint;
  const double d1 = a.slope + b.slope - 3 * (a.value - b.value) / (a.alpha - b.alpha);
  const double discriminant = d1 * d1 - a.slope * b.slope;
  if (!(discriminant >= 0)) return midpoint;
  const double d2 = std::copysign(std::sqrt(discriminant), b.alpha - a.alpha);
  const double denominator = b.slope - a.slope + 2 * d2;
  if (denominator == 0) return midpoint;
  const double step = b.alpha - (b.alpha - a.alpha) * (b.slope + d2 - d1) / denominator;
  if (!std::isfinite(step)) return midpoint;
  const double margin = 0.1 * (high - low);
  return std::clamp(step, low + margin, high - margin);
}

class StrongWolfeSearch {
 public:
  StrongWolfeSearch(const SmoothObjective& objective, const LbfgsOptions& options,
                    const Eigen::VectorXd& x, double value, const Eigen::VectorXd& direction,
                    double slope, int* evaluations)
      : objective_(objective),
        options_(options),
        x_(x),
        direction_(direction),
        evaluations_(evaluations) {
    origin_.value = value;
    origin_.slope = slope;
  }

  // Alg. 3.5: a step satisfying the strong Wolfe conditions, or failing that
  // the lowest point found that satisfies sufficient decrease; false when no
  // step decreases f enough.
  bool Search(double initial_step, Trial* accepted) {
    Trial previous = origin_;
    double alpha = initial_step;
    for (int i = 0; used_ < options_.max_line_search_evaluations; ++i) {
      Trial trial = Evaluate(alpha);
      if (!trial.finite() || !SufficientDecrease(trial) ||
          (i > 0 && trial.value >= previous.value)) {
        return Zoom(std::move(previous), std::move(trial), accepted);
      }
      if (Curvature(trial)) {
        *accepted = std::move(trial);
        return true;
      }
      if (trial.slope >= 0) return Zoom(std::move(trial), std::move(previous), accepted);
      previous = std::move(trial);
      alpha *= 2;
    }
    return Fallback(previous, accepted);
  }

 private:
  Trial Evaluate(double alpha) {
    ++used_;
    ++*evaluations_;
    Trial trial;
    trial.alpha = alpha;
    trial.x = x_ + alpha * direction_;
    trial.value = objective_(trial.x, &trial.gradient);
    trial.slope = std::isfinite(trial.value) ? trial.gradient.dot(direction_)
                                             : std::numeric_limits<double>::quiet_NaN();
    return trial;
  }

  bool SufficientDecrease(const Trial& trial) const {
    return trial.value <= origin_.value + options_.wolfe_c1 * trial.alpha * origin_.slope;
  }
  bool Curvature(const Trial& trial) const {
    return std::abs(trial.slope) <= -options_.wolfe_c2 * origin_.slope;
  }

  // Alg. 3.6: `low` satisfies sufficient decrease and is the lowest so far;
  // the minimiser lies between `low` and `high`.
  bool Zoom(Trial low, Trial high, Trial* accepted) {
    while (used_ < options_.max_line_search_evaluations) {
      const double width = std::abs(high.alpha - low.alpha);
      if (width <= std::numeric_limits<double>::epsilon() * std::max(low.alpha, high.alpha)) break;
      Trial trial = Evaluate(InterpolateStep(low, high));
      if (!trial.finite() || !SufficientDecrease(trial) || trial.value >= low.value) {
        high = std::move(trial);
        continue;
      }
      if (Curvature(trial)) {
        *accepted = std::move(trial);
        return true;
      }
      if (trial.slope * (high.alpha - low.alpha) >= 0) high = std::move(low);
      low = std::move(trial);
    }
    return Fallback(low, accepted);
  }

  bool Fallback(const Trial& best, Trial* accepted) const {
    if (best.alpha <= 0 || !(best.value < origin_.value)) return false;
    *accepted = best;
    return true;
  }

  const SmoothObjective& objective_;
  const LbfgsOptions& options_;
  const Eigen::VectorXd& x_;
  const Eigen::VectorXd& direction_;
  Trial origin_;
  int used_ = 0;
  int* evaluations_;
};

struct CorrectionPair {
  Eigen::VectorXd s;  // x_{k+1} - x_k
  Eigen::VectorXd y;  // g_{k+1} - g_k
  double rho;         // 1 / (y . s)
};

// Alg. 7.4: -H_k g with H_k the L-BFGS inverse Hessian approximation, scaled
// by gamma = s.y / y.y of the newest pair (Eq. 7.20).
Eigen::VectorXd LbfgsDirection(const std::deque<CorrectionPair>& pairs,
                               const Eigen::VectorXd& gradient) {
  Eigen::VectorXd q = gradient;
  std::vector<double> a(pairs.size());
  for (size_t i = pairs.size(); i-- > 0;) {
    a[i] = pairs[i].rho * pairs[i].s.dot(q);
    q -= a[i] * pairs[i].y;
  }
  if (!pairs.empty()) q *= pairs.back().s.dot(pairs.back().y) / pairs.back().y.squaredNorm();
  for (size_t i = 0; i < pairs.size(); ++i) {
    const double b = pairs[i].rho * pairs[i].y.dot(q);
    q += (a[i] - b) * pairs[i].s;
  }
  return -q;
}

}  // namespace

bool LbfgsOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (max_iterations < 0) return fail("max_iterations must be >= 0 (got ", max_iterations, ")");
  if (memory < 1) return fail("memory must be >= 1 (got ", memory, ")");
  if (!(gradient_tolerance >= 0)) return fail("gradient_tolerance must be >= 0");
  if (!(function_tolerance >= 0)) return fail("function_tolerance must be >= 0");
  if (max_line_search_evaluations < 2) return fail("max_line_search_evaluations must be >= 2");
  if (!(0 < wolfe_c1 && wolfe_c1 < wolfe_c2 && wolfe_c2 < 1))
    return fail("Wolfe constants need 0 < c1 < c2 < 1");
  return true;
}

LbfgsResult MinimizeLbfgs(const SmoothObjective& objective, const LbfgsOptions& options,
                          Eigen::VectorXd* x,
                          const std::function<void(int, double)>& on_iteration) {
  std::string problem;
  LLCTRACK_CHECK(options.Check(&problem)) << problem;
  LbfgsResult result;
  Eigen::VectorXd gradient;
  double value = objective(*x, &gradient);
  result.evaluations = 1;
  result.initial_value = result.final_value = value;
  LLCTRACK_CHECK(std::isfinite(value)) << "L-BFGS needs a finite objective at the start";

  std::deque<CorrectionPair> pairs;
  result.message = "reached the iteration limit";
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    if (gradient.lpNorm<Eigen::Infinity>() <=
        options.gradient_tolerance * std::max(1.0, std::abs(value))) {
      result.converged = true;
      result.message = "gradient tolerance reached";
      break;
    }
    Trial accepted;
    bool found = false;
    // A failed search along the quasi-Newton direction is retried once along
    // steepest descent with the memory cleared (stale curvature pairs).
    for (int attempt = 0; attempt < 2 && !found; ++attempt) {
      if (attempt == 1) {
        if (pairs.empty()) break;
        pairs.clear();
      }
      Eigen::VectorXd direction = LbfgsDirection(pairs, gradient);
      double slope = gradient.dot(direction);
      if (!(slope < 0)) {
        pairs.clear();
        direction = -gradient;
        slope = -gradient.squaredNorm();
      }
      // Without curvature information, a first step of unit length.
      const double initial_step = pairs.empty() ? std::min(1.0, 1.0 / direction.norm()) : 1.0;
      StrongWolfeSearch search(objective, options, *x, value, direction, slope,
                               &result.evaluations);
      found = search.Search(initial_step, &accepted);
    }
    if (!found) {
      // Usually the limit of floating-point progress near a minimum; reported
      // as not converged because no tolerance vouches for it.
      result.message = "line search could not decrease the objective further";
      break;
    }
    CorrectionPair pair{accepted.x - *x, accepted.gradient - gradient, 0};
    const double curvature = pair.s.dot(pair.y);
    if (curvature > 1e-12 * pair.s.norm() * pair.y.norm()) {
      pair.rho = 1 / curvature;
      pairs.push_back(std::move(pair));
      if (static_cast<int>(pairs.size()) > options.memory) pairs.pop_front();
    }
    const double decrease = value - accepted.value;
    *x = std::move(accepted.x);
    gradient = std::move(accepted.gradient);
    value = accepted.value;
    result.iterations = iteration;
    result.final_value = value;
    if (on_iteration) on_iteration(iteration, value);
    if (decrease <= options.function_tolerance * std::max(1.0, std::abs(value))) {
      result.converged = true;
      result.message = "function tolerance reached";
      break;
    }
  }
  return result;
}

}  // namespace llctrack::internal
