// LearnTrackingModel on the clips of two persons (CMU 07 and 39): each
// person's posture offset removed (learn/person_offsets.h) or kept, and the
// global dynamics fitted pooled or per person.
#include "llctrack/track/tracking_model.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

struct Learned {
  ModelFile file;
  LearnTrackingModelReport report;
};

Learned Learn(const std::vector<std::string>& clips, bool person_offsets,
              bool person_dynamics = false) {
  LearnTrackingModelOptions options;
  options.gplvm = false;
  options.person_offsets = person_offsets;
  options.person_dynamics = person_dynamics;
  Learned learned;
  learned.file = LearnTrackingModel(clips, {}, options, &learned.report);
  return learned;
}

Learned LearnTwoPersons(bool person_offsets, bool person_dynamics = false) {
  return Learn({AssetPath("cmu/amc/07/07_01.amc"), AssetPath("cmu/amc/39/39_01.amc")},
               person_offsets, person_dynamics);
}

MotionPriors PriorsOf(const Learned& learned) {
  const ModelSection* section = learned.file.Find(kMotionPriorsSectionName);
  EXPECT_NE(section, nullptr);
  return section ? MotionPriors::FromJson(section->content, "test") : MotionPriors();
}

// Distance between the mean latent points of the first clip's frames and the
// second's (latent units).
double PersonCentroidDistance(const LearnTrackingModelReport& report) {
  const Eigen::MatrixXd& g = report.training_latent;
  const auto first = std::count(report.training_clip.begin(), report.training_clip.end(),
                                report.training_clip.front());
  const Eigen::RowVectorXd a = g.topRows(first).colwise().mean();
  const Eigen::RowVectorXd b = g.bottomRows(g.rows() - first).colwise().mean();
  return (a - b).norm();
}

// With the offsets removed the two persons' walks share the latent space
// instead of lying in regions of their own.
TEST(LearnTrackingModel, TwoPersonsComeTogetherInTheLatentSpaceWithoutTheirOffsets) {
  const Learned kept = LearnTwoPersons(false);
  const Learned removed = LearnTwoPersons(true);
  const double apart = PersonCentroidDistance(kept.report);
  const double together = PersonCentroidDistance(removed.report);
  EXPECT_LT(together, 0.75 * apart) << "kept " << apart << ", removed " << together;
}

// The latent flow is fitted on the poses the model was learned on: its
// points are the training frames' latent points (Eq. 6 of the offset poses,
// the report's own computation), every frame but each clip's last.
TEST(LearnTrackingModel, LatentFlowSeesTheSameOffsetPoses) {
  const Learned removed = LearnTwoPersons(true);
  const MotionPriors priors = PriorsOf(removed);
  const Eigen::MatrixXd& g = removed.report.training_latent;  // N x d'
  const std::vector<std::string>& clip = removed.report.training_clip;
  std::vector<Eigen::Index> rows;
  for (size_t n = 0; n + 1 < clip.size(); ++n) {
    if (clip[n] == clip[n + 1]) rows.push_back(static_cast<Eigen::Index>(n));
  }
  ASSERT_EQ(priors.latent_flow.size(), static_cast<int>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    const Eigen::VectorXd want = g.row(rows[k]).transpose();
    ASSERT_LT((priors.latent_flow.points().col(static_cast<Eigen::Index>(k)) - want).norm(), 1e-9)
        << "frame " << rows[k];
  }
}

// Per-person dynamics: the average of the dynamics each person's own model
// learns, however many frames each person has; the pooled fit differs.
TEST(LearnTrackingModel, PersonDynamicsAverageEachPersonsOwnFit) {
  const GlobalDynamics averaged = PriorsOf(LearnTwoPersons(false, true)).dynamics;
  const GlobalDynamics pooled = PriorsOf(LearnTwoPersons(false, false)).dynamics;
  const GlobalDynamics want =
      AverageGlobalDynamics({PriorsOf(Learn({AssetPath("cmu/amc/07/07_01.amc")}, false)).dynamics,
                             PriorsOf(Learn({AssetPath("cmu/amc/39/39_01.amc")}, false)).dynamics});
  for (int i = 0; i < GlobalDynamics::kMotionDims; ++i) {
    EXPECT_NEAR(averaged.components()[i].mean, want.components()[i].mean, 1e-9) << i;
    EXPECT_NEAR(averaged.components()[i].coefficient, want.components()[i].coefficient, 1e-12) << i;
    EXPECT_NEAR(averaged.components()[i].noise_sd, want.components()[i].noise_sd, 1e-9) << i;
  }
  EXPECT_GT(std::abs(pooled.components()[2].coefficient - averaged.components()[2].coefficient),
            1e-6);
}

}  // namespace
}  // namespace llctrack
