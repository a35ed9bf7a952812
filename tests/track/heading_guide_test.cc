#include "llctrack/track/heading_guide.h"

#include <gtest/gtest.h>

#include <cmath>

#include "llctrack/util/angle.h"
#include "llctrack/util/error.h"
#include "toy_problem.h"

namespace llctrack {
namespace {

constexpr double kDt = 1.0 / 30;

// A walk at 1,400 mm/s: straight along heading `first_rad` for `before`
// frames, then turning left by `turn_rad` over `turn_frames` frames, then
// straight again for `after` frames. Returns positions and true headings.
void TurningWalk(double first_rad, double turn_rad, int before, int turn_frames, int after,
                 std::vector<Eigen::Vector3d>* pelvis, std::vector<double>* heading) {
  Eigen::Vector3d p(0, 950, 0);
  double h = first_rad;
  for (int t = 0; t < before + turn_frames + after; ++t) {
    pelvis->push_back(p);
    heading->push_back(h);
    if (t >= before && t < before + turn_frames) h += turn_rad / turn_frames;
    p += 1400.0 * kDt * Eigen::Vector3d(std::sin(h), 0, std::cos(h));
  }
}

TEST(HeadingGuideTest, StraightWalkIsGuidedAlongItsTravelAndNotTriggered) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<double> heading;
  TurningWalk(0.7, 0.0, 60, 0, 0, &pelvis, &heading);
  const GlobalDynamics dynamics = testing::ToyWalkerDynamics(kDt);  // no lateral mean speed
  const HeadingGuide guide = MakeHeadingGuide(pelvis, heading, kDt, dynamics, {});
  ASSERT_EQ(guide.heading_rad.size(), pelvis.size());
  for (size_t t = 0; t < pelvis.size(); ++t) {
    ASSERT_TRUE(guide.heading_rad[t].has_value()) << t;
    EXPECT_NEAR(*guide.heading_rad[t], 0.7, 1e-9) << t;
  }
  EXPECT_LT(guide.max_disagreement_rad, 1e-9);
  EXPECT_FALSE(guide.triggered);
}

// Each frame's guide is the direction of the displacement over +-half_window
// frames (clipped at the ends): computed here frame by frame from the
// positions.
TEST(HeadingGuideTest, GuideIsTheDirectionOfTheWindowedDisplacement) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<double> heading;
  TurningWalk(-2.5, M_PI / 2, 30, 12, 30, &pelvis, &heading);
  HeadingGuideOptions options;
  options.half_window = 5;
  const HeadingGuide guide =
      MakeHeadingGuide(pelvis, heading, kDt, testing::ToyWalkerDynamics(kDt), options);
  const int n = static_cast<int>(pelvis.size());
  for (int t = 0; t < n; ++t) {
    const Eigen::Vector3d d = pelvis[std::min(n - 1, t + 5)] - pelvis[std::max(0, t - 5)];
    ASSERT_TRUE(guide.heading_rad[t].has_value());
    EXPECT_NEAR(WrapAngle(*guide.heading_rad[t] - std::atan2(d.x(), d.z())), 0.0, 1e-12) << t;
  }
}

// A tracker that kept facing the first way after a 90-degree corner: the
// guide points along the new travel and the disagreement triggers it; a
// tracker that followed the corner does not.
TEST(HeadingGuideTest, MissedCornerTriggersFollowedCornerDoesNot) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<double> truth;
  TurningWalk(0.0, M_PI / 2, 30, 12, 40, &pelvis, &truth);
  const GlobalDynamics dynamics = testing::ToyWalkerDynamics(kDt);
  const std::vector<double> stuck(truth.size(), 0.0);
  const HeadingGuide missed = MakeHeadingGuide(pelvis, stuck, kDt, dynamics, {});
  EXPECT_TRUE(missed.triggered);
  EXPECT_GT(missed.max_disagreement_rad, 1.4);  // 90 degrees, less the window's blur
  EXPECT_NEAR(*missed.heading_rad.back(), M_PI / 2, 1e-9);
  const HeadingGuide followed = MakeHeadingGuide(pelvis, truth, kDt, dynamics, {});
  EXPECT_FALSE(followed.triggered);
  EXPECT_LT(followed.max_disagreement_rad, 20.0 * M_PI / 180);
}

TEST(HeadingGuideTest, StandingFramesAreNotGuided) {
  std::vector<Eigen::Vector3d> pelvis(40, Eigen::Vector3d(100, 950, 200));
  for (int t = 20; t < 40; ++t) pelvis[t].z() += 1400.0 * kDt * (t - 20);  // starts walking
  const std::vector<double> heading(pelvis.size(), 0.0);
  const HeadingGuide guide =
      MakeHeadingGuide(pelvis, heading, kDt, testing::ToyWalkerDynamics(kDt), {});
  EXPECT_FALSE(guide.heading_rad[5].has_value());  // +-8 frames all standing
  EXPECT_TRUE(guide.heading_rad[35].has_value());  // walking
}

// The turn re-detection's heading: the guide's when there is one (it wins
// over the online travel, which lags a corner), else the recent travel's;
// none within turn_rad of the last heading, for a short travel, or when
// turned off; always unwrapped next to the last heading.
TEST(HeadingGuideTest, TurnHeadingPrefersTheGuideAndNeedsATurn) {
  const GlobalDynamics dynamics = testing::ToyWalkerDynamics(kDt);  // faces its travel
  TurnHeadingInput input;
  input.last_heading_rad = 0.2;
  input.turn_rad = 0.44;
  const Eigen::Vector3d along_x(400, 0, 0);  // heading pi/2: 1.37 rad from the last
  input.recent_travel_mm = along_x;
  ASSERT_TRUE(TurnHeading(input, dynamics).has_value());
  EXPECT_NEAR(*TurnHeading(input, dynamics), M_PI / 2, 1e-9);

  input.guide_heading_rad = 0.5;  // the guide says the walker has not turned (yet)
  EXPECT_FALSE(TurnHeading(input, dynamics).has_value());
  input.guide_heading_rad = -1.0;
  ASSERT_TRUE(TurnHeading(input, dynamics).has_value());
  EXPECT_NEAR(*TurnHeading(input, dynamics), -1.0, 1e-12);
  input.last_heading_rad = 0.2 + 2 * M_PI;  // the last heading unwrapped a turn further
  EXPECT_NEAR(*TurnHeading(input, dynamics), -1.0 + 2 * M_PI, 1e-12);

  input.last_heading_rad = 0.2;
  input.guide_heading_rad.reset();
  input.recent_travel_mm = Eigen::Vector3d(150, 0, 0);  // under min_travel_mm
  EXPECT_FALSE(TurnHeading(input, dynamics).has_value());
  input.recent_travel_mm.reset();  // no travel known yet
  EXPECT_FALSE(TurnHeading(input, dynamics).has_value());
  input.recent_travel_mm = along_x;
  input.turn_rad = 0;  // off
  EXPECT_FALSE(TurnHeading(input, dynamics).has_value());
}

// A first guided pass re-tracks the frames where its guide and the first
// pass's heading part by more than the threshold (wrapped: 2 pi apart is
// no change), with the margin around them; a second pass compares guides
// where both have one, and a guide given up counts as a change of heading.
TEST(HeadingGuideTest, RetrackFramesAreThoseTheGuideChangesAndTheirMargins) {
  const double deg = M_PI / 180.0;
  const std::vector<double> tracked(20, 1.0);
  std::vector<std::optional<double>> guide(20);
  guide[3] = 1.0 + 5 * deg;              // within 10 degrees: kept
  guide[8] = 1.0 + 30 * deg;             // changed
  guide[12] = 1.0 + 2 * M_PI + 3 * deg;  // the same heading, wrapped
  guide[17] = 1.0 - 11 * deg;            // changed
  const std::vector<bool> first = RetrackFrames({}, guide, tracked, 10.0, 2);
  std::vector<bool> expected(20, false);
  for (int t : {6, 7, 8, 9, 10, 15, 16, 17, 18, 19}) expected[t] = true;
  EXPECT_EQ(first, expected);
  EXPECT_EQ(RetrackFrames({}, guide, tracked, 10.0, 0), [] {
    std::vector<bool> v(20, false);
    v[8] = v[17] = true;
    return v;
  }());
  // The next pass: frame 8's guide moves by 5 degrees (kept), frame 17's
  // is given up (its old guide was 11 degrees off the heading: changed),
  // frame 3's by 20 degrees (changed); a guide shorter than the video.
  std::vector<std::optional<double>> next = guide;
  next[8] = *guide[8] + 5 * deg;
  next[17].reset();
  next[3] = *guide[3] + 20 * deg;
  next.resize(18);
  std::vector<bool> second(20, false);
  for (int t : {2, 3, 4, 16, 17, 18}) second[t] = true;
  EXPECT_EQ(RetrackFrames(guide, next, tracked, 10.0, 1), second);
  // Threshold 0: every frame.
  EXPECT_EQ(RetrackFrames(guide, guide, tracked, 0.0, 3), std::vector<bool>(20, true));
}

TEST(HeadingGuideTest, BadOptionsAndInputsAreErrors) {
  const std::vector<Eigen::Vector3d> pelvis(5, Eigen::Vector3d::Zero());
  const GlobalDynamics dynamics = testing::ToyWalkerDynamics(kDt);
  HeadingGuideOptions options;
  options.sd_rad = 0;
  EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(5, 0.0), kDt, dynamics, options),
               Error);
  options = {};
  options.guided_passes = 0;
  EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(5, 0.0), kDt, dynamics, options),
               Error);
  for (const double retrack_deg : {-1.0, 181.0, std::nan("")}) {
    options = {};
    options.retrack_deg = retrack_deg;
    EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(5, 0.0), kDt, dynamics, options),
                 Error);
  }
  options = {};
  options.retrack_margin = -1;
  EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(5, 0.0), kDt, dynamics, options),
               Error);
  options = {};
  options.half_window = 0;
  EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(5, 0.0), kDt, dynamics, options),
               Error);
  EXPECT_THROW(MakeHeadingGuide(pelvis, std::vector<double>(4, 0.0), kDt, dynamics, {}), Error);
}

}  // namespace
}  // namespace llctrack
