#include "llctrack/track/mht.h"

#include <gtest/gtest.h>

#include <set>

#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

using testing::ToyProblem;
using testing::ToyWalkerProblem;

// Three clusters on a line in a 2-D latent space.
std::vector<LatentCluster> LineClusters() { return testing::ToyClustersOnALine(3); }

MhtOptions ToyOptions() {
  MhtOptions options;
  options.modes = 3;
  options.temperature = 1.0;  // the toy cost is an exact negative log-likelihood
  return options;
}

struct RunResult {
  std::vector<FrameEstimate> estimates;
};

RunResult RunTracker(MhtTracker& tracker, ToyProblem& problem, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Initialize gives frame 0's state (as init.json does); tracking starts
  // at frame 1, so estimates[f] belongs to targets[f].
  tracker.Initialize(problem.targets[0], rng);
  RunResult result;
  FrameEstimate initial;
  initial.state = problem.targets[0];
  result.estimates.push_back(initial);
  for (int f = 1; f < static_cast<int>(problem.targets.size()); ++f) {
    result.estimates.push_back(tracker.Update(problem.CostAt(f), rng));
  }
  return result;
}

TEST(MhtTest, FollowsTargetMovingAcrossClusters) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 60; ++f) poses.push_back(Eigen::Vector2d(0.13 * f, 0.5 * std::sin(0.2 * f)));
  ToyProblem problem = ToyWalkerProblem(poses);
  MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  const RunResult run = RunTracker(tracker, problem, 7);
  double latent_error = 0, pelvis_error = 0, heading_error = 0;
  for (int f = 0; f < 60; ++f) {
    const Eigen::VectorXd d = run.estimates[f].state - problem.targets[f];
    latent_error += d.tail(2).norm() / 60;
    pelvis_error += d.head<3>().norm() / 60;
    heading_error += std::abs(d[3]) / 60;
  }
  // The bowl's 1-sd radius is 0.1 latent, 15 mm, 0.04 rad; the tracker must
  // stay within about one sd on average.
  EXPECT_LT(latent_error, 0.1);
  EXPECT_LT(pelvis_error, 20.0);
  EXPECT_LT(heading_error, 0.04);
  // Whole batches: one for the seeds and one per search round, every frame.
  EXPECT_EQ(problem.batches, 59 * (1 + ToyOptions().search_rounds));
}

TEST(MhtTest, CatchesAJumpToAnotherCluster) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 20; ++f) poses.push_back(Eigen::Vector2d(f < 10 ? 0.2 : 8.3, 0.1));
  ToyProblem problem = ToyWalkerProblem(poses);
  MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  const RunResult run = RunTracker(tracker, problem, 3);
  EXPECT_LT((run.estimates[9].state.tail(2) - poses[9]).norm(), 0.15);
  // A respawned mode sits at the far cluster's centre, so the jump is found
  // at once; a single-mode local tracker would need many frames to cross.
  EXPECT_LT((run.estimates[10].state.tail(2) - poses[10]).norm(), 0.3);
  EXPECT_LT((run.estimates[12].state.tail(2) - poses[12]).norm(), 0.15);
  EXPECT_EQ(tracker.MostLikelyCluster(run.estimates[12].state.tail(2)), 2);
}

TEST(MhtTest, SameSeedSameTrackDifferentSeedDifferentTrack) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 15; ++f) poses.push_back(Eigen::Vector2d(0.1 * f, 0.0));
  ToyProblem a = ToyWalkerProblem(poses), b = ToyWalkerProblem(poses), c = ToyWalkerProblem(poses);
  MhtTracker ta(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  MhtTracker tb(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  MhtTracker tc(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  const RunResult ra = RunTracker(ta, a, 42), rb = RunTracker(tb, b, 42),
                  rc = RunTracker(tc, c, 43);
  bool differs = false;
  for (int f = 0; f < 15; ++f) {
    EXPECT_EQ(ra.estimates[f].state, rb.estimates[f].state);
    differs = differs || ra.estimates[f].state != rc.estimates[f].state;
    if (f == 0) continue;  // the initial state, no update
    const MhtSummary& sa = std::get<MhtSummary>(ra.estimates[f].summary);
    const MhtSummary& sb = std::get<MhtSummary>(rb.estimates[f].summary);
    EXPECT_EQ(sa.best_mode, sb.best_mode);
    ASSERT_EQ(sa.modes.size(), sb.modes.size());
    for (size_t m = 0; m < sa.modes.size(); ++m) {
      EXPECT_EQ(sa.modes[m].id, sb.modes[m].id);
      EXPECT_EQ(sa.modes[m].weight, sb.modes[m].weight);
      EXPECT_EQ(sa.modes[m].cost, sb.modes[m].cost);
      EXPECT_EQ(sa.modes[m].latent, sb.modes[m].latent);
      EXPECT_EQ(sa.modes[m].pelvis_mm, sb.modes[m].pelvis_mm);
    }
  }
  EXPECT_TRUE(differs);
}

TEST(MhtTest, KeepsModeCountWeightsAndDistinctModes) {
  std::vector<Eigen::VectorXd> poses;
  for (int f = 0; f < 10; ++f) poses.push_back(Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 rng(1);
  tracker.Initialize(problem.targets[0], rng);
  FrameEstimate e;
  for (int f = 0; f < 10; ++f) {
    e = tracker.Update(problem.CostAt(f), rng);
    EXPECT_EQ(e.evaluations, 3 * (16 + 3 * 8));
    ASSERT_EQ(static_cast<int>(tracker.modes().size()), 3);
    double total = 0;
    std::set<int> ids;
    for (const MhtMode& m : tracker.modes()) {
      total += m.weight;
      ids.insert(m.id);
      EXPECT_TRUE(m.state.allFinite());
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    EXPECT_EQ(ids.size(), 3u);
    // No two modes sit at the same place: merging would have joined them.
    for (size_t i = 0; i < tracker.modes().size(); ++i) {
      for (size_t j = i + 1; j < tracker.modes().size(); ++j) {
        EXPECT_GT((tracker.modes()[i].state.tail(2) - tracker.modes()[j].state.tail(2)).norm(),
                  0.25 - 1e-9);
      }
    }
  }
  // After the measurement, the mode at the target holds all the posterior
  // weight: the others sit at cluster centres 40 bowl-sds away.
  double heaviest = 0;
  for (const MhtModeSummary& mode : std::get<MhtSummary>(e.summary).modes)
    heaviest = std::max(heaviest, mode.weight);
  EXPECT_GT(heaviest, 0.999);
}

TEST(MhtTest, PredictHoldsWithoutEvaluating) {
  std::vector<Eigen::VectorXd> poses(5, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 rng(1);
  tracker.Initialize(problem.targets[0], rng);
  tracker.Update(problem.CostAt(1), rng);
  const int before = problem.evaluations;
  const FrameEstimate held = tracker.Predict(rng);
  EXPECT_EQ(problem.evaluations, before);
  EXPECT_FALSE(held.measured);
  EXPECT_EQ(held.evaluations, 0);
  // The pelvis moves on by about one frame of forward walking, no more.
  const double step = (held.state.head<3>() - problem.targets[1].head<3>()).norm();
  EXPECT_GT(step, 20.0);
  EXPECT_LT(step, 80.0);
}

// A flow whose step grows along x: 0.5 (1 + x) latent units per frame.
LatentFlow GrowingFlow() {
  Eigen::MatrixXd points(2, 51 * 5), steps(2, 51 * 5);
  Eigen::Index n = 0;
  for (int i = -10; i <= 40; ++i) {
    for (int j = -2; j <= 2; ++j, ++n) {
      points.col(n) << 0.1 * i, 0.1 * j;
      steps.col(n) << 0.5 * (1 + 0.1 * i), 0.0;
    }
  }
  return LatentFlow(points, steps);
}

TEST(MhtTest, PredictionFollowsTheLatentFlow) {
  std::vector<Eigen::VectorXd> poses(2, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  auto two_predictions = [&](double flow_blend) {
    MhtOptions options = ToyOptions();
    options.flow_blend = flow_blend;
    MhtTracker tracker(options, LineClusters(), testing::ToyWalkerDynamics(1.0 / 30),
                       GrowingFlow());
    std::mt19937_64 rng(1);
    tracker.Initialize(problem.targets[0], rng);
    tracker.Predict(rng);
    return tracker.Predict(rng).state.tail(2).eval();
  };
  // flow_blend 1: each prediction takes the flow's step where the mode is:
  // 0.5 from x = 0, then 0.75 from x = 0.5.
  EXPECT_NEAR(two_predictions(1.0)[0], 1.25, 0.01);
  // flow_blend 0: the flow only starts the mode; then constant velocity.
  EXPECT_NEAR(two_predictions(0.0)[0], 1.0, 0.01);
  // Without a flow the initial mode starts at rest.
  MhtTracker still(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  std::mt19937_64 rng(1);
  still.Initialize(problem.targets[0], rng);
  EXPECT_NEAR(still.Predict(rng).state.tail(2).norm(), 0.0, 1e-12);
}

// The walker is displaced sideways by 600 mm at frame 10 (a turn the
// dynamics did not foresee, 60 sd of the pelvis search): the modes
// creep after it, a re-detected mode placed at the new position takes over.
TEST(MhtTest, RedetectionsCatchAWalkerThePredictionLost) {
  std::vector<Eigen::VectorXd> poses(30, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  for (size_t f = 10; f < problem.targets.size(); ++f) problem.targets[f][0] += 600.0;
  auto final_pelvis_error = [&](bool redetect) {
    MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    std::mt19937_64 rng(4);
    tracker.Initialize(problem.targets[0], rng);
    FrameEstimate estimate;
    for (int f = 1; f < static_cast<int>(problem.targets.size()); ++f) {
      if (redetect) {
        // A detector that sees where the walker is but not its pose.
        Eigen::VectorXd found = problem.targets[f];
        found.tail(2) = Eigen::Vector2d(0.5, -0.5);
        tracker.SetRedetections({found});
      }
      estimate = tracker.Update(problem.CostAt(f), rng);
    }
    return (estimate.state.head<3>() - problem.targets.back().head<3>()).norm();
  };
  EXPECT_GT(final_pelvis_error(false), 150.0);  // measured 264 mm: the modes creep after it
  EXPECT_LT(final_pelvis_error(true), 30.0);
}

// Two equally good places for the walker, 200 mm apart along x (monocular
// depth): a mode on each, and the estimate's pelvis is the modes' weighted
// mean, between the two, while the pose stays the heaviest mode's.
TEST(MhtTest, EstimatePelvisIsTheModesWeightedMean) {
  std::vector<Eigen::VectorXd> poses(2, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  Eigen::VectorXd other = problem.targets[1];
  other[0] += 200.0;
  ToyProblem second = problem;
  second.targets[1] = other;
  const BatchCost either = [&](const Eigen::MatrixXd& states) {
    return Eigen::VectorXd(problem.CostAt(1)(states).cwiseMin(second.CostAt(1)(states)));
  };
  auto estimate = [&](bool mean_pelvis) {
    MhtOptions options = ToyOptions();
    options.mean_pelvis = mean_pelvis;
    MhtTracker tracker(options, LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    Eigen::VectorXd start = problem.targets[0];
    Eigen::VectorXd start_other = start;
    start_other[0] += 200.0;
    tracker.InitializeModes({start, start_other});
    std::mt19937_64 rng(3);
    return tracker.Update(either, rng);
  };
  const FrameEstimate mean = estimate(true);
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  double heaviest_weight = 0;
  Eigen::VectorXd heaviest_latent;
  for (const MhtModeSummary& mode : std::get<MhtSummary>(mean.summary).modes) {
    expected += mode.weight * mode.pelvis_mm;
    if (mode.weight > heaviest_weight) {
      heaviest_weight = mode.weight;
      heaviest_latent = mode.latent;
    }
  }
  EXPECT_LT((mean.state.head<3>() - expected).norm(), 1e-9);
  EXPECT_LT((mean.state.tail(2) - heaviest_latent).norm(), 1e-12);
  // Both places hold weight, so the mean lies well inside the 200 mm gap.
  EXPECT_GT(mean.state[0] - problem.targets[1][0], 40.0);
  EXPECT_LT(mean.state[0] - problem.targets[1][0], 160.0);
  // Without it, the estimate is one of the two places.
  const FrameEstimate heaviest = estimate(false);
  const double offset = heaviest.state[0] - problem.targets[1][0];
  EXPECT_LT(std::min(std::abs(offset), std::abs(offset - 200.0)), 30.0);
}

// Two equally good headings, 0.6 rad apart (the silhouette's ambiguity at a
// turn): a mode on each. A heading prior at the second makes its mode the
// heaviest and the estimate face that way; without one the first mode,
// its own prediction's, keeps its share.
TEST(MhtTest, HeadingPriorDecidesBetweenEquallyGoodHeadings) {
  std::vector<Eigen::VectorXd> poses(2, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  ToyProblem turned = problem;
  turned.targets[1][kStateHeadingRow] += 0.6;
  const BatchCost either = [&](const Eigen::MatrixXd& states) {
    return Eigen::VectorXd(problem.CostAt(1)(states).cwiseMin(turned.CostAt(1)(states)));
  };
  auto run = [&](std::optional<MhtTracker::HeadingPrior> prior) {
    MhtOptions options = ToyOptions();
    MhtTracker tracker(options, LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    Eigen::VectorXd start = problem.targets[0];
    Eigen::VectorXd start_turned = start;
    start_turned[kStateHeadingRow] += 0.6;
    tracker.InitializeModes({start, start_turned});
    tracker.SetHeadingPrior(prior);
    std::mt19937_64 rng(5);
    return tracker.Update(either, rng);
  };
  const double turned_heading = turned.targets[1][kStateHeadingRow];
  const FrameEstimate guided = run(MhtTracker::HeadingPrior{turned_heading, 0.2});
  EXPECT_NEAR(guided.state[kStateHeadingRow], turned_heading, 0.05);
  double heaviest = 0;
  for (const MhtModeSummary& mode : std::get<MhtSummary>(guided.summary).modes) {
    heaviest = std::max(heaviest, mode.weight);
  }
  EXPECT_GT(heaviest, 0.9);  // the prior's 0.5 (0.6 / 0.2)^2 = 4.5 energy gap: e^-4.5 = 0.011
  // A prior a full turn away is the same prior.
  const FrameEstimate wrapped = run(MhtTracker::HeadingPrior{turned_heading + 2 * M_PI, 0.2});
  EXPECT_NEAR(wrapped.state[kStateHeadingRow], guided.state[kStateHeadingRow], 1e-12);
  const FrameEstimate free = run(std::nullopt);
  EXPECT_NEAR(free.state[kStateHeadingRow], problem.targets[1][kStateHeadingRow], 0.05);
}

// Two equally good depths along a viewing ray, a mode on each: a depth
// prior at the farther one makes its mode the heaviest and the estimate sit
// there; without one both keep their share, and the estimate (their mean
// pelvis) sits half-way.
TEST(MhtTest, DepthPriorDecidesBetweenEquallyGoodDepths) {
  std::vector<Eigen::VectorXd> poses(2, Eigen::Vector2d(0.0, 0.0));
  ToyProblem problem = ToyWalkerProblem(poses);
  const Eigen::Vector3d near = problem.targets[1].segment<3>(kStatePelvisRow);
  const Eigen::Vector3d camera = near - Eigen::Vector3d(1500, 0, 4000);
  const Eigen::Vector3d ray = (near - camera).normalized();
  ToyProblem farther = problem;
  farther.targets[1].segment<3>(kStatePelvisRow) += 300 * ray;
  const BatchCost either = [&](const Eigen::MatrixXd& states) {
    return Eigen::VectorXd(problem.CostAt(1)(states).cwiseMin(farther.CostAt(1)(states)));
  };
  auto run = [&](std::optional<DepthPrior> prior) {
    MhtTracker tracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
    Eigen::VectorXd start = problem.targets[0];
    Eigen::VectorXd start_far = start;
    start_far.segment<3>(kStatePelvisRow) += 300 * ray;
    tracker.InitializeModes({start, start_far});
    tracker.SetDepthPrior(prior);
    std::mt19937_64 rng(5);
    return tracker.Update(either, rng);
  };
  const double far_distance = (near + 300 * ray - camera).norm();
  const FrameEstimate guided = run(DepthPrior{camera, far_distance, 100});
  EXPECT_NEAR((guided.state.segment<3>(kStatePelvisRow) - camera).norm(), far_distance, 30);
  const FrameEstimate free = run(std::nullopt);
  EXPECT_NEAR((free.state.segment<3>(kStatePelvisRow) - camera).norm(), far_distance - 150, 30);
}

TEST(MhtTest, InvalidOptionsAndClustersAreErrors) {
  EXPECT_THROW(MhtTracker(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(0.04),
                          LatentFlow(Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd::Zero(3, 4))),
               Error);  // a 3-D flow for 2-D clusters
  MhtOptions blend = ToyOptions();
  blend.flow_blend = 1.5;
  EXPECT_THROW(MhtTracker(blend, LineClusters(), testing::ToyWalkerDynamics(0.04)), Error);
  MhtOptions bad = ToyOptions();
  bad.temperature = 0;
  EXPECT_THROW(MhtTracker(bad, LineClusters(), testing::ToyWalkerDynamics(0.04)), Error);
  std::vector<LatentCluster> clusters = LineClusters();
  clusters[1].covariance(0, 0) = -1;
  EXPECT_THROW(MhtTracker(ToyOptions(), clusters, testing::ToyWalkerDynamics(0.04)), Error);
  EXPECT_THROW(MhtTracker(ToyOptions(), {}, testing::ToyWalkerDynamics(0.04)), Error);
}

// Sec. 3.3's start (MhtOptions::centre_initial_modes): every mode at a
// cluster centre with the given pelvis and heading; by default the first
// mode keeps the given g.
TEST(MhtTest, CentredInitialModesStartAtTheClusterCentres) {
  Eigen::VectorXd state(StateDims(2));
  state << 100, 900, 3000, 0.3, 1.7, 0.4;  // g between clusters 0 and 1
  std::mt19937_64 rng(1);
  MhtOptions options = ToyOptions();
  options.centre_initial_modes = true;
  MhtTracker centred(options, LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  centred.Initialize(state, rng);
  ASSERT_EQ(centred.modes().size(), 3u);
  std::set<int> clusters;
  for (const MhtMode& mode : centred.modes()) {
    EXPECT_EQ(mode.state.head<4>(), state.head<4>());
    EXPECT_EQ(mode.state.tail<2>(), LineClusters()[mode.cluster].mean);
    EXPECT_DOUBLE_EQ(mode.weight, 1.0 / 3);
    clusters.insert(mode.cluster);
  }
  EXPECT_EQ(clusters.size(), 3u);  // one mode per centre

  MhtTracker given(ToyOptions(), LineClusters(), testing::ToyWalkerDynamics(1.0 / 30));
  given.Initialize(state, rng);
  EXPECT_EQ(given.modes().front().state, state);
}

}  // namespace
}  // namespace llctrack
