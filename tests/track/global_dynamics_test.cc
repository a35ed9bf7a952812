#include "llctrack/track/global_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/track/tracker.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// A walker sampled at `fps` whose heading-frame motion follows known AR(1)
// processes, integrated with the model's own rule.
std::vector<PoseState> SimulateWalker(const GlobalDynamics& truth, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd state = Eigen::VectorXd::Zero(StateDims(0));
  state(1, 0) = 950;  // pelvis height
  Eigen::MatrixXd motion = truth.MeanMotion();
  std::vector<PoseState> states;
  for (int f = 0; f < frames; ++f) {
    PoseState s;
    s.pelvis_mm = state.col(0).head<3>();
    s.heading_rad = state(kStateHeadingRow, 0);
    states.push_back(s);
    truth.Propagate(1.0, rng, &state, &motion);
  }
  return states;
}

GlobalDynamics KnownDynamics(double interval) {
  std::array<Ar1Component, 4> c;
  c[0] = {0.0, 0.8, 20.0};     // lateral sway, mm/s
  c[1] = {0.0, 0.5, 30.0};     // vertical bounce
  c[2] = {1300.0, 0.9, 40.0};  // forward speed
  c[3] = {0.0, 0.95, 0.01};    // turning, rad/s
  return GlobalDynamics(c, interval);
}

TEST(GlobalDynamicsTest, FitRecoversKnownProcess) {
  const GlobalDynamics truth = KnownDynamics(1.0 / 30);
  std::vector<std::vector<PoseState>> sequences = {SimulateWalker(truth, 6000, 1),
                                                   SimulateWalker(truth, 3000, 2)};
  const GlobalDynamics fit = FitGlobalDynamics(sequences, 30.0, 1.0 / 30);
  EXPECT_NEAR(fit.frame_interval_s(), 1.0 / 30, 1e-12);
  for (int i = 0; i < 4; ++i) {
    const Ar1Component& t = truth.components()[i];
    const Ar1Component& f = fit.components()[i];
    EXPECT_NEAR(f.coefficient, t.coefficient, 0.03) << i;
    EXPECT_NEAR(f.noise_sd, t.noise_sd, 0.05 * t.noise_sd) << i;
    EXPECT_NEAR(f.mean, t.mean,
                4 * t.StationarySd() / std::sqrt(9000.0 * (1 - t.coefficient)) + 1e-3)
        << i;
  }
}

// Lag-one correlation of means of `block` consecutive values of a unit AR(1)
// process with coefficient a: sum_{i,j} a^|block + j - i| / sum_{i,j} a^|j - i|.
double BlockMeanAutocorrelation(double a, int block) {
  double within = 0, across = 0;
  for (int i = 0; i < block; ++i) {
    for (int j = 0; j < block; ++j) {
      within += std::pow(a, std::abs(j - i));
      across += std::pow(a, std::abs(block + j - i));
    }
  }
  return across / within;
}

TEST(GlobalDynamicsTest, FitAtHigherMocapRateUsesStride) {
  // Simulated at 120 fps, fitted for 30 fps: the fit must agree with the
  // 120 fps truth converted to 1/30 s.
  const GlobalDynamics truth = KnownDynamics(1.0 / 120);
  const GlobalDynamics fit = FitGlobalDynamics({SimulateWalker(truth, 40000, 3)}, 120.0, 1.0 / 30);
  EXPECT_NEAR(fit.frame_interval_s(), 1.0 / 30, 1e-12);
  // A velocity measured over 4 mocap frames is the mean of 4 consecutive
  // AR(1) values, so its lag-one autocorrelation is that of block means,
  // not a^4; the turn is slow enough (0.05 rad/s) to ignore.
  const double a = truth.components()[2].coefficient;
  EXPECT_NEAR(fit.components()[2].mean, 1300.0, 10.0);
  EXPECT_NEAR(fit.components()[2].coefficient, BlockMeanAutocorrelation(a, 4), 0.03);
}

TEST(GlobalDynamicsTest, ForIntervalRoundTripsAndKeepsStationarySd) {
  const GlobalDynamics a = KnownDynamics(1.0 / 120);
  const GlobalDynamics b = a.ForInterval(1.0 / 30);
  const GlobalDynamics back = b.ForInterval(1.0 / 120);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(b.components()[i].coefficient, std::pow(a.components()[i].coefficient, 4), 1e-12);
    EXPECT_NEAR(b.components()[i].StationarySd(), a.components()[i].StationarySd(), 1e-9);
    EXPECT_NEAR(back.components()[i].coefficient, a.components()[i].coefficient, 1e-12);
    EXPECT_NEAR(back.components()[i].noise_sd, a.components()[i].noise_sd, 1e-9);
  }
}

// Two walkers of different speeds, fitted apart and averaged: each
// component is the mean of the two fits' (one converted to the other's
// interval first), each walker counting once however long its walk.
TEST(GlobalDynamicsTest, AverageIsTheComponentMeanOfTheFits) {
  std::array<Ar1Component, 4> slow = KnownDynamics(1.0 / 30).components();
  slow[2] = {1000.0, 0.8, 30.0};
  const GlobalDynamics fast_fit =
      FitGlobalDynamics({SimulateWalker(KnownDynamics(1.0 / 30), 6000, 4)}, 30.0, 1.0 / 30);
  const GlobalDynamics slow_fit =
      FitGlobalDynamics({SimulateWalker(GlobalDynamics(slow, 1.0 / 30), 1500, 5)}, 30.0, 1.0 / 30);
  const GlobalDynamics slow_at_60 = slow_fit.ForInterval(1.0 / 60);
  const GlobalDynamics average = AverageGlobalDynamics({fast_fit, slow_at_60});
  EXPECT_EQ(average.frame_interval_s(), fast_fit.frame_interval_s());
  for (int i = 0; i < 4; ++i) {
    const Ar1Component& a = fast_fit.components()[i];
    const Ar1Component& b = slow_fit.components()[i];
    const Ar1Component& m = average.components()[i];
    EXPECT_NEAR(m.mean, 0.5 * (a.mean + b.mean), 1e-9) << i;
    EXPECT_NEAR(m.coefficient, 0.5 * (a.coefficient + b.coefficient), 1e-9) << i;
    EXPECT_NEAR(m.noise_sd, 0.5 * (a.noise_sd + b.noise_sd), 1e-6) << i;
  }
  // The forward speed lies between the walkers' (1000 and 1300 mm/s) at
  // their midpoint, not at a frame-weighted 1240.
  EXPECT_NEAR(average.components()[2].mean, 1150.0, 25.0);
  EXPECT_EQ(AverageGlobalDynamics({fast_fit}).components()[2].mean, fast_fit.components()[2].mean);
}

TEST(GlobalDynamicsTest, MeasureMotionInvertsIntegrate) {
  const GlobalDynamics d = KnownDynamics(0.04);
  Eigen::MatrixXd state = Eigen::VectorXd::Zero(StateDims(2));
  state.col(0).head<4>() << 100, 900, -300, 0.7;
  Eigen::MatrixXd motion(4, 1);
  motion << 50, -20, 1400, 0.3;
  Eigen::MatrixXd next = state;
  d.Integrate(motion, &next);
  EXPECT_TRUE(d.MeasureMotion(state.col(0), next.col(0)).isApprox(motion.col(0), 1e-12));
  // Forward (+z in the heading frame) at heading 0.7 + half the turn.
  const double mid = 0.7 + 0.5 * 0.3 * 0.04;
  EXPECT_NEAR(next(0, 0) - 100, (50 * std::cos(mid) + 1400 * std::sin(mid)) * 0.04, 1e-9);
}

// A walker at heading h that moves by the mean motion (without turning)
// travels along a displacement whose HeadingAlong is h again, whichever
// way the mean motion points in the heading frame.
TEST(GlobalDynamicsTest, HeadingAlongInvertsTheMeanMotion) {
  std::array<Ar1Component, 4> c;
  c[0] = {300.0, 0.8, 20.0};  // a mean drift to the side, so forward is not +z
  c[1] = {0.0, 0.5, 30.0};
  c[2] = {1300.0, 0.9, 40.0};
  c[3] = {0.0, 0.95, 0.01};
  const GlobalDynamics d(c, 1.0 / 30);
  Eigen::MatrixXd motion = d.MeanMotion();
  for (double heading : {-3.0, -1.2, 0.0, 0.4, 2.5, 7.0}) {
    Eigen::MatrixXd state = Eigen::VectorXd::Zero(StateDims(0));
    state(kStateHeadingRow, 0) = heading;
    Eigen::MatrixXd next = state;
    d.Integrate(motion, &next);
    const Eigen::Vector3d travel = next.col(0).head<3>() - state.col(0).head<3>() +
                                   Eigen::Vector3d(0, 250, 0);  // height is ignored
    EXPECT_NEAR(d.HeadingAlong(travel), std::remainder(heading, 2 * M_PI), 1e-9) << heading;
  }
}

TEST(GlobalDynamicsTest, ZeroNoisePropagationIsTheMean) {
  const GlobalDynamics d = KnownDynamics(1.0 / 30);
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(StateDims(0), 2);
  Eigen::MatrixXd motion = Eigen::MatrixXd::Zero(4, 2);
  std::mt19937_64 rng(1), untouched(1);
  d.Propagate(0.0, rng, &state, &motion);
  EXPECT_EQ(rng(), untouched());  // no draws
  EXPECT_NEAR(motion(2, 0), 1300 * (1 - 0.9), 1e-9);
  EXPECT_NEAR(motion(2, 1), motion(2, 0), 0);
}

TEST(GlobalDynamicsTest, JsonRoundTripAndErrors) {
  const GlobalDynamics d = KnownDynamics(1.0 / 25);
  const GlobalDynamics back = GlobalDynamics::FromJson(d.ToJson(), "d.json");
  EXPECT_DOUBLE_EQ(back.frame_interval_s(), d.frame_interval_s());
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(back.components()[i].mean, d.components()[i].mean);
    EXPECT_DOUBLE_EQ(back.components()[i].coefficient, d.components()[i].coefficient);
    EXPECT_DOUBLE_EQ(back.components()[i].noise_sd, d.components()[i].noise_sd);
  }
  nlohmann::json bad = d.ToJson();
  bad["components"][1]["coefficient"] = 1.5;
  try {
    GlobalDynamics::FromJson(bad, "d.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("d.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("v_y"), std::string::npos);
  }
  nlohmann::json missing = d.ToJson();
  missing.erase("frame_interval_s");
  EXPECT_THROW(GlobalDynamics::FromJson(missing, "d.json"), Error);
  // A name of the wrong type is a file error, not a JSON library exception
  // (found by tests/fuzz/priors_fuzz).
  nlohmann::json numeric_name = d.ToJson();
  numeric_name["components"][0]["name"] = 7;
  EXPECT_THROW(GlobalDynamics::FromJson(numeric_name, "d.json"), Error);
}

TEST(GlobalDynamicsTest, DriftsOfTheTrainingDataAreNotLearned) {
  // A walker that climbs, veers and turns steadily: only the forward speed
  // keeps its mean; the fit's other means are zero by construction.
  std::array<Ar1Component, 4> c;
  c[0] = {150.0, 0.8, 20.0};
  c[1] = {40.0, 0.5, 30.0};
  c[2] = {1300.0, 0.9, 40.0};
  c[3] = {0.05, 0.95, 0.01};
  const GlobalDynamics drifting(c, 1.0 / 30);
  const GlobalDynamics fit = FitGlobalDynamics({SimulateWalker(drifting, 4000, 5)}, 30.0, 1.0 / 30);
  EXPECT_EQ(fit.components()[0].mean, 0.0);
  EXPECT_EQ(fit.components()[1].mean, 0.0);
  EXPECT_NEAR(fit.components()[2].mean, 1300.0, 20.0);
  EXPECT_EQ(fit.components()[3].mean, 0.0);
}

TEST(GlobalDynamicsTest, TooShortMotionIsAnError) {
  std::vector<PoseState> two(2);
  EXPECT_THROW(FitGlobalDynamics({two}, 120.0, 1.0 / 30), Error);
}

}  // namespace
}  // namespace llctrack
