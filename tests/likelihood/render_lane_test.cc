// The raster likelihood's extra drawing thread: it draws on a context of its
// own, exactly what the caller's renderer draws, passes errors back, and
// stays usable after one.
#include "likelihood/render_lane.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "likelihood_test_scene.h"
#include "llctrack/render/gl_context.h"
#include "llctrack/util/error.h"

namespace llctrack::internal {
namespace {

using llctrack::testing::LikelihoodScene;

TEST(RenderLane, DrawsOnItsOwnThreadWhatTheCallerDraws) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const BodyGeometry body = scene.Geometry(scene.Channels(30));
  const Camera camera = ScaleCamera(scene.CameraFor(30), 160, 120);
  const std::vector<TileRequest> requests = {{body, camera, cv::Rect(0, 0, 160, 120)}};
  GlContext context;
  Renderer renderer(context);
  const TileAtlas expected = renderer.RenderTiles(requests);

  RenderLane lane(RenderOptions{});
  TileAtlas drawn;
  std::thread::id drawer;
  lane.Start([&](Renderer& lane_renderer, ShaderChamfer*) {
    drawer = std::this_thread::get_id();
    drawn = lane_renderer.RenderTiles(requests);
  });
  lane.Wait();
  EXPECT_NE(drawer, std::this_thread::get_id());
  const cv::Mat want = expected.Tile(0), got = drawn.Tile(0);
  ASSERT_EQ(want.size(), got.size());
  EXPECT_EQ(cv::countNonZero(want != got), 0);
  EXPECT_GT(cv::countNonZero(got), 100);
}

TEST(RenderLane, RethrowsTheJobsErrorAndRunsTheNextJob) {
  RenderLane lane(RenderOptions{});
  lane.Start([](Renderer&, ShaderChamfer*) { throw Error("lane job failed"); });
  EXPECT_THROW(lane.Wait(), Error);
  bool ran = false;
  lane.Start([&](Renderer&, ShaderChamfer*) { ran = true; });
  EXPECT_NO_THROW(lane.Wait());
  EXPECT_TRUE(ran);
  // A job in flight at destruction is waited for, not cut off.
  bool finished = false;
  {
    RenderLane another(RenderOptions{});
    another.Start([&](Renderer&, ShaderChamfer*) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      finished = true;
    });
  }
  EXPECT_TRUE(finished);
}

}  // namespace
}  // namespace llctrack::internal
