// LearnTrackingModel on the clips of two persons (CMU 07 and 39): each
// person's posture offset removed (learn/person_offsets.h) or kept, and the
// global dynamics fitted pooled or per person; the training person of
// every latent cluster ("persons" section) and how it is read back.
#include "llctrack/track/tracking_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_tracking_model_test");
  return scratch.File(name);
}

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

std::vector<int> ClusterPersonSection(const Learned& learned) {
  const ModelSection* section = learned.file.Find(kPersonsSectionName);
  EXPECT_NE(section, nullptr);
  if (!section) return {};
  EXPECT_EQ(section->version, kPersonsSectionVersion);
  return section->content.at("cluster_person").get<std::vector<int>>();
}

// Two persons, offsets kept (the latent space falls into one region per
// person): every cluster's person is the one with most of its training
// frames (07_01's frames are person 0, 39_01's person 1), and each person
// has clusters of its own.
TEST(LearnTrackingModel, EachClusterBelongsToThePersonWithMostOfItsFrames) {
  const Learned learned = LearnTwoPersons(false);
  const std::vector<int> labels = ClusterPersonSection(learned);
  const int clusters = static_cast<int>(learned.report.latent.clusters().size());
  ASSERT_EQ(static_cast<int>(labels.size()), clusters);
  EXPECT_EQ(learned.file.Find(kPersonsSectionName)->content.at("persons").get<int>(), 2);
  std::vector<std::vector<int>> frames(clusters, std::vector<int>(2, 0));
  const std::vector<std::string>& clip = learned.report.training_clip;
  for (size_t n = 0; n < clip.size(); ++n) {
    ++frames[learned.report.training_cluster[n]][clip[n] == "07_01" ? 0 : 1];
  }
  for (int s = 0; s < clusters; ++s) {
    EXPECT_EQ(labels[s], frames[s][1] > frames[s][0] ? 1 : 0) << "cluster " << s;
  }
  EXPECT_EQ(std::set<int>(labels.begin(), labels.end()), (std::set<int>{0, 1}));
}

// One person: every cluster is person 0's. The model file carries the
// section and LoadTrackingModel reads it; without the section (a file
// written before it existed) the model has no cluster persons; a section
// that does not fit the latent model is an error naming the file.
TEST(LoadTrackingModel, ReadsTheClusterPersonsOrNoneFromAnOldFile) {
  const Learned one = Learn({AssetPath("cmu/amc/07/07_01.amc")}, false);
  const std::vector<int> labels = ClusterPersonSection(one);
  EXPECT_EQ(labels, std::vector<int>(one.report.latent.clusters().size(), 0));
  const std::string with = TempPath("with.model.json");
  WriteModelFile(with, one.file);
  EXPECT_EQ(LoadTrackingModel(with, {}).cluster_person, labels);

  ModelFile old;
  for (const ModelSection& section : one.file.sections()) {
    if (section.name != kPersonsSectionName) old.Set(section);
  }
  const std::string without = TempPath("without.model.json");
  WriteModelFile(without, old);
  EXPECT_TRUE(LoadTrackingModel(without, {}).cluster_person.empty());

  ModelFile bad = one.file;
  bad.Set({kPersonsSectionName, kPersonsSectionVersion,
           nlohmann::json{{"cluster_person", {0, 1}}, {"persons", 2}}});
  const std::string malformed = TempPath("malformed.model.json");
  WriteModelFile(malformed, bad);
  try {
    LoadTrackingModel(malformed, {});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(malformed), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cluster_person"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace llctrack
