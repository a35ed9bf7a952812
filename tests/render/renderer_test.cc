#include "llctrack/render/renderer.h"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "llctrack/util/error.h"
#include "render/render_test_util.h"

namespace llctrack {
namespace {

using testing::IntersectionOverUnion;
using testing::PosedBody;
using testing::RayCastLabels;

class RendererTest : public ::testing::Test {
 protected:
  GlContext context_;
};

// Cameras around a person standing at the origin (pelvis 950 mm up).
std::vector<Camera> TestCameras(int width, int height) {
  const Eigen::Vector3d target(0.0, 900.0, 0.0);
  std::vector<Camera> cameras = {
      LookAtCamera(Eigen::Vector3d(0.0, 1200.0, 4500.0), target, width, height, 50.0),
      LookAtCamera(Eigen::Vector3d(3500.0, 1700.0, 2500.0), target, width, height, 45.0),
      LookAtCamera(Eigen::Vector3d(-2800.0, 600.0, -3000.0), target, width, height, 55.0),
  };
  // Non-square pixels and an off-centre principal point.
  Camera skewed_centre = cameras[1];
  skewed_centre.K(1, 1) *= 1.1;
  skewed_centre.K(0, 2) += 0.07 * width;
  skewed_centre.K(1, 2) -= 0.05 * height;
  cameras.push_back(skewed_centre);
  return cameras;
}

double LabelAgreementOnCommonForeground(const cv::Mat& a, const cv::Mat& b) {
  const cv::Mat both = (a > 0) & (b > 0);
  const cv::Mat same = both & (a == b);
  return static_cast<double>(cv::countNonZero(same)) / std::max(1, cv::countNonZero(both));
}

TEST_F(RendererTest, SilhouetteAndLabelsMatchAnalyticRayCasting) {
  Renderer renderer(context_);
  std::mt19937_64 rng(1);
  const auto cameras = TestCameras(320, 240);
  for (size_t c = 0; c < cameras.size(); ++c) {
    const BodyGeometry body = PosedBody(rng, Eigen::Vector3d(0, 950, 0), 0.7 * c);
    const RenderedView view = renderer.Render(body, cameras[c], 320, 240);
    const cv::Mat reference = RayCastLabels(body, cameras[c]);
    ASSERT_GT(cv::countNonZero(reference), 2000) << "camera " << c << " sees too little";
    EXPECT_GE(IntersectionOverUnion(view.silhouette, reference), 0.97) << "camera " << c;
    EXPECT_GE(LabelAgreementOnCommonForeground(view.labels, reference), 0.97) << "camera " << c;
    // The silhouette is exactly the labels' foreground, in 0/255.
    EXPECT_EQ(cv::countNonZero(view.silhouette != SilhouetteFromLabels(view.labels)), 0);
    EXPECT_EQ(cv::countNonZero((view.silhouette != 0) & (view.silhouette != 255)), 0);
  }
}

TEST_F(RendererTest, LowResolutionStillMatchesRayCasting) {
  Renderer renderer(context_);
  std::mt19937_64 rng(2);
  const Camera camera = TestCameras(640, 480)[0];
  const BodyGeometry body = PosedBody(rng, Eigen::Vector3d(0, 950, 0), 0.3);
  const RenderedView view = renderer.Render(body, camera, 160, 120);
  ASSERT_EQ(view.labels.size(), cv::Size(160, 120));
  EXPECT_GE(
      IntersectionOverUnion(view.silhouette, RayCastLabels(body, ScaleCamera(camera, 160, 120))),
      0.93);
}

TEST_F(RendererTest, NearerPartIsVisibleWhateverTheDrawOrder) {
  Renderer renderer(context_);
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(0, 1000, 4000), Eigen::Vector3d(0, 1000, 0), 160, 120, 50.0);
  // A horizontal arm 500 mm in front of a vertical torso: they cross at the
  // image centre, where the arm must win.
  const TaperedCylinder torso = TaperedCylinder::Between(
      BodyPart::kTorso, Eigen::Vector3d(0, 600, 0), Eigen::Vector3d(0, 1400, 0), 150, 150);
  const TaperedCylinder arm =
      TaperedCylinder::Between(BodyPart::kLeftUpperArm, Eigen::Vector3d(-400, 1000, 500),
                               Eigen::Vector3d(400, 1000, 500), 40, 40);
  for (bool arm_first : {false, true}) {
    BodyGeometry body;
    body.parts = arm_first ? std::vector<TaperedCylinder>{arm, torso}
                           : std::vector<TaperedCylinder>{torso, arm};
    const RenderedView view = renderer.Render(body, camera, 160, 120);
    const uchar arm_label = static_cast<uchar>(static_cast<int>(BodyPart::kLeftUpperArm) + 1);
    const uchar torso_label = static_cast<uchar>(static_cast<int>(BodyPart::kTorso) + 1);
    EXPECT_EQ(view.labels.at<uchar>(60, 80), arm_label) << "arm_first " << arm_first;
    // Above the arm (2 px thick here), still on the torso (+-17 px).
    EXPECT_EQ(view.labels.at<uchar>(50, 80), torso_label);
    EXPECT_EQ(view.labels.at<uchar>(5, 5), 0);
    EXPECT_EQ(cv::countNonZero(view.labels != RayCastLabels(body, camera)) < 0.01 * 160 * 120,
              true);
  }
}

// Culling only skips faces hidden behind front faces of the same closed
// cylinder: at most a pixel centre lying exactly on a silhouette edge changes.
TEST_F(RendererTest, BackFaceCullingChangesNothingSeenFromOutside) {
  RenderOptions no_culling;
  no_culling.cull_back_faces = false;
  Renderer culled(context_), unculled(context_, no_culling);
  std::mt19937_64 rng(8);
  for (const Camera& camera : TestCameras(320, 240)) {
    const BodyGeometry body = PosedBody(rng, Eigen::Vector3d(0, 950, 0), 0.5);
    const cv::Mat a = culled.Render(body, camera, 320, 240).labels;
    const cv::Mat b = unculled.Render(body, camera, 320, 240).labels;
    ASSERT_GT(cv::countNonZero(a), 2000);
    EXPECT_LE(cv::countNonZero(a != b), 5);
  }
}

TEST_F(RendererTest, EmptyBodyRendersBackground) {
  Renderer renderer(context_);
  const RenderedView view = renderer.Render(BodyGeometry{}, TestCameras(64, 48)[0], 64, 48);
  EXPECT_EQ(cv::countNonZero(view.labels), 0);
  EXPECT_EQ(cv::countNonZero(view.silhouette), 0);
}

cv::Point2d Centroid(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask > 0, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

// Rendering at another resolution is rendering through the scaled camera:
// at each size the render matches the ray cast of ScaleCamera (whose own
// geometry camera_test checks), centroids to a small fraction of a pixel (a
// half-pixel convention slip would show as 0.5 px), and across sizes the
// centroids map onto each other by c' = (c + 0.5) s - 0.5.
TEST_F(RendererTest, ResolutionScalingKeepsTheImageGeometry) {
  RenderOptions fine;
  fine.slices = 128;  // facets would shift centroids by ~0.05 px
  Renderer renderer(context_, fine);
  std::mt19937_64 rng(3);
  const Camera camera = TestCameras(640, 480)[3];
  const BodyGeometry body = PosedBody(rng, Eigen::Vector3d(0, 950, 0), 1.0);
  std::vector<cv::Point2d> centroids;
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(320, 240), cv::Size(160, 120)}) {
    const RenderedView view = renderer.Render(body, camera, size.width, size.height);
    ASSERT_EQ(view.labels.size(), size);
    const cv::Mat reference = RayCastLabels(body, ScaleCamera(camera, size.width, size.height));
    EXPECT_GE(IntersectionOverUnion(view.silhouette, reference), 0.93) << size;
    const cv::Point2d rendered = Centroid(view.silhouette), cast = Centroid(reference);
    EXPECT_NEAR(rendered.x, cast.x, 0.05) << size;
    EXPECT_NEAR(rendered.y, cast.y, 0.05) << size;
    centroids.push_back(rendered);
  }
  for (size_t i = 1; i < centroids.size(); ++i) {
    const double s = 1.0 / (1 << i);
    EXPECT_NEAR(centroids[i].x, (centroids[0].x + 0.5) * s - 0.5, 0.25);
    EXPECT_NEAR(centroids[i].y, (centroids[0].y + 0.5) * s - 0.5, 0.25);
  }
}

std::vector<TileRequest> RandomRequests(std::mt19937_64& rng, int count, bool varied_sizes) {
  const auto cameras = TestCameras(160, 120);
  std::uniform_int_distribution<int> pick_camera(0, static_cast<int>(cameras.size()) - 1);
  std::uniform_int_distribution<int> offset(-30, 60), size_w(20, 160), size_h(20, 120);
  std::uniform_real_distribution<double> heading(-3.1, 3.1), shift(-300.0, 300.0);
  std::vector<TileRequest> requests(static_cast<size_t>(count));
  for (TileRequest& request : requests) {
    request.camera = cameras[static_cast<size_t>(pick_camera(rng))];
    request.body = PosedBody(rng, Eigen::Vector3d(shift(rng), 950.0, shift(rng)), heading(rng));
    request.roi = varied_sizes ? cv::Rect(offset(rng), offset(rng), size_w(rng), size_h(rng))
                               : cv::Rect(0, 0, 160, 120);
  }
  return requests;
}

int DifferentPixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) return std::numeric_limits<int>::max();
  return cv::countNonZero(a != b);
}

TEST_F(RendererTest, EveryTileEqualsItsRequestRenderedAlone) {
  Renderer renderer(context_);
  std::mt19937_64 rng(4);
  const std::vector<TileRequest> requests = RandomRequests(rng, 40, /*varied_sizes=*/true);
  const TileAtlas atlas = renderer.RenderTiles(requests);
  ASSERT_EQ(atlas.tiles.size(), requests.size());
  EXPECT_EQ(atlas.passes, 1);
  cv::Mat covered = cv::Mat::zeros(atlas.labels.size(), CV_8UC1);
  int nonempty = 0;
  for (size_t i = 0; i < requests.size(); ++i) {
    const TileAtlas alone = renderer.RenderTiles({requests[i]});
    ASSERT_EQ(atlas.tiles[i].size(), requests[i].roi.size());
    EXPECT_EQ(DifferentPixels(atlas.Tile(static_cast<int>(i)), alone.Tile(0)), 0) << "tile " << i;
    covered(atlas.tiles[i]).setTo(255);
    nonempty += cv::countNonZero(alone.Tile(0)) > 0;
  }
  EXPECT_GT(nonempty, 20);  // the test would be empty if the bodies missed the tiles
  // Between tiles (where a smaller roi leaves its layer partly unused) the
  // atlas is background.
  EXPECT_EQ(cv::countNonZero(atlas.labels & ~covered), 0);
}

TEST_F(RendererTest, TileIsTheRoiOfTheFullImage) {
  Renderer renderer(context_);
  std::mt19937_64 rng(5);
  std::vector<TileRequest> requests = RandomRequests(rng, 12, /*varied_sizes=*/true);
  for (const TileRequest& request : requests) {
    const RenderedView full = renderer.Render(request.body, request.camera, 160, 120);
    const cv::Mat tile = renderer.RenderTiles({request}).Tile(0);
    // Compare where the roi overlaps the image; outside the image the tile
    // shows the pinhole image beyond the border.
    const cv::Rect inside = request.roi & cv::Rect(0, 0, 160, 120);
    if (inside.area() == 0) continue;
    const cv::Mat tile_inside = tile(inside - request.roi.tl());
    // A shifted principal point changes float rounding before the GL snaps
    // vertices, so a rare edge pixel may flip; anything more is a bug.
    EXPECT_LE(DifferentPixels(tile_inside, full.labels(inside)), 3 + inside.area() / 2000);
  }
  // With roi = the whole image, the tile IS Render().
  const TileRequest& request = requests[0];
  TileRequest whole = request;
  whole.roi = cv::Rect(0, 0, 160, 120);
  EXPECT_EQ(DifferentPixels(renderer.RenderTiles({whole}).Tile(0),
                            renderer.Render(request.body, request.camera, 160, 120).labels),
            0);
}

TEST_F(RendererTest, SplittingIntoPassesChangesNothing) {
  std::mt19937_64 rng(6);
  const std::vector<TileRequest> requests = RandomRequests(rng, 23, /*varied_sizes=*/false);
  Renderer one_pass(context_);
  RenderOptions small_passes;
  small_passes.max_pass_bytes = 5 * 160 * 120 * 4;  // 4 layers per pass
  Renderer many_passes(context_, small_passes);
  const TileAtlas a = one_pass.RenderTiles(requests);
  const TileAtlas b = many_passes.RenderTiles(requests);
  EXPECT_EQ(a.passes, 1);
  EXPECT_EQ(b.passes, 6);
  EXPECT_EQ(DifferentPixels(a.labels, b.labels), 0);
  EXPECT_EQ(a.tiles, b.tiles);
  // Repeating a batch (now with the target already sized) is deterministic.
  EXPECT_EQ(DifferentPixels(one_pass.RenderTiles(requests).labels, a.labels), 0);
}

// The layered target only grows; a smaller batch after a larger one (fewer
// layers, smaller tiles) reads back just its own tiles.
TEST_F(RendererTest, SmallerBatchAfterLargerOneMatchesAFreshRenderer) {
  std::mt19937_64 rng(9);
  const std::vector<TileRequest> large = RandomRequests(rng, 17, /*varied_sizes=*/false);
  std::vector<TileRequest> small = RandomRequests(rng, 5, /*varied_sizes=*/true);
  Renderer reused(context_);
  reused.RenderTiles(large);
  const TileAtlas after_large = reused.RenderTiles(small);
  Renderer fresh(context_);
  const TileAtlas expected = fresh.RenderTiles(small);
  EXPECT_EQ(after_large.tiles, expected.tiles);
  EXPECT_EQ(DifferentPixels(after_large.labels, expected.labels), 0);
  EXPECT_GT(cv::countNonZero(expected.labels), 0);
}

TEST_F(RendererTest, BodyCrossingTheCameraPlaneIsClippedNotGarbled) {
  RenderOptions options;
  options.cull_back_faces = false;  // the near plane cuts the leg open
  Renderer renderer(context_, options);
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(0, 1000, 0), Eigen::Vector3d(0, 1000, 1000), 160, 120, 60.0);
  BodyGeometry body;
  // From 1 m behind the camera to 2 m in front, off to the side.
  body.parts.push_back(TaperedCylinder::Between(BodyPart::kLeftUpperLeg,
                                                Eigen::Vector3d(-300, 900, -1000),
                                                Eigen::Vector3d(-300, 900, 2000), 80, 80));
  body.parts.push_back(TaperedCylinder::Between(BodyPart::kTorso, Eigen::Vector3d(200, 800, 1500),
                                                Eigen::Vector3d(200, 1300, 1500), 120, 120));
  const RenderedView view = renderer.Render(body, camera, 160, 120);
  const cv::Mat reference = RayCastLabels(body, camera);
  ASSERT_GT(cv::countNonZero(reference), 500);
  EXPECT_GE(IntersectionOverUnion(view.silhouette, reference), 0.95);
}

TEST_F(RendererTest, RejectsBadInput) {
  RenderOptions bad;
  bad.far_mm = 10.0;
  std::string problem;
  EXPECT_FALSE(bad.Check(&problem));
  EXPECT_THROW(Renderer(context_, bad), Error);
  bad = RenderOptions{};
  bad.slices = 2;
  EXPECT_THROW(Renderer(context_, bad), Error);

  Renderer renderer(context_);
  std::mt19937_64 rng(7);
  TileRequest request = RandomRequests(rng, 1, false)[0];
  TileRequest empty_roi = request;
  empty_roi.roi = cv::Rect(0, 0, 0, 10);
  EXPECT_THROW(renderer.RenderTiles({empty_roi}), Error);
  TileRequest nan_body = request;
  nan_body.body.parts[3].end_mm.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(renderer.RenderTiles({nan_body}), Error);
  TileRequest negative_radius = request;
  negative_radius.body.parts[0].start_radius_mm = -1.0;
  EXPECT_THROW(renderer.RenderTiles({negative_radius}), Error);
  TileRequest bad_camera = request;
  bad_camera.camera.K(0, 0) = 0.0;
  EXPECT_THROW(renderer.RenderTiles({bad_camera}), Error);
  // The renderer still works after rejecting input.
  EXPECT_GT(cv::countNonZero(renderer.RenderTiles({request}).labels), 0);
  EXPECT_EQ(renderer.RenderTiles({}).tiles.size(), 0u);
}

}  // namespace
}  // namespace llctrack
