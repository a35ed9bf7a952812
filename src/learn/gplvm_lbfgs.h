// Limited-memory BFGS with a strong-Wolfe line search (Nocedal & Wright,
// "Numerical Optimization", 2nd ed.: Alg. 7.4 two-loop recursion, Alg. 3.5/3.6
// line search with safeguarded cubic interpolation). Private to learn/: the
// GPLVM (learn/gplvm.h) minimises its negative log likelihood with it.
// Hand-written rather than Ceres' GradientProblemSolver:
// docs/decisions/ceres_optimisers.md.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

namespace llctrack::internal {

// f(x) and, when `gradient` is non-null, its gradient written into *gradient
// (resized by the callee). A point where f is undefined (e.g. a Cholesky
// factorisation fails) must return +infinity: the line search then shortens
// the step.
using SmoothObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* gradient)>;

struct LbfgsOptions {
  int max_iterations = 1000;
  // Number of (s, y) correction pairs kept.
  int memory = 10;
  // Stop when max_i |g_i| <= gradient_tolerance * max(1, |f|).
  double gradient_tolerance = 1e-9;
  // Stop when f_{k-1} - f_k <= function_tolerance * max(1, |f_k|).
  double function_tolerance = 1e-12;
  // Evaluations per line search at most.
  int max_line_search_evaluations = 30;
  // Strong Wolfe constants: sufficient decrease and curvature.
  double wolfe_c1 = 1e-4;
  double wolfe_c2 = 0.9;

  bool Check(std::string* error) const;
};

struct LbfgsResult {
  double initial_value = 0;
  double final_value = 0;
  int iterations = 0;
  int evaluations = 0;
  // A tolerance was met (as opposed to running out of iterations or a line
  // search that could not decrease f any further).
  bool converged = false;
  std::string message;
};

// Minimises `objective` from *x, which holds the best point found on return.
// f(*x) must be finite on entry (checked). `on_iteration`, when set, is called
// after every accepted step with the iteration count and f.
LbfgsResult MinimizeLbfgs(const SmoothObjective& objective, const LbfgsOptions& options,
                          Eigen::VectorXd* x,
                          const std::function<void(int, double)>& on_iteration = {});

}  // namespace llctrack::internal
