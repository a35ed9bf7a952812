// End-to-end: the same inputs and seed give byte-identical markers.csv
// whatever the thread count, for `llctrack track` with both likelihood
// engines (the raster one renders with one OSMesa context per worker thread),
// and a different seed gives a different track (so the comparison can fail).
#include <gtest/gtest.h>

#include <string>

#include "cli_fixture.h"

namespace llctrack::testing {
namespace {

class DeterminismCli : public CliTest {
 protected:
  // markers.csv of `llctrack track` on a 5-frame clip.
  std::string TrackMarkers(const TrackInputs& inputs, const std::string& name) {
    const fs::path out = scratch_ / name;
    const CliResult run = RunCli(inputs.Args(out), scratch_);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return ReadText(out / "markers.csv");
  }

  void ExpectSameMarkersOnOneAndTwoThreads(const std::string& flags) {
    TrackInputs inputs = TrackInputs::ForClip(LearnTinyModel(), SynthTinyClip(5));
    inputs.frames = 5;
    inputs.extra = flags + " --seed 11";
    inputs.threads = 1;
    const std::string one = TrackMarkers(inputs, "one_thread");
    inputs.threads = 2;
    const std::string two = TrackMarkers(inputs, "two_threads");
    ASSERT_GT(one.size(), 500u);  // 5 frames x 15 markers
    EXPECT_EQ(one, two);
    inputs.extra = flags + " --seed 12";
    EXPECT_NE(TrackMarkers(inputs, "other_seed"), one) << "the seed does not reach the tracker";
  }
};

TEST_F(DeterminismCli, TrackMarkersAreIdenticalOnOneAndTwoThreads) {
  ExpectSameMarkersOnOneAndTwoThreads("--likelihood analytic");
}

TEST_F(DeterminismCli, RasterLikelihoodTrackIsIdenticalOnOneAndTwoThreads) {
  ExpectSameMarkersOnOneAndTwoThreads("--likelihood raster");
}

}  // namespace
}  // namespace llctrack::testing
