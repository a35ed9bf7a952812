// The synthetic data and the shared trained model of the GPLVM tests (gplvm_*_test.cc).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "llctrack/learn/gplvm.h"
#include "test_paths.h"

namespace llctrack::testing {

// A closed 1-D curve (a "gait cycle") embedded non-linearly in `dims`
// dimensions, plus Gaussian noise: y_d(t) = A_d sin(t + p_d) + B_d sin(2t + r_d).
// Its first and second harmonics span 4 dimensions, so a 3-D linear (PCA)
// model cannot reproduce it but a 3-D non-linear one can. Clip c starts at
// phase c and its frames advance by `phase_step`.
struct CurveData {
  Eigen::MatrixXd poses;
  std::vector<int> lengths;
  double noise_sd = 0;
};

inline CurveData MakeCurveData(int clips, int frames_per_clip, int dims, double noise_sd,
                               unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> amplitude(0.2, 0.6), second(0.05, 0.3), phase(0, 2 * M_PI);
  std::normal_distribution<double> noise(0, noise_sd);
  Eigen::VectorXd a(dims), p(dims), b(dims), r(dims);
  for (int d = 0; d < dims; ++d) {
    a[d] = amplitude(rng);
    p[d] = phase(rng);
    b[d] = second(rng);
    r[d] = phase(rng);
  }
  CurveData data;
  data.noise_sd = noise_sd;
  data.poses.resize(clips * frames_per_clip, dims);
  const double phase_step = 2 * M_PI / frames_per_clip;
  for (int c = 0; c < clips; ++c) {
    data.lengths.push_back(frames_per_clip);
    for (int f = 0; f < frames_per_clip; ++f) {
      const double t = c + f * phase_step;
      for (int d = 0; d < dims; ++d) {
        data.poses(c * frames_per_clip + f, d) =
            0.3 + a[d] * std::sin(t + p[d]) + b[d] * std::sin(2 * t + r[d]) + noise(rng);
      }
    }
  }
  return data;
}

inline double Rms(const Eigen::MatrixXd& m) { return std::sqrt(m.squaredNorm() / m.size()); }

// The error of the best rank-3 linear reconstruction, computed independently
// of the GPLVM code (full eigendecomposition of the covariance).
inline double PcaReconstructionRms(const Eigen::MatrixXd& y, int q) {
  const Eigen::MatrixXd centred = y.rowwise() - y.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(centred.transpose() * centred);
  const Eigen::MatrixXd basis = eigen.eigenvectors().rightCols(q);
  return Rms(centred - centred * basis * basis.transpose());
}

inline GplvmOptions SmallOptions() {
  GplvmOptions options;
  options.active_set = 30;
  options.iterations = 300;
  options.seed = 7;
  return options;
}

// One trained model shared by the tests that only read it (training takes
// about a second).
struct Trained {
  CurveData data;
  GplvmSummary summary;
  Gplvm model;
};
inline const Trained& SharedModel() {
  static const Trained* trained = [] {
    auto* t = new Trained;
    t->data = MakeCurveData(2, 100, 20, 0.02, 1);
    t->model = TrainGplvm(t->data.poses, t->data.lengths, SmallOptions(), &t->summary);
    return t;
  }();
  return *trained;
}

inline std::string TempPath(const std::string& name) {
  static const ProcessScratch scratch("llctrack_gplvm_test");
  return scratch.File(name);
}

}  // namespace llctrack::testing
