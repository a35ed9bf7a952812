// The raster path's in-pipeline chamfer (LikelihoodOptions::raster_scoring =
// kShader): the compute pass's sums give, bit for bit, the costs of the CPU
// stages (chamfer.h ScoreMaskTile) of the same rendered tiles, for tiles cut
// by the image border, the whole image, empty tiles, several truncations,
// and through RasterLikelihood with one or two drawing threads and
// alternating observations.
#include "likelihood/shader_chamfer.h"

#include <gtest/gtest.h>

#include <random>

#include "likelihood_test_scene.h"
#include "llctrack/likelihood/chamfer.h"
#include "llctrack/likelihood/perturbation_study.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/util/error.h"

namespace llctrack::internal {
namespace {

using llctrack::testing::LikelihoodScene;

Observation SceneObservation(int frame, int width, int truncation_px) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  ObservationOptions options;
  options.width = width;
  options.height = width * 3 / 4;
  options.truncation_px = truncation_px;
  return llctrack::testing::SyntheticObservation(scene.Geometry(scene.Channels(frame)),
                                                 scene.CameraFor(frame), options);
}

std::vector<BodyGeometry> Perturbed(int frame, int count, std::uint64_t seed) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::mt19937_64 rng(seed);
  std::vector<BodyGeometry> batch;
  for (const PerturbationLevel& level :
       {PerturbationLevel{8, 0}, PerturbationLevel{0, 60}, PerturbationLevel{12, 120}}) {
    for (const Eigen::VectorXd& channels :
         PerturbChannels(scene.Channels(frame), *scene.model, level, count / 3, &rng)) {
      batch.push_back(scene.Geometry(channels));
    }
  }
  return batch;
}

// Tiles of every kind: perturbed bodies in their regions of interest, the
// truth in the whole image, bodies cut by each image border, and an empty
// corner.
std::vector<TileRequest> Requests(const Observation& observation, int frame) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const Camera& camera = observation.camera;
  std::vector<TileRequest> requests;
  for (const BodyGeometry& body : Perturbed(frame, 24, 3)) {
    const cv::Rect roi = HypothesisRegionOfInterest(body, camera, 2, 50.0);
    if (!roi.empty()) requests.push_back({body, camera, roi});
  }
  const BodyGeometry truth = scene.Geometry(scene.Channels(frame));
  const cv::Rect image(0, 0, observation.width(), observation.height());
  requests.push_back({truth, camera, image});
  // Shifted sideways and up/down in the camera frame so the border cuts it.
  const Eigen::Vector3d shifts[] = {{-1900, 0, 0}, {1900, 0, 0}, {0, -1400, 0}, {0, 1400, 0}};
  for (const Eigen::Vector3d& shift : shifts) {
    BodyGeometry moved = truth;
    const Eigen::Vector3d world_shift = camera.R.transpose() * shift;
    for (TaperedCylinder& part : moved.parts) {
      part.start_mm += world_shift;
      part.end_mm += world_shift;
    }
    const cv::Rect roi = HypothesisRegionOfInterest(moved, camera, 2, 50.0);
    EXPECT_FALSE(roi.empty());
    EXPECT_TRUE(roi.x == 0 || roi.y == 0 || roi.br().x == image.width ||
                roi.br().y == image.height);
    requests.push_back({moved, camera, roi});
  }
  requests.push_back({truth, camera, cv::Rect(0, 0, 6, 5)});  // no model pixel
  return requests;
}

void ExpectSameTerms(const CostTerms& got, const CostTerms& want, const std::string& where) {
  EXPECT_EQ(got.model_edge_points, want.model_edge_points) << where;
  EXPECT_EQ(got.model_to_obs, want.model_to_obs) << where;
  EXPECT_EQ(got.obs_to_model, want.obs_to_model) << where;
  EXPECT_EQ(got.silhouette, want.silhouette) << where;
  EXPECT_EQ(got.total, want.total) << where;
}

TEST(ShaderChamfer, SumsGiveTheCostsOfTheCpuStagesBitForBit) {
  GlContext context;
  RenderOptions render_options;
  render_options.slices = LikelihoodOptions().render_slices;
  render_options.max_pass_bytes = 160 * 120 * 5 * 7;  // several GL passes at 160x120
  Renderer renderer(context, render_options);
  ShaderChamfer chamfer(context);
  std::uint64_t id = 0;
  // T = 40 makes a search window span up to three 32-row words.
  for (const auto& [width, truncation] : {std::pair{160, 10}, {160, 3}, {160, 40}, {320, 10}}) {
    const Observation observation = SceneObservation(60, width, truncation);
    const std::vector<TileRequest> requests = Requests(observation, 60);
    const TileAtlas atlas = renderer.RenderTiles(requests);
    chamfer.SetObservation(observation, ++id);
    for (double silhouette_weight : {0.0, 2.5}) {
      LikelihoodOptions options;
      options.silhouette_weight = silhouette_weight;
      std::vector<TileSums> sums;
      int passes = 0;
      renderer.DrawTiles(requests, [&](const LabelLayers& layers) {
        EXPECT_EQ(layers.first, sums.size());
        chamfer.Score(layers, requests, silhouette_weight > 0.0, &sums);
        ++passes;
      });
      ASSERT_EQ(sums.size(), requests.size());
      if (width == 160) {
        EXPECT_GT(passes, 1);
      }
      TileChamferWorkspace workspace;
      int with_edges = 0;
      for (size_t i = 0; i < requests.size(); ++i) {
        const CostTerms want = ScoreMaskTile(observation, atlas.Tile(static_cast<int>(i)),
                                             requests[i].roi.tl(), options, &workspace);
        const CostTerms got = ShaderChamfer::Costs(sums[i], observation, options);
        ExpectSameTerms(got, want,
                        std::to_string(width) + " T " + std::to_string(truncation) + " tile " +
                            std::to_string(i) + " silhouette " + std::to_string(silhouette_weight));
        with_edges += want.model_edge_points > 0;
      }
      EXPECT_EQ(sums.back().model_edge_points, 0u);  // the empty corner
      EXPECT_EQ(sums.back().model_area, 0u);
      EXPECT_GE(with_edges, static_cast<int>(requests.size()) - 1);
      if (silhouette_weight > 0.0) {
        EXPECT_GT(sums[requests.size() - 6].intersection, 100u);  // the truth, whole image
      }
    }
  }
}

TEST(ShaderChamfer, FixedPointKeepsTheTruncationInThirtyTwoBits) {
  EXPECT_EQ(ShaderChamfer::FixedShift(1), 23);
  EXPECT_EQ(ShaderChamfer::FixedShift(10), 23);
  EXPECT_EQ(ShaderChamfer::FixedShift(511), 23);
  EXPECT_EQ(ShaderChamfer::FixedShift(512), 22);
  EXPECT_EQ(ShaderChamfer::FixedShift(640), 22);
  EXPECT_EQ(ShaderChamfer::FixedShift(1024), 21);
}

// Through the likelihood: kShader equals kCpu on batches with off-image
// hypotheses, split over several passes and two drawing threads, with the
// observation changing between calls (each call re-uploads it).
TEST(ShaderChamfer, RasterLikelihoodShaderScoringEqualsCpuScoring) {
  const Observation observations[2] = {SceneObservation(30, 160, 10),
                                       SceneObservation(80, 160, 10)};
  std::vector<BodyGeometry> batch = Perturbed(30, 90, 11);
  const std::vector<BodyGeometry> more = Perturbed(80, 60, 12);
  batch.insert(batch.end(), more.begin(), more.end());
  BodyGeometry off_image = batch.front();
  for (TaperedCylinder& part : off_image.parts) part.start_mm.x() = part.end_mm.x() = 1e7;
  for (size_t i = 5; i < batch.size(); i += 41) batch[i] = off_image;
  LikelihoodOptions options;
  options.silhouette_weight = 1.5;
  options.max_tiles_per_pass = 20;
  options.render_threads = 1;
  RasterLikelihood cpu(options);
  options.raster_scoring = RasterScoring::kShader;
  for (int render_threads : {1, 2}) {
    options.render_threads = render_threads;
    options.num_threads = 2;
    RasterLikelihood shader(options);
    for (int call : {0, 1, 0, 1}) {
      std::vector<CostTerms> want, got;
      cpu.Score(observations[call], batch, &want);
      shader.Score(observations[call], batch, &got);
      ASSERT_EQ(got.size(), want.size());
      for (size_t i = 0; i < got.size(); ++i) {
        ExpectSameTerms(got[i], want[i],
                        std::to_string(render_threads) + " threads, call " + std::to_string(call) +
                            ", hypothesis " + std::to_string(i));
      }
    }
    EXPECT_EQ(shader.ScoreOne(observations[0], batch[1]).total,
              cpu.ScoreOne(observations[0], batch[1]).total);
  }
}

TEST(ShaderChamfer, ScoringNamesParseAndBadOnesAreRefused) {
  EXPECT_EQ(ParseRasterScoring("cpu", "--raster-scoring"), RasterScoring::kCpu);
  EXPECT_EQ(ParseRasterScoring("shader", "--raster-scoring"), RasterScoring::kShader);
  EXPECT_EQ(RasterScoringName(RasterScoring::kShader), "shader");
  try {
    ParseRasterScoring("gpu", "--raster-scoring");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("--raster-scoring"), std::string::npos);
  }
  LikelihoodOptions options;
  std::string message;
  options.raster_scoring = static_cast<RasterScoring>(7);
  EXPECT_FALSE(options.Check(&message));
}

}  // namespace
}  // namespace llctrack::internal
