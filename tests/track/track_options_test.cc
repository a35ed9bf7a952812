// TrackOptions: the paper's defaults (Sec. 4), the resolution's sample
// spacing, and Check() naming what is wrong in each nested part; the method
// names round trip.
#include "llctrack/track/track_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using ::testing::HasSubstr;

TEST(TrackOptionsTest, DefaultsAreThePapersAndPassCheck) {
  const TrackOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error)) << error;
  EXPECT_TRUE(options.Check(nullptr));
  EXPECT_EQ(options.method, TrackMethod::kMht);
  EXPECT_EQ(options.methods.mht.modes, 10);
  EXPECT_EQ(options.methods.pf.particles, 2000);
  EXPECT_EQ(options.methods.pf.method, "pf");
  EXPECT_EQ(options.methods.gplvm_pf.particles, 200);
  EXPECT_EQ(options.methods.gplvm_pf.method, "gplvm-pf");
  EXPECT_EQ(options.methods.apf.layers, 10);
  EXPECT_EQ(options.methods.apf.particles, 100);
  EXPECT_EQ(options.observation.width, 320);
  EXPECT_EQ(options.observation.height, 240);
  EXPECT_EQ(options.frame.likelihood_options.sample_spacing_px, 2.0);
}

// Outline samples per hypothesis as at 1 pixel spacing at 160 x 120.
TEST(TrackOptionsTest, TheResolutionSetsTheOutlineSampleSpacing) {
  TrackOptions options;
  for (const auto& [width, spacing] :
       std::vector<std::pair<int, double>>{{640, 4.0}, {160, 1.0}, {80, 1.0}, {400, 2.5}}) {
    options.SetResolution(width, width * 3 / 4);
    EXPECT_EQ(options.observation.width, width);
    EXPECT_EQ(options.observation.height, width * 3 / 4);
    EXPECT_EQ(options.frame.likelihood_options.sample_spacing_px, spacing) << width;
  }
}

TEST(TrackOptionsTest, CheckNamesTheFieldInEachPart) {
  const std::vector<std::pair<std::function<void(TrackOptions*)>, std::string>> cases = {
      {[](TrackOptions* o) { o->max_frames = -1; }, "max_frames"},
      {[](TrackOptions* o) { o->frame.min_person_area_fraction = 1.0; },
       "min_person_area_fraction"},
      {[](TrackOptions* o) { o->frame.max_foreground_fraction = 0.0; }, "max_foreground_fraction"},
      {[](TrackOptions* o) { o->methods.mht.modes = 0; }, "modes"},
      {[](TrackOptions* o) { o->methods.redetection.lost_ratio = -1; }, "redetect_lost_ratio"},
      {[](TrackOptions* o) { o->methods.pf.particles = 0; }, "particles"},
      {[](TrackOptions* o) { o->methods.apf.survival_rate = 1.0; }, "survival_rate"},
      {[](TrackOptions* o) { o->methods.pf_noise_scale = -1; }, "noise scales"},
      {[](TrackOptions* o) { o->methods.apf_noise_scale = NAN; }, "noise scales"},
      {[](TrackOptions* o) { o->methods.gplvm_pf_noise_scale = INFINITY; }, "noise scales"},
      {[](TrackOptions* o) { o->init.auto_init.headings = 0; }, "headings"},
      {[](TrackOptions* o) { o->passes.heading_guide.guided_passes = 0; }, "guided_passes"},
      {[](TrackOptions* o) { o->observation.width = 0; }, ""},
  };
  for (const auto& [breaks, name] : cases) {
    TrackOptions options;
    breaks(&options);
    std::string error;
    EXPECT_FALSE(options.Check(&error)) << name;
    EXPECT_FALSE(error.empty()) << name;
    EXPECT_THAT(error, HasSubstr(name));
    EXPECT_FALSE(options.Check(nullptr)) << name;
  }
}

TEST(TrackOptionsTest, MethodNamesRoundTripAndAnUnknownOneIsAnError) {
  for (TrackMethod method :
       {TrackMethod::kMht, TrackMethod::kParticleFilter, TrackMethod::kAnnealedParticleFilter,
        TrackMethod::kGplvmParticleFilter}) {
    EXPECT_EQ(ParseTrackMethod(TrackMethodName(method), "test"), method);
  }
  EXPECT_STREQ(TrackMethodName(TrackMethod::kGplvmParticleFilter), "gplvm-pf");
  try {
    ParseTrackMethod("kalman", "--method");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--method"));
    EXPECT_THAT(e.what(), HasSubstr("'kalman'"));
  }
}

// The MHT's ground adaptation: off by default, its step the one measured;
// the engine's own (FrameTrackerOptions) is off too; bad steps are errors.
TEST(TrackOptionsTest, TheMhtsGroundAdaptationIsOffByDefault) {
  TrackOptions options;
  EXPECT_FALSE(options.methods.mht_ground_adapt.enabled());
  EXPECT_EQ(options.methods.mht_ground_adapt.max_step_mm, 1.0);
  EXPECT_EQ(options.methods.mht_ground_adapt.max_offset_mm, 200.0);
  EXPECT_FALSE(options.frame.ground_adapt.enabled());
  options.methods.mht_ground_adapt.probe_mm = 10.0;
  UsePaperMht(&options);
  EXPECT_FALSE(options.methods.mht_ground_adapt.enabled());
  TrackOptions bad;
  bad.methods.mht_ground_adapt.max_step_mm = 0.0;
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("max_step_mm"), std::string::npos);
}

// The paper's MHT preset: Algorithm 2's settings, online, idempotent; the
// variant needs the MHT; the names round trip.
TEST(TrackOptionsTest, ThePapersMhtPresetSetsAlgorithmTwo) {
  TrackOptions options;
  EXPECT_FALSE(options.online);
  EXPECT_EQ(options.mht_variant, MhtVariant::kOurs);
  UsePaperMht(&options);
  const TrackOptions once = options;
  UsePaperMht(&options);
  for (const TrackOptions* o : {&once, static_cast<const TrackOptions*>(&options)}) {
    EXPECT_EQ(o->mht_variant, MhtVariant::kPaper);
    EXPECT_TRUE(o->online);
    EXPECT_TRUE(o->methods.mht.centre_initial_modes);
    EXPECT_EQ(o->methods.mht.flow_blend, 0.0);
    EXPECT_EQ(o->methods.mht.velocity_damping, 1.0);
    EXPECT_EQ(o->methods.mht.motion_gain, 0.0);
    EXPECT_FALSE(o->methods.mht.mean_pelvis);
    EXPECT_FALSE(o->frame.mean_mode_pose);
    EXPECT_TRUE(TrackOptions().frame.mean_mode_pose);
    EXPECT_EQ(o->methods.redetection.modes, 0);
    EXPECT_FALSE(o->methods.mht_ground_adapt.enabled());
    EXPECT_EQ(o->methods.mht.modes, TrackOptions().methods.mht.modes);  // unstated: kept
  }
  std::string error;
  EXPECT_TRUE(options.Check(&error)) << error;
  options.method = TrackMethod::kParticleFilter;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THAT(error, HasSubstr("needs method mht"));
  for (MhtVariant variant : {MhtVariant::kOurs, MhtVariant::kPaper}) {
    EXPECT_EQ(ParseMhtVariant(MhtVariantName(variant), "--mht-variant"), variant);
  }
  EXPECT_THROW(ParseMhtVariant("published", "--mht-variant"), Error);
}

}  // namespace
}  // namespace llctrack
