// End-to-end check of Algorithm 1 on data with a known manifold.
#include "llctrack/learn/learner.h"

#include <gtest/gtest.h>

#include "learn/synthetic_data.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr double kNoise = 0.03;

// An S-curve (arc length 3 pi, height 6) in 20-D plus noise of 0.03 per
// coordinate: 1500 training rows, 500 held out. 20 factor analyzers of
// local dimension 2: with the S's curvature radius of 1, a patch must span
// well under 2 rad of arc to be nearly flat, which 10 patches over this
// 9.4 x 6 surface do not achieve.
class SCurveLearning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::mt19937_64 rng(1);
    const testing::Manifold all = testing::SCurve(2000, 20, kNoise, 6.0, rng);
    train_ = new testing::Manifold(all.Rows(0, 1500));
    held_out_ = new testing::Manifold(all.Rows(1500, 500));
    LearnOptions options;
    options.mfa.components = 20;
    options.mfa.local_dim = 2;
    options.mfa.max_iterations = 100;
    options.llc.latent_dim = 2;
    summary_ = new LearnSummary;
    model_ = new LatentModel(LearnLatentModel(train_->points, options, summary_));
  }
  static void TearDownTestSuite() {
    delete train_;
    delete held_out_;
    delete summary_;
    delete model_;
  }
  static testing::Manifold* train_;
  static testing::Manifold* held_out_;
  static LearnSummary* summary_;
  static LatentModel* model_;
};
testing::Manifold* SCurveLearning::train_ = nullptr;
testing::Manifold* SCurveLearning::held_out_ = nullptr;
LearnSummary* SCurveLearning::summary_ = nullptr;
LatentModel* SCurveLearning::model_ = nullptr;

TEST_F(SCurveLearning, EmbeddingRecoversTheManifoldCoordinates) {
  const Eigen::MatrixXd latent = model_->Embed(train_->points);
  ASSERT_EQ(latent.cols(), 2);
  for (int axis = 0; axis < 2; ++axis) {
    const double r2 = testing::AffineFitR2(latent, train_->coordinates.col(axis));
    EXPECT_GE(r2, 0.9) << "manifold axis " << axis;
  }
  // Held-out points land where their manifold coordinates say, too.
  const Eigen::MatrixXd held_out = model_->Embed(held_out_->points);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_GE(testing::AffineFitR2(held_out, held_out_->coordinates.col(axis)), 0.9);
  }
}

TEST_F(SCurveLearning, InverseMapReconstructsHeldOutPoints) {
  const Eigen::MatrixXd reconstructed = model_->Reconstruct(model_->Embed(held_out_->points));
  const double rms =
      std::sqrt((reconstructed - held_out_->points).squaredNorm() / reconstructed.size());
  EXPECT_LT(rms, 3 * kNoise);
  // Closer to the noise-free manifold than the noisy input is: the round
  // trip projects onto the learned surface.
  const double rms_clean =
      std::sqrt((reconstructed - held_out_->clean).squaredNorm() / reconstructed.size());
  EXPECT_LT(rms_clean, kNoise);
}

TEST_F(SCurveLearning, SummaryDescribesTheRun) {
  EXPECT_EQ(summary_->rows, 1500);
  EXPECT_EQ(summary_->dim, 20);
  EXPECT_GT(summary_->mfa.iterations, 0);
  EXPECT_EQ(summary_->mfa.log_likelihood.size(), static_cast<size_t>(summary_->mfa.iterations + 1));
  EXPECT_NEAR(summary_->loglik_per_row, summary_->mfa.log_likelihood.back() / 1500, 1e-9);
  EXPECT_EQ(summary_->llc.eigenvalues.size(), 3);
  EXPECT_GT(summary_->seconds, 0);
}

TEST(LearnerTest, StandardizedModelWorksInTheCallersUnits) {
  // One coordinate in different units (x1000): with standardisation the
  // model stores the scaling and maps to and from the original units.
  // A noisy plane in 6-D, one coordinate in different units (x1000).
  std::mt19937_64 rng(2);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd basis(2, 6);
  for (int i = 0; i < basis.size(); ++i) basis.data()[i] = gauss(rng);
  struct {
    Eigen::MatrixXd points;
  } m{Eigen::MatrixXd(600, 6)};
  for (int n = 0; n < 600; ++n) {
    m.points.row(n) = gauss(rng) * basis.row(0) + gauss(rng) * basis.row(1);
    for (int j = 0; j < 6; ++j) m.points(n, j) += 0.01 * gauss(rng);
  }
  m.points.col(2) *= 1000.0;
  LearnOptions options;
  options.standardize = true;
  options.mfa.components = 4;
  options.mfa.local_dim = 2;
  options.mfa.max_iterations = 30;
  options.llc.latent_dim = 2;
  LearnSummary summary;
  const LatentModel model = LearnLatentModel(m.points, options, &summary);
  const Eigen::VectorXd std_dev =
      ((m.points.rowwise() - m.points.colwise().mean()).colwise().squaredNorm() / 600.0)
          .cwiseSqrt()
          .transpose();
  EXPECT_LT((model.scaling().scale - std_dev).cwiseAbs().maxCoeff(), 1e-9 * std_dev.maxCoeff());
  const Eigen::MatrixXd reconstructed = model.Reconstruct(model.Embed(m.points));
  for (int j = 0; j < 6; ++j) {
    const double rms = std::sqrt((reconstructed.col(j) - m.points.col(j)).squaredNorm() / 600);
    EXPECT_LT(rms, 0.1 * std_dev[j]) << "coordinate " << j;
  }
  // The log-likelihood is reported in the caller's units: the x1000
  // coordinate costs log(1000) per row compared with the standardised data.
  const double scaled_loglik = model.mfa().LogLikelihood(model.scaling().Apply(m.points)) / 600.0;
  EXPECT_NEAR(summary.loglik_per_row, scaled_loglik - model.scaling().scale.array().log().sum(),
              1e-9);
}

TEST(LearnerTest, RejectsBadPosesAndOptions) {
  LearnOptions options;
  EXPECT_THROW(LearnLatentModel(Eigen::MatrixXd(0, 5), options), Error);
  Eigen::MatrixXd poses = Eigen::MatrixXd::Random(200, 6);
  poses(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LearnLatentModel(poses, options), Error);
  options.lle.neighbors = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why.rfind("lle:", 0), 0u) << why;
}

}  // namespace
}  // namespace llctrack
