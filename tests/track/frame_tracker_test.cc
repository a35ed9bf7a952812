// The per-frame engine with a scripted Tracker on a rendered observation of
// the test subject: the initial frame reports the given pose scored on its
// observation, a measured frame runs the tracker between the extension's
// calls, frames without a person are only predicted, ground contact puts
// every hypothesis on the initial pose's ground, and a search draws from the
// engine's generator.
#include "llctrack/track/frame_tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "likelihood/likelihood_test_scene.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::LikelihoodScene;

constexpr int kFrame = 30;

// What the scripted tracker and the extension saw, in call order.
struct Script {
  std::vector<std::string> calls;
  Eigen::VectorXd last_costs;  // the costs of the tracker's last batch
};

// Holds its state; an Update scores the held state and one moved by `offset`
// (a state vector) and keeps the cheaper, the held one on a tie.
class ScriptedTracker : public Tracker {
 public:
  ScriptedTracker(int pose_dims, Eigen::VectorXd offset, Script* script)
      : pose_dims_(pose_dims), offset_(std::move(offset)), script_(script) {}
  std::string method() const override { return "scripted"; }
  int pose_dims() const override { return pose_dims_; }
  void Initialize(const Eigen::VectorXd& state, std::mt19937_64& /*rng*/) override {
    script_->calls.push_back("initialize");
    state_ = state;
  }
  FrameEstimate Update(const BatchCost& cost, std::mt19937_64& /*rng*/) override {
    script_->calls.push_back("update");
    Eigen::MatrixXd batch(state_.size(), 2);
    batch.col(0) = state_;
    batch.col(1) = state_ + offset_;
    script_->last_costs = EvaluateBatch(cost, batch);
    const int best = script_->last_costs[1] < script_->last_costs[0] ? 1 : 0;
    state_ = batch.col(best);
    FrameEstimate estimate;
    estimate.state = state_;
    estimate.cost = script_->last_costs[best];
    estimate.evaluations = 2;
    ParticleStats stats;
    stats.particles = 2;
    estimate.summary = stats;
    return estimate;
  }
  FrameEstimate Predict(std::mt19937_64& /*rng*/) override {
    script_->calls.push_back("predict");
    FrameEstimate estimate;
    estimate.state = state_;
    estimate.measured = false;
    return estimate;
  }

 private:
  int pose_dims_;
  Eigen::VectorXd offset_;
  Script* script_;
  Eigen::VectorXd state_;
};

// Holds its state and reports two modes: the held state (weight 0.75, the
// estimate) and one whose pose coordinates are moved by `offset` (0.25).
class TwoModeTracker : public ScriptedTracker {
 public:
  TwoModeTracker(int pose_dims, Eigen::VectorXd offset, Script* script)
      : ScriptedTracker(pose_dims, Eigen::VectorXd::Zero(StateDims(pose_dims)), script),
        offset_(std::move(offset)) {}
  FrameEstimate Update(const BatchCost& cost, std::mt19937_64& rng) override {
    FrameEstimate estimate = ScriptedTracker::Update(cost, rng);
    MhtSummary summary;
    summary.modes.resize(2);
    summary.modes[0].weight = 0.75;
    summary.modes[0].latent = estimate.state.tail(pose_dims());
    summary.modes[1].id = 1;
    summary.modes[1].weight = 0.25;
    summary.modes[1].latent = summary.modes[0].latent + offset_;
    estimate.summary = summary;
    return estimate;
  }

 private:
  Eigen::VectorXd offset_;
};

class RecordingExtension : public FrameExtension {
 public:
  explicit RecordingExtension(Script* script) : script_(script) {}
  void OnInitialize(const Eigen::VectorXd& /*state*/, const PoseState& /*pose*/) override {
    script_->calls.push_back("on_initialize");
  }
  void BeforeUpdate(const FrameContext& context) override {
    script_->calls.push_back("before " + std::to_string(context.frame));
  }
  void AfterEstimate(const PoseState& /*pose*/, FrameEstimate* estimate) override {
    script_->calls.push_back(estimate->measured ? "after measured" : "after predicted");
  }

 private:
  Script* script_;
};

class FrameTrackerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const LikelihoodScene& scene = LikelihoodScene::Get();
    pose_ = body().pose_parameterization().FromChannels(scene.Channels(kFrame));
    camera_ = scene.CameraFor(kFrame);
    observation_options_.width = 160;
    observation_options_.height = 120;
    BodyGeometry geometry;
    body().Pose(pose_, &geometry, nullptr);
    observation_ = testing::SyntheticObservation(geometry, camera_, observation_options_);
    options_.likelihood = "analytic";
    options_.ground_contact = false;
  }

  static const BodyModel& body() { return *LikelihoodScene::Get().model; }
  int dims() const { return body().pose_parameterization().Dims(); }

  // An offset of `mm` along world axis `axis` of the pelvis.
  Eigen::VectorXd PelvisOffset(int axis, double mm) const {
    Eigen::VectorXd offset = Eigen::VectorXd::Zero(StateDims(dims()));
    offset[kStatePelvisRow + axis] = mm;
    return offset;
  }

  std::unique_ptr<FrameTracker> Engine(const Eigen::VectorXd& offset) {
    return std::make_unique<FrameTracker>(
        options_, body(), std::make_unique<JointAngleDecoder>(dims()),
        std::make_unique<ScriptedTracker>(dims(), offset, &script_),
        std::make_unique<RecordingExtension>(&script_));
  }

  Observation Filled(unsigned char value) const {
    const cv::Mat silhouette(camera_.height, camera_.width, CV_8UC1, cv::Scalar(value));
    return MakeObservation(silhouette, camera_, observation_options_);
  }

  double IndependentCost(const PoseState& pose) const {
    BodyGeometry geometry;
    body().Pose(pose, &geometry, nullptr);
    return MakeLikelihood("analytic", options_.likelihood_options)
        ->ScoreOne(observation_, geometry)
        .total;
  }

  PoseState pose_;
  Camera camera_;
  ObservationOptions observation_options_;
  Observation observation_;
  FrameTrackerOptions options_;
  Script script_;
};

TEST_F(FrameTrackerTest, TheInitialFrameReportsTheGivenPoseScoredOnItsObservation) {
  auto engine = Engine(PelvisOffset(0, 100.0));
  engine->Initialize(pose_);
  const FrameResult first = engine->Track(0, observation_);
  EXPECT_TRUE(first.initial);
  EXPECT_FALSE(first.person_absent);
  EXPECT_EQ(first.pose.y, pose_.y);
  EXPECT_EQ(first.pose.pelvis_mm, pose_.pelvis_mm);
  EXPECT_EQ(first.tracked_pelvis_mm, pose_.pelvis_mm);
  EXPECT_EQ(first.evaluations, 1);
  EXPECT_NEAR(first.cost, IndependentCost(pose_), 1e-9);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(first.summary));
  Markers markers;
  body().Pose(pose_, nullptr, &markers);
  EXPECT_EQ(first.markers.ToVector(), markers.ToVector());
  // No tracker step on the initial frame; the extension saw the start.
  EXPECT_THAT(script_.calls, ElementsAre("initialize", "on_initialize", "after measured"));
}

TEST_F(FrameTrackerTest, AMeasuredFrameRunsTheTrackerBetweenTheExtensionsCalls) {
  auto engine = Engine(PelvisOffset(0, 100.0));
  engine->Initialize(pose_);
  const FrameResult first = engine->Track(0, observation_);
  script_.calls.clear();
  const FrameResult second = engine->Track(1, observation_);
  EXPECT_THAT(script_.calls, ElementsAre("before 1", "update", "after measured"));
  EXPECT_FALSE(second.initial);
  EXPECT_EQ(second.frame, 1);
  EXPECT_EQ(second.evaluations, 2);
  // The true pose beats the one 100 mm to the side, and costs what it did.
  ASSERT_EQ(script_.last_costs.size(), 2);
  EXPECT_LT(script_.last_costs[0], script_.last_costs[1]);
  EXPECT_EQ(second.pose.pelvis_mm, pose_.pelvis_mm);
  EXPECT_NEAR(second.cost, first.cost, 1e-12);
  ASSERT_TRUE(std::holds_alternative<ParticleStats>(second.summary));
  EXPECT_EQ(std::get<ParticleStats>(second.summary).particles, 2);
}

TEST_F(FrameTrackerTest, AnMhtsPoseIsItsModesWeightedMeanUnlessTurnedOff) {
  // The second mode's left knee bent 0.4 rad more: the mean bends it 0.1.
  const int knee = body().pose_parameterization().ComponentIndex("ltibia.rx");
  ASSERT_GE(knee, 0);
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(dims());
  offset[knee] = 0.4;
  for (const bool mean : {true, false}) {
    SCOPED_TRACE(mean ? "mean" : "heaviest");
    options_.mean_mode_pose = mean;
    auto engine = std::make_unique<FrameTracker>(
        options_, body(), std::make_unique<JointAngleDecoder>(dims()),
        std::make_unique<TwoModeTracker>(dims(), offset, &script_), nullptr);
    engine->Initialize(pose_);
    const FrameResult first = engine->Track(0, observation_);
    const FrameResult second = engine->Track(1, observation_);
    const Eigen::VectorXd expected = pose_.y + (mean ? 0.25 : 0.0) * offset;
    EXPECT_LT((second.pose.y - expected).cwiseAbs().maxCoeff(), 1e-12);
    // The pelvis, the heading and the cost stay the heaviest mode's.
    EXPECT_EQ(second.pose.pelvis_mm, pose_.pelvis_mm);
    EXPECT_EQ(second.pose.heading_rad, pose_.heading_rad);
    EXPECT_NEAR(second.cost, first.cost, 1e-12);
    // The markers are those of the reported pose.
    Markers markers;
    body().Pose(second.pose, nullptr, &markers);
    EXPECT_LT((markers[MarkerId::kLeftAnkle] - second.markers[MarkerId::kLeftAnkle]).norm(), 1e-9);
  }
}

TEST(ModesMeanPose, NeedsAnMhtSummaryWithTwoWeightedModes) {
  const JointAngleDecoder decoder(2);
  EXPECT_FALSE(ModesMeanPose(TrackerSummary(), decoder));
  EXPECT_FALSE(ModesMeanPose(TrackerSummary(ParticleStats()), decoder));
  MhtSummary summary;
  summary.modes.resize(1);
  summary.modes[0].weight = 1;
  summary.modes[0].latent = Eigen::Vector2d(1, 2);
  EXPECT_FALSE(ModesMeanPose(summary, decoder));
  summary.modes.push_back(summary.modes[0]);
  summary.modes[1].latent = Eigen::Vector2d(3, -2);
  summary.modes[0].weight = summary.modes[1].weight = 0;
  EXPECT_FALSE(ModesMeanPose(summary, decoder));
  // Weights need not sum to one: 1 and 3 weigh 0.25 and 0.75.
  summary.modes[0].weight = 1;
  summary.modes[1].weight = 3;
  const std::optional<Eigen::VectorXd> mean = ModesMeanPose(summary, decoder);
  ASSERT_TRUE(mean);
  EXPECT_NEAR((*mean)[0], 2.5, 1e-12);
  EXPECT_NEAR((*mean)[1], -1.0, 1e-12);
}

TEST_F(FrameTrackerTest, FramesWithoutAPersonAreOnlyPredicted) {
  auto engine = Engine(PelvisOffset(0, 100.0));
  engine->Initialize(pose_);
  const FrameResult initial_empty = engine->Track(0, Filled(0));
  EXPECT_TRUE(initial_empty.initial);
  EXPECT_TRUE(initial_empty.person_absent);
  EXPECT_EQ(initial_empty.cost, 0.0);
  EXPECT_EQ(initial_empty.evaluations, 0);
  script_.calls.clear();
  const FrameResult absent = engine->Track(1, Filled(0));
  EXPECT_TRUE(absent.person_absent);
  EXPECT_FALSE(absent.foreground_everywhere);
  const FrameResult everywhere = engine->Track(2, Filled(255));
  EXPECT_TRUE(everywhere.foreground_everywhere);
  EXPECT_FALSE(everywhere.person_absent);
  for (const FrameResult& frame : {absent, everywhere}) {
    EXPECT_EQ(frame.cost, 0.0);
    EXPECT_EQ(frame.evaluations, 0);
    EXPECT_EQ(frame.pose.pelvis_mm, pose_.pelvis_mm);
  }
  EXPECT_THAT(script_.calls,
              ElementsAre("predict", "after predicted", "predict", "after predicted"));
}

// A hypothesis lifted 100 mm is put back on the initial pose's ground, so it
// scores like the pose itself; without ground contact it floats and scores worse.
TEST_F(FrameTrackerTest, GroundContactPutsEveryHypothesisOnTheInitialGround) {
  for (bool ground : {true, false}) {
    options_.ground_contact = ground;
    auto engine = Engine(PelvisOffset(1, 100.0));
    engine->Initialize(pose_);
    engine->Track(0, observation_);
    engine->Track(1, observation_);
    ASSERT_EQ(script_.last_costs.size(), 2);
    if (ground) {
      EXPECT_NEAR(script_.last_costs[1], script_.last_costs[0], 1e-9);
    } else {
      EXPECT_GT(script_.last_costs[1], script_.last_costs[0] + 0.01);
    }
  }
}

// The person stands 40 mm above the initial pose's ground (a floor that rises
// along the walk): with adaptation the ground climbs to them, by at most
// max_step_mm a frame and max_offset_mm in all; without it the ground stays.
TEST_F(FrameTrackerTest, AnAdaptedGroundFollowsAPersonStandingHigher) {
  PoseState lifted = pose_;
  lifted.pelvis_mm.y() += 40.0;
  BodyGeometry geometry;
  body().Pose(lifted, &geometry, nullptr);
  const Observation higher = testing::SyntheticObservation(geometry, camera_, observation_options_);
  options_.ground_contact = true;
  auto ground_after = [&](double probe_mm, double max_offset_mm, int frames) {
    options_.ground_adapt.probe_mm = probe_mm;
    options_.ground_adapt.max_step_mm = 2.0;
    options_.ground_adapt.max_offset_mm = max_offset_mm;
    auto engine = Engine(PelvisOffset(0, 0.0));
    engine->Initialize(pose_);
    const double initial = *engine->cost().ground_y_mm();
    std::vector<double> grounds;
    for (int f = 0; f < frames; ++f) {
      engine->Track(f, higher);
      grounds.push_back(*engine->cost().ground_y_mm() - initial);
    }
    for (size_t i = 1; i < grounds.size(); ++i) {
      EXPECT_LE(std::abs(grounds[i] - grounds[i - 1]), 2.0 + 1e-9);
    }
    EXPECT_EQ(grounds[0], 0.0);  // the initial frame does not adapt
    return grounds.back();
  };
  EXPECT_EQ(ground_after(0.0, 200.0, 10), 0.0);
  const double adapted = ground_after(10.0, 200.0, 40);
  EXPECT_GT(adapted, 25.0);
  EXPECT_LT(adapted, 55.0);
  EXPECT_NEAR(ground_after(10.0, 12.0, 40), 12.0, 1e-9);
}

TEST(GroundAdaptStepTest, MovesToTheParabolasVertexWithinTheLargestStep) {
  GroundAdaptOptions options;
  options.probe_mm = 10.0;
  options.max_step_mm = 5.0;
  // cost(x) = (x - 3)^2 at x = -10, 0, 10: the vertex is at +3.
  EXPECT_NEAR(GroundAdaptStep(169.0, 9.0, 49.0, options), 3.0, 1e-12);
  EXPECT_NEAR(GroundAdaptStep(49.0, 9.0, 169.0, options), -3.0, 1e-12);
  // Vertex at +20: one full step.
  EXPECT_EQ(GroundAdaptStep(900.0, 400.0, 100.0, options), 5.0);
  EXPECT_EQ(GroundAdaptStep(1.0, 1.0, 1.0, options), 0.0);
  // Not convex: a full step towards the cheaper probe.
  EXPECT_EQ(GroundAdaptStep(1.0, 2.0, 1.5, options), -5.0);
  EXPECT_EQ(GroundAdaptStep(2.0, 1.0, 0.5, options), 5.0);
}

TEST(GroundAdaptStepTest, BadOptionsFailTheirCheck) {
  std::string error;
  GroundAdaptOptions options;
  EXPECT_TRUE(options.Check(&error));
  EXPECT_FALSE(options.enabled());
  options.probe_mm = -1.0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, HasSubstr("probe_mm"));
  options = GroundAdaptOptions();
  options.max_step_mm = 0.0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, HasSubstr("max_step_mm"));
  options = GroundAdaptOptions();
  options.max_offset_mm = -1.0;
  EXPECT_FALSE(options.Check(&error));
  FrameTrackerOptions frame;
  frame.ground_adapt.probe_mm = std::nan("");
  EXPECT_FALSE(frame.Check(&error));
}

TEST_F(FrameTrackerTest, ASearchScoresThroughTheEngineAndDrawsFromItsGenerator) {
  options_.seed = 9;
  std::vector<std::uint64_t> draws;
  for (int run = 0; run < 2; ++run) {
    auto engine = Engine(PelvisOffset(0, 100.0));
    const PoseState found =
        engine->InitializeBySearch([&](Likelihood* likelihood, std::mt19937_64& rng) {
          EXPECT_NE(likelihood, nullptr);
          draws.push_back(rng());
          return pose_;
        });
    EXPECT_EQ(found.pelvis_mm, pose_.pelvis_mm);
    EXPECT_TRUE(engine->Track(0, observation_).initial);
  }
  const std::uint64_t first_draw = std::mt19937_64(9)();
  EXPECT_THAT(draws, ElementsAre(first_draw, first_draw));
}

TEST_F(FrameTrackerTest, MismatchedPartsAndBadOptionsAreErrors) {
  auto make = [&](int decoder_dims) {
    return FrameTracker(options_, body(), std::make_unique<JointAngleDecoder>(decoder_dims),
                        std::make_unique<ScriptedTracker>(dims(), PelvisOffset(0, 1), &script_));
  };
  try {
    make(dims() + 1);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pose coordinates"));
  }
  options_.min_person_area_fraction = 1.0;
  EXPECT_THROW(make(dims()), Error);
  options_ = FrameTrackerOptions();
  options_.likelihood = "nope";
  EXPECT_THROW(make(dims()), Error);
  options_ = FrameTrackerOptions();
  auto engine = Engine(PelvisOffset(0, 1));
  PoseState malformed = pose_;
  malformed.y.resize(3);
  EXPECT_THROW(engine->Initialize(malformed), Error);
}

}  // namespace
}  // namespace llctrack
