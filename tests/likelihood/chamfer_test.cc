#include "llctrack/likelihood/chamfer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "llctrack/likelihood/distance_transform.h"

namespace llctrack {
namespace {

// Random blobs (a few filled ellipses) in a mask.
cv::Mat BlobMask(cv::Size size, int blobs, std::mt19937_64* rng) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  std::uniform_real_distribution<float> x(0, size.width), y(0, size.height), r(2, 12), a(0, 180);
  for (int i = 0; i < blobs; ++i) {
    cv::ellipse(
        mask,
        cv::RotatedRect(cv::Point2f(x(*rng), y(*rng)), cv::Size2f(r(*rng), 3 * r(*rng)), a(*rng)),
        cv::Scalar(255), cv::FILLED);
  }
  return mask;
}

Observation ObservationOf(const cv::Mat& silhouette, int truncation) {
  const Camera camera = LookAtCamera(Eigen::Vector3d(0, 0, -3000), Eigen::Vector3d::Zero(),
                                     silhouette.cols, silhouette.rows, 50.0);
  ObservationOptions options;
  options.width = silhouette.cols;
  options.height = silhouette.rows;
  options.truncation_px = truncation;
  return MakeObservation(silhouette, camera, options);
}

// The tile's mask in a full image (nothing outside the tile).
cv::Mat FullImage(const cv::Mat& tile, cv::Point origin, cv::Size size) {
  cv::Mat image(size, CV_8UC1, cv::Scalar(0));
  tile.copyTo(image(cv::Rect(origin, tile.size())));
  return image;
}

TEST(ExtractTileEdges, EqualsTheWholeImageRuleForTilesAnywhere) {
  std::mt19937_64 rng(21);
  const cv::Size size(64, 48);
  for (int trial = 0; trial < 40; ++trial) {
    std::uniform_int_distribution<int> x0(0, 40), y0(0, 30);
    const cv::Point origin(trial % 4 == 0 ? 0 : x0(rng), trial % 5 == 0 ? 0 : y0(rng));
    const cv::Size tile_size(std::uniform_int_distribution<int>(1, size.width - origin.x)(rng),
                             std::uniform_int_distribution<int>(1, size.height - origin.y)(rng));
    const cv::Mat tile = BlobMask(tile_size, 3, &rng);
    cv::Mat edges;
    std::vector<cv::Point> points;
    ExtractTileEdges(tile, origin, size, &edges, &points);
    const cv::Mat expected = SilhouetteEdges(FullImage(tile, origin, size));
    EXPECT_EQ(cv::countNonZero(FullImage(edges, origin, size) != expected), 0) << trial;
    std::vector<cv::Point> expected_points;
    if (cv::countNonZero(expected)) cv::findNonZero(expected, expected_points);
    EXPECT_EQ(points, expected_points) << trial;
  }
}

// The chamfer terms against a direct computation from whole-image brute-force
// distance transforms.
TEST(ScoreMaskTile, EqualsBruteForceChamferAndOverlap) {
  std::mt19937_64 rng(4);
  const cv::Size size(80, 60);
  const int truncation = 6;
  LikelihoodOptions options;
  options.silhouette_weight = 3.0;
  TileChamferWorkspace workspace;
  for (int trial = 0; trial < 12; ++trial) {
    const Observation obs = ObservationOf(BlobMask(size, 2, &rng), truncation);
    const cv::Point origin(trial % 3 == 0 ? 0 : 10 + trial, 5 + trial % 4);
    const cv::Mat tile = BlobMask(cv::Size(size.width - origin.x - trial % 3, 40), 2, &rng);
    const cv::Mat model = FullImage(tile, origin, size);
    const cv::Mat model_edges = SilhouetteEdges(model);

    cv::Mat model_distance;
    BruteForceDistanceTransform(model_edges, truncation, &model_distance);
    std::vector<cv::Point> model_points;
    if (cv::countNonZero(model_edges)) cv::findNonZero(model_edges, model_points);
    double m2o = 0.0, o2m = 0.0;
    for (const cv::Point& p : model_points) m2o += obs.edge_distance.at<float>(p);
    for (const cv::Point& q : obs.edge_points) o2m += model_distance.at<float>(q);
    m2o = model_points.empty() ? truncation : m2o / model_points.size();
    o2m = obs.edge_points.empty() ? truncation : o2m / obs.edge_points.size();
    const double intersection = cv::countNonZero(model & obs.silhouette);
    const double union_area = cv::countNonZero(model | obs.silhouette);
    const double silhouette = union_area > 0 ? 1.0 - intersection / union_area : 0.0;

    const CostTerms terms = ScoreMaskTile(obs, tile, origin, options, &workspace);
    EXPECT_NEAR(terms.model_to_obs, m2o, 1e-5) << trial;
    EXPECT_NEAR(terms.obs_to_model, o2m, 1e-5) << trial;
    EXPECT_NEAR(terms.silhouette, silhouette, 1e-12) << trial;
    EXPECT_EQ(terms.model_edge_points, static_cast<int>(model_points.size()));
    EXPECT_NEAR(terms.total, 0.5 * m2o + 0.5 * o2m + 3.0 * silhouette, 1e-5);
  }
}

TEST(ScoreMaskTile, IdenticalSilhouettesCostNothing) {
  std::mt19937_64 rng(8);
  const cv::Mat silhouette = BlobMask(cv::Size(80, 60), 3, &rng);
  const Observation obs = ObservationOf(silhouette, 8);
  LikelihoodOptions options;
  options.silhouette_weight = 1.0;
  TileChamferWorkspace workspace;
  const CostTerms terms = ScoreMaskTile(obs, silhouette, cv::Point(0, 0), options, &workspace);
  EXPECT_EQ(terms.model_to_obs, 0.0);
  EXPECT_EQ(terms.obs_to_model, 0.0);
  EXPECT_EQ(terms.silhouette, 0.0);
}

TEST(ScoreMaskTile, EmptyModelOrEmptyObservationGivesTheTruncation) {
  const cv::Mat empty(60, 80, CV_8UC1, cv::Scalar(0));
  cv::Mat blob = empty.clone();
  blob(cv::Rect(20, 10, 10, 30)).setTo(255);
  LikelihoodOptions options;
  options.silhouette_weight = 1.0;
  TileChamferWorkspace workspace;
  const CostTerms no_model =
      ScoreMaskTile(ObservationOf(blob, 5), empty, {0, 0}, options, &workspace);
  EXPECT_EQ(no_model.model_to_obs, 5.0);
  EXPECT_EQ(no_model.obs_to_model, 5.0);
  EXPECT_EQ(no_model.silhouette, 1.0);
  const CostTerms no_person =
      ScoreMaskTile(ObservationOf(empty, 5), blob, {0, 0}, options, &workspace);
  EXPECT_EQ(no_person.model_to_obs, 5.0);
  EXPECT_EQ(no_person.obs_to_model, 5.0);
  EXPECT_EQ(no_person.silhouette, 1.0);
  const CostTerms nothing =
      ScoreMaskTile(ObservationOf(empty, 5), empty, {0, 0}, options, &workspace);
  EXPECT_EQ(nothing.silhouette, 0.0);
  EXPECT_TRUE(std::isfinite(nothing.total));
}

}  // namespace
}  // namespace llctrack
