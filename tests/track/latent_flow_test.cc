#include "llctrack/track/latent_flow.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "llctrack/track/motion_priors.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// Training points on a grid over x in [-1, 4], y in [-0.2, 0.2] (spacing
// 0.1), each with the step field(x, y) = {step x, step y}.
template <typename Field>
LatentFlow GridFlow(Field field) {
  Eigen::MatrixXd points(2, 51 * 5), steps(2, 51 * 5);
  Eigen::Index n = 0;
  for (int i = -10; i <= 40; ++i) {
    for (int j = -2; j <= 2; ++j, ++n) {
      const std::array<double, 2> step = field(0.1 * i, 0.1 * j);
      points.col(n) << 0.1 * i, 0.1 * j;
      steps.col(n) << step[0], step[1];
    }
  }
  return LatentFlow(points, steps);
}

using Step = std::array<double, 2>;

TEST(LatentFlowTest, ConstantFieldIsReturnedAnywhere) {
  const LatentFlow flow = GridFlow([](double, double) { return Step{0.3, -0.1}; });
  const Eigen::MatrixXd queries =
      (Eigen::MatrixXd(2, 3) << 0.0, 1.234, 20.0, 0.0, 0.05, 5.0).finished();
  for (Eigen::Index q = 0; q < queries.cols(); ++q) {
    const Eigen::VectorXd step = flow.StepAt(queries.col(q));
    EXPECT_NEAR(step[0], 0.3, 1e-12);
    EXPECT_NEAR(step[1], -0.1, 1e-12);
  }
}

TEST(LatentFlowTest, AveragesOnlyTheNearbySteps) {
  // Steps point right for x < 1.5 and left beyond: a query deep on either
  // side sees only its own side's steps.
  const LatentFlow flow = GridFlow([](double x, double) {
    return Step{x < 1.5 ? 0.2 : -0.2, 0.0};
  });
  EXPECT_NEAR(flow.StepAt(Eigen::Vector2d(0.42, 0.03))[0], 0.2, 1e-12);
  EXPECT_NEAR(flow.StepAt(Eigen::Vector2d(3.1, -0.07))[0], -0.2, 1e-12);
  // A linear field at a query with symmetric neighbours (itself, its 4
  // edge and 4 diagonal neighbours on the grid): the field there.
  const LatentFlow linear = GridFlow([](double x, double) { return Step{0.5 * (1 + x), 0.0}; });
  EXPECT_NEAR(linear.StepAt(Eigen::Vector2d(0.5, 0.0), 9)[0], 0.75, 1e-9);
}

TEST(LatentFlowTest, EmptyFlowStepsNowhere) {
  const LatentFlow empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.StepAt(Eigen::Vector3d(1, 2, 3)), Eigen::VectorXd::Zero(3));
}

TEST(LatentFlowTest, ScaledScalesTheStepsOnly) {
  const LatentFlow flow = GridFlow([](double, double y) { return Step{y, 1.0}; });
  const LatentFlow half = flow.Scaled(0.5);
  EXPECT_EQ(half.points(), flow.points());
  EXPECT_TRUE(half.steps().isApprox(0.5 * flow.steps()));
}

TEST(LatentFlowTest, JsonRoundTripIsExact) {
  const LatentFlow flow = GridFlow([](double x, double y) {
    return Step{std::sin(x) / 3.0, x * y};
  });
  const LatentFlow back = LatentFlow::FromJson(flow.ToJson(), "flow.json");
  EXPECT_EQ(back.points(), flow.points());
  EXPECT_EQ(back.steps(), flow.steps());
}

TEST(LatentFlowTest, MalformedJsonNamesTheSourceAndTheProblem) {
  auto message = [](const nlohmann::json& json) {
    try {
      LatentFlow::FromJson(json, "m.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const nlohmann::json good = {{"points", {{0.0, 1.0}, {2.0, 3.0}}},
                               {"steps", {{0.1, 0.2}, {0.3, 0.4}}}};
  EXPECT_EQ(LatentFlow::FromJson(good, "m.json").size(), 2);
  nlohmann::json short_row = good;
  short_row["steps"][1] = {0.3};
  EXPECT_NE(message(short_row).find("m.json: latent flow: 'steps' row 1 must hold 2 numbers"),
            std::string::npos)
      << message(short_row);
  nlohmann::json text = good;
  text["points"][0][1] = "x";
  EXPECT_NE(message(text).find("'points' row 0 holds a non-finite value"), std::string::npos);
  nlohmann::json uneven = good;
  uneven["steps"].erase(1);
  EXPECT_NE(message(uneven).find("as many rows"), std::string::npos);
  EXPECT_NE(message(nlohmann::json::object()).find("'points' must be a non-empty array"),
            std::string::npos);
}

TEST(LatentFlowTest, MotionPriorsCarryTheFlowAndReadFilesWithout) {
  MotionPriors priors;
  priors.pose_step_sd = Eigen::Vector2d(0.01, 0.02);
  priors.component_names = {"a", "b"};
  priors.latent_flow = GridFlow([](double x, double) { return Step{x, 0.25}; });
  nlohmann::json json = priors.ToJson();
  const MotionPriors back = MotionPriors::FromJson(json, "priors.json");
  EXPECT_EQ(back.latent_flow.points(), priors.latent_flow.points());
  EXPECT_EQ(back.latent_flow.steps(), priors.latent_flow.steps());
  // At half the frame interval the steps halve.
  EXPECT_TRUE(back.ForInterval(priors.frame_interval_s / 2)
                  .latent_flow.steps()
                  .isApprox(0.5 * priors.latent_flow.steps()));
  // Priors written before the flow existed load with an empty one.
  json.erase("latent_flow");
  EXPECT_TRUE(MotionPriors::FromJson(json, "old.json").latent_flow.empty());
  // A format of the wrong type is a file error, not a JSON library exception
  // (found by tests/fuzz/priors_fuzz).
  json["format"] = 777;
  EXPECT_THROW(MotionPriors::FromJson(json, "bad.json"), Error);
}

}  // namespace
}  // namespace llctrack
