// The MHT kept in one training person's latent region
// (MhtOptions::person_region): three clusters on a line, the first two of
// person 0, the third of person 1.
#include <gtest/gtest.h>

#include "llctrack/track/mht.h"
#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

using testing::ToyProblem;
using testing::ToyWalkerProblem;

// Three clusters on a line in a 2-D latent space.
std::vector<LatentCluster> LineClusters() { return testing::ToyClustersOnALine(3); }

const std::vector<int> kTwoPersons = {0, 0, 1};

MhtOptions ToyOptions(bool person_region) {
  MhtOptions options;
  options.modes = 3;
  options.temperature = 1.0;  // the toy cost is an exact negative log-likelihood
  options.person_region = person_region;
  return options;
}

MhtTracker MakeTracker(bool person_region, const std::vector<int>& persons) {
  MhtTracker tracker(ToyOptions(person_region), LineClusters(),
                     testing::ToyWalkerDynamics(1.0 / 30));
  tracker.SetClusterPersons(persons);
  return tracker;
}

int PersonOfMode(const MhtMode& mode) { return kTwoPersons[mode.cluster]; }

// A walker in person 0's region: free slots and re-detections never start a
// mode in person 1's cluster, which they do without the option.
TEST(MhtPersonRegionTest, NewModesStayInTheHeaviestModesPersonsRegion) {
  std::vector<Eigen::VectorXd> poses(20, Eigen::Vector2d(0.2, 0.1));
  for (bool person_region : {false, true}) {
    ToyProblem problem = ToyWalkerProblem(poses);
    MhtTracker tracker = MakeTracker(person_region, kTwoPersons);
    std::mt19937_64 rng(5);
    tracker.Initialize(problem.targets[0], rng);
    bool in_other_region = false;
    for (const MhtMode& mode : tracker.modes()) in_other_region |= PersonOfMode(mode) == 1;
    for (int f = 1; f < 20; ++f) {
      // A re-detection at the walker's pelvis with a g in person 1's cluster.
      Eigen::VectorXd found = problem.targets[f];
      found.tail(2) = Eigen::Vector2d(8.1, 0.2);
      tracker.SetRedetections({found});
      tracker.Update(problem.CostAt(f), rng);
      for (const MhtMode& mode : tracker.modes()) in_other_region |= PersonOfMode(mode) == 1;
    }
    EXPECT_EQ(in_other_region, !person_region) << "person_region " << person_region;
  }
}

// A re-detection outside the region keeps its pelvis and heading and takes
// the heaviest mode's g: it still catches a walker the prediction lost.
TEST(MhtPersonRegionTest, ARedetectionOutsideTheRegionStillPlacesThePelvis) {
  std::vector<Eigen::VectorXd> poses(30, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  for (size_t f = 10; f < problem.targets.size(); ++f) problem.targets[f][0] += 600.0;
  MhtTracker tracker = MakeTracker(true, kTwoPersons);
  std::mt19937_64 rng(4);
  tracker.Initialize(problem.targets[0], rng);
  FrameEstimate estimate;
  for (int f = 1; f < static_cast<int>(problem.targets.size()); ++f) {
    Eigen::VectorXd found = problem.targets[f];
    found.tail(2) = Eigen::Vector2d(8.0, 0.0);
    tracker.SetRedetections({found});
    estimate = tracker.Update(problem.CostAt(f), rng);
  }
  EXPECT_LT((estimate.state.head<3>() - problem.targets.back().head<3>()).norm(), 30.0);
  EXPECT_LT(estimate.state.tail(2).norm(), 0.5);
}

// The restriction is a trade: a jump into the other person's cluster is no
// longer caught at once by a free slot there.
TEST(MhtPersonRegionTest, AJumpToTheOtherPersonsClusterIsNotCaughtAtOnce) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 12; ++f) poses.push_back(Eigen::Vector2d(f < 10 ? 0.2 : 8.3, 0.1));
  auto error_after_jump = [&](bool person_region) {
    ToyProblem problem = ToyWalkerProblem(poses);
    MhtTracker tracker = MakeTracker(person_region, kTwoPersons);
    std::mt19937_64 rng(3);
    tracker.Initialize(problem.targets[0], rng);
    FrameEstimate estimate;
    for (int f = 1; f <= 10; ++f) estimate = tracker.Update(problem.CostAt(f), rng);
    return (estimate.state.tail(2) - poses[10]).norm();
  };
  EXPECT_LT(error_after_jump(false), 0.3);
  EXPECT_GT(error_after_jump(true), 2.0);
}

// One training person (or none known): the option changes nothing, to the bit.
TEST(MhtPersonRegionTest, OnePersonOrUnknownPersonsTrackExactlyAsWithout) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 40; ++f) poses.push_back(Eigen::Vector2d(0.25 * f, 0.3 * std::sin(0.3 * f)));
  auto run = [&](bool person_region, const std::vector<int>& persons) {
    ToyProblem problem = ToyWalkerProblem(poses);
    MhtTracker tracker = MakeTracker(person_region, persons);
    std::mt19937_64 rng(11);
    tracker.Initialize(problem.targets[0], rng);
    std::vector<Eigen::VectorXd> states;
    for (int f = 1; f < 40; ++f) {
      Eigen::VectorXd found = problem.targets[f];
      found.tail(2) = Eigen::Vector2d(8.0, 0.0);
      tracker.SetRedetections({found});
      states.push_back(tracker.Update(problem.CostAt(f), rng).state);
    }
    return states;
  };
  const std::vector<Eigen::VectorXd> without = run(false, {});
  EXPECT_EQ(run(true, {0, 0, 0}), without);
  EXPECT_EQ(run(true, {}), without);
  EXPECT_NE(run(true, kTwoPersons), without);
}

TEST(MhtPersonRegionTest, ClusterPersonsMustMatchTheClusters) {
  MhtTracker tracker(ToyOptions(true), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  EXPECT_THROW(tracker.SetClusterPersons({0, 1}), Error);
  EXPECT_THROW(tracker.SetClusterPersons({0, -1, 0}), Error);
  EXPECT_NO_THROW(tracker.SetClusterPersons({}));
}

}  // namespace
}  // namespace llctrack
