#include "llctrack/track/hypothesis_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/body/subject.h"
#include "llctrack/mocap/asf_amc.h"
#include "test_paths.h"

namespace llctrack {
namespace {

// The lowest point of a cap circle by brute force: 3,600 points around it.
double SampledLowest(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double radius) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d u = a.unitOrthogonal();
  const Eigen::Vector3d v = a.cross(u);
  double lowest = center.y();
  for (int k = 0; k < 3600; ++k) {
    const double t = 2 * M_PI * k / 3600;
    lowest = std::min(lowest, (center + radius * (std::cos(t) * u + std::sin(t) * v)).y());
  }
  return lowest;
}

TEST(HypothesisCostTest, LowestPointMatchesSampledCapCircles) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(-500, 500), radius(5, 80);
  for (int trial = 0; trial < 50; ++trial) {
    BodyGeometry geometry;
    double expected = std::numeric_limits<double>::infinity();
    for (int p = 0; p < 3; ++p) {
      const Eigen::Vector3d start(coordinate(rng), coordinate(rng), coordinate(rng));
      const Eigen::Vector3d end(coordinate(rng), coordinate(rng), coordinate(rng));
      const double r0 = radius(rng), r1 = radius(rng);
      geometry.parts.push_back(TaperedCylinder::Between(BodyPart::kTorso, start, end, r0, r1));
      expected = std::min(
          {expected, SampledLowest(start, end - start, r0), SampledLowest(end, end - start, r1)});
    }
    const double lowest = HypothesisCost::LowestPoint(geometry);
    EXPECT_LE(lowest, expected + 1e-9);
    EXPECT_NEAR(lowest, expected, 0.05);  // the samples miss the minimum by < r (1 - cos 0.05 deg)
  }
}

// Scores a geometry by the mean height of its cylinders' end points, so the
// cost sees any vertical shift.
class HeightLikelihood : public Likelihood {
 public:
  std::string name() const override { return "height"; }
  void Score(const Observation&, const std::vector<BodyGeometry>& batch,
             std::vector<CostTerms>* costs) override {
    costs->assign(batch.size(), CostTerms{});
    for (size_t k = 0; k < batch.size(); ++k) {
      double sum = 0;
      for (const TaperedCylinder& part : batch[k].parts) sum += part.start_mm.y() + part.end_mm.y();
      (*costs)[k].total = sum / (2.0 * batch[k].parts.size());
    }
  }
};

class GroundContactTest : public ::testing::Test {
 protected:
  GroundContactTest()
      : motion_(ReadAsfAmc(testing::AssetPath("cmu/amc/07/07_01.amc"))),
        pose_(PoseParameterization::ForSkeleton(motion_.skeleton)),
        body_(motion_.skeleton, pose_, DefaultSubject(motion_.skeleton)),
        decoder_(pose_.Dims()),
        cost_(body_, decoder_, &likelihood_) {}

  // Frames 0, 30, 60, 90 of the clip as tracker states, their pelvis raised
  // by `lift` mm.
  Eigen::MatrixXd States(double lift) {
    const std::vector<PoseState> poses = pose_.PoseStates(motion_);
    Eigen::MatrixXd states(cost_.state_dims(), 4);
    for (int k = 0; k < 4; ++k) states.col(k) = cost_.ToTrackerState(poses[30 * k]);
    states.row(kStatePelvisRow + 1).array() += lift;
    return states;
  }

  Motion motion_;
  PoseParameterization pose_;
  BodyModel body_;
  JointAngleDecoder decoder_;
  HeightLikelihood likelihood_;
  HypothesisCost cost_;
  Observation observation_;
};

TEST_F(GroundContactTest, EveryPoseStandsOnTheGroundWhateverItsPelvisHeight) {
  cost_.SetGround(-25.0);
  for (double lift : {0.0, 300.0, -200.0}) {
    for (const PoseState& pose : cost_.ToPoseStates(States(lift))) {
      BodyGeometry geometry;
      body_.Pose(pose, &geometry, nullptr);
      EXPECT_NEAR(HypothesisCost::LowestPoint(geometry), -25.0, 1e-6) << "lift " << lift;
    }
  }
  // The cost no longer depends on the state's pelvis height.
  const Eigen::VectorXd level = cost_.Evaluate(observation_, States(0.0));
  const Eigen::VectorXd raised = cost_.Evaluate(observation_, States(300.0));
  EXPECT_LT((level - raised).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(GroundContactTest, WithoutGroundThePelvisHeightIsKept) {
  const Eigen::MatrixXd states = States(300.0);
  const std::vector<PoseState> poses = cost_.ToPoseStates(states);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(poses[k].pelvis_mm.y(), states(kStatePelvisRow + 1, k));
  }
  const Eigen::VectorXd raised = cost_.Evaluate(observation_, states);
  const Eigen::VectorXd level = cost_.Evaluate(observation_, States(0.0));
  EXPECT_NEAR((raised - level).mean(), 300.0, 1e-6);
}

TEST(PersonBoxTermTest, NothingInsideTheEllipseAndTheSquaredExcessOutside) {
  PersonBoxTermOptions options;
  options.weight = 3.0;
  options.half_width = 0.1;                 // 10 px of the 100 px box
  options.half_height = 0.2;                // 20 px
  const cv::Rect2d box(100, 200, 40, 100);  // centre (120, 250)
  EXPECT_EQ(options.Cost({120, 250}, box), 0.0);
  EXPECT_EQ(options.Cost({127, 264}, box), 0.0);               // e = sqrt(0.49 + 0.49) < 1
  EXPECT_NEAR(options.Cost({140, 250}, box), 3.0, 1e-12);      // e = 2
  EXPECT_NEAR(options.Cost({120, 190}, box), 3.0 * 4, 1e-12);  // e = 3
  EXPECT_NEAR(options.Cost({100, 250}, box), options.Cost({140, 250}, box), 1e-12);
  options.weight = 0;
  EXPECT_EQ(options.Cost({140, 250}, box), 0.0);

  std::string error;
  EXPECT_TRUE(PersonBoxTermOptions().Check(&error)) << error;
  PersonBoxTermOptions bad;
  bad.weight = -1;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("weight"), std::string::npos) << error;
  bad = PersonBoxTermOptions();
  bad.half_width = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("half_width"), std::string::npos) << error;
}

TEST_F(GroundContactTest, ThePersonBoxTermAddsToTheCostOfAPelvisOffTheBox) {
  const Eigen::MatrixXd states = States(0.0);
  const std::vector<PoseState> poses = cost_.ToPoseStates(states);
  // A camera 6 m to the side of the walk, looking at the first pose's pelvis.
  Eigen::Vector3d walk = poses[3].pelvis_mm - poses[0].pelvis_mm;
  walk.y() = 0;
  const Eigen::Vector3d side = Eigen::Vector3d::UnitY().cross(walk).normalized();
  observation_.camera = LookAtCamera(poses[0].pelvis_mm + 6000 * side + Eigen::Vector3d(0, 500, 0),
                                     poses[0].pelvis_mm, 320, 240, 60.0);
  const Eigen::VectorXd plain = cost_.Evaluate(observation_, states);
  // A box of 60 px height around the first pelvis's image point.
  const Eigen::Vector2d first = observation_.camera.Project(poses[0].pelvis_mm);
  observation_.person_box_px = cv::Rect2d(first.x() - 10, first.y() - 30, 20, 60);
  // Off until set.
  EXPECT_EQ((cost_.Evaluate(observation_, states) - plain).cwiseAbs().maxCoeff(), 0.0);
  PersonBoxTermOptions options;
  options.weight = 2.0;
  options.half_width = 0.1;
  options.half_height = 0.2;
  cost_.SetPersonBoxTerm(options);
  const Eigen::VectorXd boxed = cost_.Evaluate(observation_, states);
  int outside = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d p = observation_.camera.Project(poses[k].pelvis_mm);
    const double e = std::hypot((p.x() - first.x()) / 6.0, (p.y() - first.y()) / 12.0);
    const double expected = e > 1 ? 2.0 * (e - 1) * (e - 1) : 0.0;
    outside += e > 1;
    EXPECT_NEAR(boxed[k] - plain[k], expected, 1e-9) << k;
  }
  EXPECT_EQ(boxed[0], plain[0]);
  EXPECT_GE(outside, 2);  // the walk's later poses leave the box
}

}  // namespace
}  // namespace llctrack
