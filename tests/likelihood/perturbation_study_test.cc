#include "llctrack/likelihood/perturbation_study.h"

#include <gtest/gtest.h>

#include <set>

#include "likelihood_test_scene.h"

namespace llctrack {
namespace {

TEST(Statistics, AverageRanksShareTies) {
  EXPECT_EQ(AverageRanks({3.0, 1.0, 2.0}), (std::vector<double>{3, 1, 2}));
  EXPECT_EQ(AverageRanks({5.0, 1.0, 5.0, 0.0}), (std::vector<double>{3.5, 2, 3.5, 1}));
}

TEST(Statistics, PearsonAndSpearmanOnKnownData) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  EXPECT_NEAR(PearsonCorrelation(x, {2, 4, 6, 8, 10}), 1.0, 1e-12);
  EXPECT_NEAR(PearsonCorrelation(x, {5, 4, 3, 2, 1}), -1.0, 1e-12);
  // Hand computation: x = 1..5, y = 2 1 4 3 5: cov = 8/5... r = 0.8.
  EXPECT_NEAR(PearsonCorrelation(x, {2, 1, 4, 3, 5}), 0.8, 1e-12);
  // Monotone but non-linear: Spearman 1, Pearson below 1.
  const std::vector<double> cubes = {1, 8, 27, 64, 125};
  EXPECT_NEAR(SpearmanCorrelation(x, cubes), 1.0, 1e-12);
  EXPECT_LT(PearsonCorrelation(x, cubes), 0.99);
  EXPECT_EQ(PearsonCorrelation(x, {1, 1, 1, 1, 1}), 0.0);
}

TEST(Statistics, FractionWorseCountsTiesHalf) {
  EXPECT_EQ(FractionWorse(1.0, {2, 3, 0.5, 1.0}), (2 + 0.5) / 4);
  EXPECT_EQ(FractionWorse(1.0, {}), 0.0);
}

TEST(PerturbChannels, ChangesOnlyTrackedAnglesAndThePelvisReproducibly) {
  const testing::LikelihoodScene& scene = testing::LikelihoodScene::Get();
  const Eigen::VectorXd truth = scene.Channels(10);
  std::set<int> allowed;
  for (const PoseComponent& c : scene.model->pose_parameterization().components()) {
    if (c.channel_index >= 0) allowed.insert(c.channel_index);
  }
  const Joint& root = scene.motion.skeleton.joints.front();
  for (size_t c = 0; c < root.channels.size(); ++c) {
    if (!IsRotation(root.channels[c])) allowed.insert(static_cast<int>(c));
  }
  std::mt19937_64 rng(4), same_rng(4);
  const auto perturbed = PerturbChannels(truth, *scene.model, {10, 50}, 5, &rng);
  const auto again = PerturbChannels(truth, *scene.model, {10, 50}, 5, &same_rng);
  ASSERT_EQ(perturbed.size(), 5u);
  for (size_t i = 0; i < perturbed.size(); ++i) {
    EXPECT_EQ(perturbed[i], again[i]);
    int changed = 0;
    for (int c = 0; c < truth.size(); ++c) {
      if (perturbed[i][c] == truth[c]) continue;
      ++changed;
      EXPECT_TRUE(allowed.count(c)) << "channel " << c;
    }
    EXPECT_EQ(changed, static_cast<int>(allowed.size()));
  }
  std::mt19937_64 rng2(1);
  const auto pelvis_only = PerturbChannels(truth, *scene.model, {0, 50}, 1, &rng2);
  const BodyGeometry a = scene.Geometry(truth), b = scene.Geometry(pelvis_only.front());
  // A pure translation moves every end point by the same vector.
  const Eigen::Vector3d shift = b.parts[0].start_mm - a.parts[0].start_mm;
  EXPECT_GT(shift.norm(), 1.0);
  EXPECT_NEAR(MeanEndpointDistanceMm(a, b), shift.norm(), 1e-6);
}

TEST(PerturbationStudyOptions, RejectsBadLevels) {
  PerturbationStudyOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  options.levels = {{0, 0}};
  EXPECT_FALSE(options.Check(&error));
  options.levels = {{-1, 3}};
  EXPECT_FALSE(options.Check(&error));
  options.levels = {{1, 3}};
  options.samples_per_level = 0;
  EXPECT_FALSE(options.Check(&error));
}

}  // namespace
}  // namespace llctrack
