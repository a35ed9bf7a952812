#include "llctrack/learn/gplvm.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gplvm_test_data.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/mocap/motion_io.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::CurveData;
using testing::MakeCurveData;
using testing::PcaReconstructionRms;
using testing::Rms;
using testing::SharedModel;
using testing::SmallOptions;
using testing::Trained;

// -------------------------------------------------------------- training

TEST(Gplvm, TrainingDecreasesObjectiveAndReconstructsPoses) {
  const Trained& t = SharedModel();
  EXPECT_LT(t.summary.final_objective, t.summary.initial_objective - 100);
  EXPECT_GT(t.summary.iterations, 10);
  ASSERT_EQ(t.model.LatentDims(), 3);
  ASSERT_EQ(t.model.PoseDims(), 20);
  ASSERT_EQ(t.model.NumTrainingPoints(), 200);
  ASSERT_EQ(t.model.ActiveSetSize(), 30);

  const double rms = Rms(t.model.MeanPose(t.model.latent_points()) - t.data.poses);
  EXPECT_DOUBLE_EQ(rms, t.summary.reconstruction_rms);
  const double data_rms = Rms(t.data.poses.rowwise() - t.data.poses.colwise().mean());
  EXPECT_DOUBLE_EQ(data_rms, t.summary.data_rms);
  // Measured: rms 0.0175 against noise 0.02, PCA-3 0.061 and data 0.33. The
  // fit cannot honestly go far below the noise; it must beat the linear model.
  const double pca_rms = PcaReconstructionRms(t.data.poses, 3);
  EXPECT_LT(rms, 1.5 * t.data.noise_sd);
  EXPECT_LT(rms, 0.4 * pca_rms);
  EXPECT_LT(rms, 0.1 * data_rms);
  // The noise variance it learnt is the data's noise (measured: sd 0.018).
  EXPECT_NEAR(std::sqrt(t.model.kernel().noise_variance), t.data.noise_sd, 0.3 * t.data.noise_sd);
}

TEST(Gplvm, GeneralisesToUnseenFramesOfTheCurve) {
  // Noise-free frames of the same curve: project each, and the mean pose
  // there is well within the training noise of the clean pose (measured:
  // 0.0042 against noise 0.02).
  const Trained& t = SharedModel();
  const CurveData fresh = MakeCurveData(2, 100, 20, 0.0, 1);  // same curve, no noise
  double sum = 0;
  for (int n = 5; n < 200; n += 20) {
    const Eigen::VectorXd x = t.model.ProjectPose(fresh.poses.row(n).transpose());
    sum += (t.model.MeanPose(x.transpose()) - fresh.poses.row(n)).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum / (10 * 20)), 0.5 * t.data.noise_sd);
}

TEST(Gplvm, MappingIsSmooth) {
  const Trained& t = SharedModel();
  const Eigen::MatrixXd& x = t.model.latent_points();
  // Consecutive frames stay close in the latent space: the largest step is a
  // small fraction of the trajectory's extent (PCA init + optimisation keep
  // the curve in one piece; 100 frames per loop; measured 0.048).
  double largest_step = 0;
  for (int n = 0; n + 1 < 100; ++n)
    largest_step = std::max(largest_step, (x.row(n + 1) - x.row(n)).norm());
  const double extent = (x.colwise().maxCoeff() - x.colwise().minCoeff()).norm();
  EXPECT_LT(largest_step, 0.15 * extent);

  // Nearby latent points map to nearby poses: over small random moves of
  // every training point, |dy| / |dx| stays within a few times the data's
  // ratio of pose extent to latent extent, and halfway between consecutive
  // latent points the pose is halfway between theirs (second difference
  // small against the pose step). Measured: ratio 1.4x the data's, bend 0.024.
  const Eigen::MatrixXd y = t.model.MeanPose(x);
  const double pose_extent = (y.colwise().maxCoeff() - y.colwise().minCoeff()).norm();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0, 1);
  double worst_ratio = 0, worst_bend = 0;
  for (int n = 0; n + 1 < x.rows(); ++n) {
    Eigen::RowVectorXd step(3);
    for (int j = 0; j < 3; ++j) step[j] = normal(rng);
    step *= 1e-3 * extent / step.norm();
    const Eigen::MatrixXd moved = t.model.MeanPose(x.row(n) + step);
    worst_ratio = std::max(worst_ratio, (moved - y.row(n)).norm() / step.norm());
    if (n == 99) continue;  // clip boundary
    const Eigen::MatrixXd middle = t.model.MeanPose(0.5 * (x.row(n) + x.row(n + 1)));
    const double bend = (middle - 0.5 * (y.row(n) + y.row(n + 1))).norm();
    worst_bend = std::max(worst_bend, bend / std::max((y.row(n + 1) - y.row(n)).norm(), 1e-3));
  }
  EXPECT_LT(worst_ratio, 4 * pose_extent / extent);
  EXPECT_LT(worst_bend, 0.15);
}

TEST(Gplvm, PredictiveVarianceGrowsAwayFromData) {
  const Trained& t = SharedModel();
  const GplvmKernel& k = t.model.kernel();
  const Eigen::VectorXd near = t.model.PredictiveVariance(t.model.latent_points());
  EXPECT_GE(near.minCoeff(), k.noise_variance);
  EXPECT_LT(near.maxCoeff(), 2 * k.noise_variance);  // measured 1.15 w
  // Far from every inducing point k_u(x) = b 1, so the variance is the prior's
  // a + b + w less the bias the data explain.
  const Eigen::MatrixXd far = Eigen::MatrixXd::Constant(1, 3, 100.0);
  const double far_variance = t.model.PredictiveVariance(far)[0];
  EXPECT_GT(far_variance, 0.9 * (k.rbf_variance + k.noise_variance));
  EXPECT_LE(far_variance, k.rbf_variance + k.bias + k.noise_variance + 1e-12);
  // Far away the mean reverts to the training mean (plus the bias's share).
  EXPECT_LT(Rms(t.model.MeanPose(far) - t.data.poses.colwise().mean()), 0.05);
}

TEST(Gplvm, NegLogLikelihoodPrefersTheTrainingLatent) {
  const Trained& t = SharedModel();
  const Eigen::MatrixXd& x = t.model.latent_points();
  const Eigen::VectorXd own = t.model.NegLogLikelihood(x, t.data.poses);
  // Each pose against the latent point of the frame half a cycle away.
  Eigen::MatrixXd shifted(x.rows(), x.cols());
  for (int n = 0; n < x.rows(); ++n) shifted.row(n) = x.row((n + 50) % x.rows());
  const Eigen::VectorXd other = t.model.NegLogLikelihood(shifted, t.data.poses);
  EXPECT_TRUE((own.array() < other.array()).all());
  // Direct Gaussian density for one row.
  const Eigen::VectorXd mean = t.model.MeanPose(x.row(3)).transpose();
  const double variance = t.model.PredictiveVariance(x.row(3))[0];
  const double expected = 0.5 * 20 * std::log(2 * M_PI * variance) +
                          (t.data.poses.row(3).transpose() - mean).squaredNorm() / (2 * variance);
  EXPECT_NEAR(own[3], expected, 1e-9 * std::abs(expected));
}

TEST(Gplvm, ProjectPoseImprovesOnNearestTrainingPoint) {
  const Trained& t = SharedModel();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 0.05);
  for (int n = 0; n < 200; n += 37) {
    Eigen::VectorXd pose = t.data.poses.row(n).transpose();
    for (int d = 0; d < 20; ++d) pose[d] += noise(rng);
    const Eigen::VectorXd projected = t.model.ProjectPose(pose);
    const auto objective = [&](const Eigen::MatrixXd& x) {
      return t.model.NegLogLikelihood(x, pose.transpose())[0] + 0.5 * x.squaredNorm();
    };
    // The start ProjectPose uses: the training latent with the closest mean pose.
    Eigen::Index nearest;
    (t.model.MeanPose(t.model.latent_points()).rowwise() - pose.transpose())
        .rowwise()
        .squaredNorm()
        .minCoeff(&nearest);
    EXPECT_LT(objective(projected.transpose()),
              objective(t.model.latent_points().row(nearest)) - 1e-6)
        << "frame " << n;
  }
}

TEST(Gplvm, SameSeedSameModel) {
  const CurveData data = MakeCurveData(1, 80, 10, 0.02, 4);
  GplvmOptions options = SmallOptions();
  options.active_set = 15;
  options.iterations = 60;
  const Gplvm a = TrainGplvm(data.poses, options);
  const Gplvm b = TrainGplvm(data.poses, options);
  EXPECT_EQ(a.latent_points(), b.latent_points());
  EXPECT_EQ(a.active_set(), b.active_set());
  EXPECT_EQ(a.kernel().noise_variance, b.kernel().noise_variance);
  const Eigen::MatrixXd probe = Eigen::MatrixXd::Constant(2, 3, 0.3);
  EXPECT_EQ(a.MeanPose(probe), b.MeanPose(probe));
  EXPECT_EQ(a.active_indices(), b.active_indices());
  // The seed picks the first active frame, so another seed picks other frames.
  options.seed = 8;
  EXPECT_NE(TrainGplvm(data.poses, options).active_indices(), a.active_indices());
}

TEST(Gplvm, UnitVarianceScalingIsStoredAndUndone) {
  CurveData data = MakeCurveData(1, 80, 6, 0.01, 2);
  data.poses.col(2) *= 50;  // a component in other units
  GplvmOptions options = SmallOptions();
  options.active_set = 15;
  options.iterations = 100;
  options.scale_to_unit_variance = true;
  GplvmSummary summary;
  const Gplvm model = TrainGplvm(data.poses, options, &summary);
  const Eigen::VectorXd sd =
      ((data.poses.rowwise() - data.poses.colwise().mean()).colwise().squaredNorm() / 80.0)
          .cwiseSqrt()
          .transpose();
  EXPECT_LT((model.pose_scale() - sd).norm(), 1e-12 * sd.norm());
  EXPECT_LT(summary.reconstruction_rms, 0.1 * summary.data_rms);
}

// --------------------------------------------------------------- dynamics

TEST(GplvmDynamics, StatisticsStayInsideSequences) {
  // Two clips moving in opposite directions; a pair across the boundary
  // would add a huge displacement.
  Eigen::MatrixXd x(7, 2);
  x << 0, 0, 1, 0, 2, 1, 3, 1,     // clip 1: steps (1,0) (1,1) (1,0)
      100, 100, 99, 100, 98, 100;  // clip 2: steps (-1,0) (-1,0)
  const LatentDynamics d = ComputeLatentDynamics(x, {4, 3});
  ASSERT_EQ(d.displacement_count, 5);
  // Mean of (1,0) (1,1) (1,0) (-1,0) (-1,0) = (0.2, 0.2).
  EXPECT_NEAR(d.displacement_mean[0], 0.2, 1e-15);
  EXPECT_NEAR(d.displacement_mean[1], 0.2, 1e-15);
  // Var x: mean of squares 1 - 0.04 = 0.96; var y: 0.2 - 0.04 = 0.16;
  // cov: E[dx dy] - 0.04 = 0.2 - 0.04 = 0.16.
  EXPECT_NEAR(d.displacement_covariance(0, 0), 0.96, 1e-14);
  EXPECT_NEAR(d.displacement_covariance(1, 1), 0.16, 1e-14);
  EXPECT_NEAR(d.displacement_covariance(0, 1), 0.16, 1e-14);
  // Second differences: (0,1) (0,-1) in clip 1, (0,0) in clip 2.
  ASSERT_EQ(d.acceleration_count, 3);
  EXPECT_NEAR(d.acceleration_mean.norm(), 0, 1e-15);
  EXPECT_NEAR(d.acceleration_covariance(1, 1), 2.0 / 3, 1e-15);
  EXPECT_NEAR(d.acceleration_covariance(0, 0), 0, 1e-15);
}

TEST(GplvmDynamics, TrainedModelCarriesItsDynamics) {
  const Trained& t = SharedModel();
  const LatentDynamics expected = ComputeLatentDynamics(t.model.latent_points(), {100, 100});
  EXPECT_EQ(t.model.dynamics().displacement_count, 198);
  EXPECT_EQ(t.model.dynamics().displacement_covariance, expected.displacement_covariance);
  // A smooth latent trajectory: per-frame steps are small against the latent spread.
  EXPECT_LT(t.model.dynamics().displacement_covariance.trace(),
            0.05 *
                (t.model.latent_points().rowwise() - t.model.latent_points().colwise().mean())
                    .squaredNorm() /
                200);
}

TEST(GplvmDynamics, NoPairsLeavesZeroStatistics) {
  const LatentDynamics d = ComputeLatentDynamics(Eigen::MatrixXd::Ones(2, 3), {1, 1});
  EXPECT_EQ(d.displacement_count, 0);
  EXPECT_EQ(d.acceleration_count, 0);
  EXPECT_EQ(d.displacement_mean, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(d.displacement_covariance, Eigen::MatrixXd::Zero(3, 3));
}

// --------------------------------------------------------------- input

TEST(Gplvm, RejectsInvalidInput) {
  const CurveData data = MakeCurveData(1, 40, 5, 0.01, 2);
  GplvmOptions options = SmallOptions();
  options.active_set = 50;
  EXPECT_THROW(TrainGplvm(data.poses, options), Error);  // more active points than frames
  options = SmallOptions();
  options.active_set = 10;
  options.latent_dim = 0;
  EXPECT_THROW(TrainGplvm(data.poses, options), Error);
  options.latent_dim = 6;  // more than the 5 pose components
  EXPECT_THROW(TrainGplvm(data.poses, options), Error);
  options.latent_dim = 3;
  EXPECT_THROW(TrainGplvm(data.poses, {20, 19}, options), Error);  // sums to 39, not 40
  EXPECT_THROW(TrainGplvm(data.poses, {40, 0}, options), Error);
  Eigen::MatrixXd bad = data.poses;
  bad(3, 2) = std::nan("");
  EXPECT_THROW(TrainGplvm(bad, options), Error);
  EXPECT_THROW(TrainGplvm(Eigen::MatrixXd::Constant(40, 5, 1.5), options), Error);
  try {
    TrainGplvm(data.poses, {20, 19}, options);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sum to 39"), std::string::npos) << e.what();
  }
  std::string why;
  options.iterations = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("iterations"), std::string::npos);
  options.iterations = 10;
  options.back_constraint_width = -0.5;
  EXPECT_THROW(TrainGplvm(data.poses, options), Error);
}

// ------------------------------------------------------- CMU walking data

// Error of reconstructing `poses` from their projection onto the top q
// principal axes of `training` (independent eigendecomposition).
double PcaHeldOutRms(const Eigen::MatrixXd& training, const Eigen::MatrixXd& poses, int q) {
  const Eigen::RowVectorXd mean = training.colwise().mean();
  const Eigen::MatrixXd centred = training.rowwise() - mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(centred.transpose() * centred);
  const Eigen::MatrixXd basis = eigen.eigenvectors().rightCols(q);
  const Eigen::MatrixXd held = poses.rowwise() - mean;
  return Rms(held - held * basis * basis.transpose());
}

TEST(Gplvm, FitsCmuWalkingAndGeneralisesToAnotherClip) {
  // Subject 07's walks at 30 fps in the D = 28 pose vector: four clips to
  // train on (314 frames), the fifth held out.
  MotionReadOptions read;
  read.target_fps = 30;
  PoseParameterization parameterization;
  std::vector<Eigen::MatrixXd> clips;
  for (const char* name : {"07_01", "07_02", "07_09", "07_10", "07_11"}) {
    const Motion motion =
        ReadMotionFile(testing::AssetPath(std::string("cmu/amc/07/") + name + ".amc"), read);
    if (clips.empty()) parameterization = PoseParameterization::ForSkeleton(motion.skeleton);
    clips.push_back(parameterization.PoseMatrix(motion));
  }
  std::vector<int> lengths;
  Eigen::MatrixXd y(0, 28);
  for (int c = 0; c < 4; ++c) {
    lengths.push_back(static_cast<int>(clips[c].rows()));
    y.conservativeResize(y.rows() + clips[c].rows(), Eigen::NoChange);
    y.bottomRows(clips[c].rows()) = clips[c];
  }
  GplvmOptions options;
  options.active_set = 40;
  options.iterations = 200;
  GplvmSummary summary;
  const Gplvm model = TrainGplvm(y, lengths, options, &summary);
  // Measured: 0.022 rad against PCA-3's 0.072 and the data's 0.20.
  EXPECT_LT(summary.reconstruction_rms, 0.5 * PcaReconstructionRms(y, 3));
  EXPECT_LT(summary.reconstruction_rms, 0.15 * summary.data_rms);

  // The held-out clip through ProjectPose and MeanPose. Measured: 0.074 rad
  // against PCA-3's 0.11 and 0.25 for the training mean pose.
  const Eigen::MatrixXd& held = clips[4];
  Eigen::MatrixXd reconstructed(held.rows(), held.cols());
  for (Eigen::Index n = 0; n < held.rows(); ++n) {
    reconstructed.row(n) = model.MeanPose(model.ProjectPose(held.row(n).transpose()).transpose());
  }
  const double held_rms = Rms(reconstructed - held);
  EXPECT_LT(held_rms, 0.85 * PcaHeldOutRms(y, held, 3));
  EXPECT_LT(held_rms, 0.5 * Rms(held.rowwise() - y.colwise().mean()));
  EXPECT_EQ(model.dynamics().displacement_count, y.rows() - 4);

  // Back constraints keep the walk's latent trajectory in one piece: the
  // constant-velocity residual stays small against the frame-to-frame
  // displacement. Measured: variance ratio 1.32 without, 0.43 with.
  const auto residual_ratio = [](const Gplvm& m) {
    return m.dynamics().acceleration_covariance.trace() /
           m.dynamics().displacement_covariance.trace();
  };
  options.back_constraint_width = 0.5;
  GplvmSummary constrained_summary;
  const Gplvm constrained = TrainGplvm(y, lengths, options, &constrained_summary);
  EXPECT_LT(residual_ratio(constrained), 0.6);
  EXPECT_LT(residual_ratio(constrained), 0.5 * residual_ratio(model));
  // Measured: 0.026 rad, a slightly worse fit than without (0.022).
  EXPECT_LT(constrained_summary.reconstruction_rms, 0.6 * PcaReconstructionRms(y, 3));
}

}  // namespace
}  // namespace llctrack
