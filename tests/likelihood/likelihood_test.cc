// Both likelihood paths on synthetic frames of the test subject: the truth
// wins, the paths agree, batches equal single scores, threads do not matter,
// and degenerate frames give finite costs.
#include "llctrack/likelihood/likelihood.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <utility>

#include "likelihood_test_scene.h"
#include "llctrack/likelihood/analytic_likelihood.h"
#include "llctrack/likelihood/chamfer.h"
#include "llctrack/likelihood/perturbation_study.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::LikelihoodScene;

ObservationOptions LowResolution() {
  ObservationOptions options;
  options.width = 160;
  options.height = 120;
  options.truncation_px = 10;
  return options;
}

std::vector<StudyFrame> StudyFrames(const std::vector<int>& frame_indices) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::vector<StudyFrame> frames;
  for (int f : frame_indices) {
    StudyFrame frame;
    frame.index = f;
    frame.truth_channels = scene.Channels(f);
    frame.observation = testing::SyntheticObservation(scene.Geometry(frame.truth_channels),
                                                      scene.CameraFor(f), LowResolution());
    frames.push_back(std::move(frame));
  }
  return frames;
}

// Random perturbations of a few frames: joint angles, pelvis, and both.
std::vector<BodyGeometry> PerturbedBatch(const Eigen::VectorXd& truth, int count,
                                         std::uint64_t seed) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::mt19937_64 rng(seed);
  std::vector<BodyGeometry> batch;
  const PerturbationLevel levels[] = {{8, 0}, {0, 60}, {10, 40}};
  for (const PerturbationLevel& level : levels) {
    for (const Eigen::VectorXd& channels :
         PerturbChannels(truth, *scene.model, level, count / 3, &rng)) {
      batch.push_back(scene.Geometry(channels));
    }
  }
  return batch;
}

TEST(Likelihood, TruePoseBeatsRandomPerturbationsAndThePathsAgree) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const std::vector<StudyFrame> frames = StudyFrames({40, 160});
  PerturbationStudyOptions options;
  options.levels = {{5, 0}, {10, 0}, {20, 0}, {0, 25}, {0, 50}, {0, 100}, {10, 50}};
  options.samples_per_level = 10;
  options.seed = 17;
  RasterLikelihood raster({});
  AnalyticLikelihood analytic({});
  const PerturbationStudyReport report =
      RunPerturbationStudy(frames, *scene.model, options, &raster, &analytic);
  RecordProperty("spearman", std::to_string(report.spearman));
  RecordProperty("rank_raster", std::to_string(report.true_pose_rank_raster));
  RecordProperty("rank_analytic", std::to_string(report.true_pose_rank_analytic));
  if (getenv("DBG")) printf("%s\n", report.ToJson().dump(1).c_str());
  EXPECT_EQ(report.num_hypotheses, 2 * (1 + 7 * 10));
  EXPECT_GE(report.true_pose_rank_raster, 0.95);
  EXPECT_GE(report.true_pose_rank_analytic, 0.95);
  EXPECT_GE(report.spearman, 0.9);
  EXPECT_GE(report.pearson, 0.9);
  // Costs grow with the perturbation: the largest joint-angle level costs
  // more than the smallest, for both paths.
  EXPECT_GT(report.levels[2].mean_cost_raster, report.levels[0].mean_cost_raster);
  EXPECT_GT(report.levels[2].mean_cost_analytic, report.levels[0].mean_cost_analytic);
  EXPECT_GT(report.levels[5].mean_cost_raster, report.levels[3].mean_cost_raster);
}

TEST(Likelihood, BatchEqualsSingleForBothPaths) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const StudyFrame frame = StudyFrames({100}).front();
  const std::vector<BodyGeometry> batch = PerturbedBatch(frame.truth_channels, 30, 5);
  LikelihoodOptions options;
  options.silhouette_weight = 5.0;
  options.max_tiles_per_pass = 7;  // several passes, a partial last one
  for (const std::string& name : LikelihoodNames()) {
    auto likelihood = MakeLikelihood(name, options);
    std::vector<CostTerms> costs;
    likelihood->Score(frame.observation, batch, &costs);
    ASSERT_EQ(costs.size(), batch.size());
    auto single = MakeLikelihood(name, options);
    for (size_t i = 0; i < batch.size(); ++i) {
      const CostTerms one = single->ScoreOne(frame.observation, batch[i]);
      EXPECT_EQ(one.total, costs[i].total) << name << " " << i;
      EXPECT_EQ(one.model_to_obs, costs[i].model_to_obs) << name << " " << i;
      EXPECT_EQ(one.obs_to_model, costs[i].obs_to_model) << name << " " << i;
      EXPECT_EQ(one.silhouette, costs[i].silhouette) << name << " " << i;
      EXPECT_GT(costs[i].silhouette, 0.0);
    }
    // Reversed order gives the same costs, reversed.
    std::vector<BodyGeometry> reversed(batch.rbegin(), batch.rend());
    std::vector<CostTerms> reversed_costs;
    likelihood->Score(frame.observation, reversed, &reversed_costs);
    for (size_t i = 0; i < batch.size(); ++i) {
      EXPECT_EQ(reversed_costs[batch.size() - 1 - i].total, costs[i].total) << name;
    }
  }
  (void)scene;
}

TEST(Likelihood, ResultsDoNotDependOnTheThreadCount) {
  const StudyFrame frame = StudyFrames({70}).front();
  const std::vector<BodyGeometry> batch = PerturbedBatch(frame.truth_channels, 60, 9);
  for (const std::string& name : LikelihoodNames()) {
    std::vector<std::vector<CostTerms>> results;
    for (int threads : {1, 2}) {
      LikelihoodOptions options;
      options.num_threads = threads;
      options.silhouette_weight = 2.0;
      std::vector<CostTerms> costs;
      MakeLikelihood(name, options)->Score(frame.observation, batch, &costs);
      results.push_back(costs);
    }
    for (size_t i = 0; i < batch.size(); ++i) {
      EXPECT_EQ(results[0][i].total, results[1][i].total) << name << " " << i;
      EXPECT_EQ(results[0][i].silhouette, results[1][i].silhouette) << name << " " << i;
    }
  }
}

// The raster path's drawing threads share a batch out; the costs are those of
// one drawing thread, bit for bit, whatever the count, the batch size (one
// too small to split, one with hypotheses off the image in every share, one
// split over several passes per share) and call after call, both when the
// drawing threads score their own tiles (no pool thread beside them) and when
// the pool scores them.
TEST(Likelihood, RasterCostsDoNotDependOnTheDrawingThreads) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const StudyFrame frame = StudyFrames({40}).front();
  std::vector<BodyGeometry> batch = PerturbedBatch(frame.truth_channels, 150, 17);
  BodyGeometry off_image = scene.Geometry(frame.truth_channels);
  for (TaperedCylinder& part : off_image.parts) {
    part.start_mm.x() += 1e7;
    part.end_mm.x() += 1e7;
  }
  for (size_t i = 0; i < batch.size(); i += 37) batch[i] = off_image;
  const std::vector<BodyGeometry> small(batch.begin(), batch.begin() + 20);
  LikelihoodOptions options;
  options.silhouette_weight = 2.0;
  options.max_tiles_per_pass = 24;  // several passes per share
  options.render_threads = 1;
  RasterLikelihood reference(options);
  std::vector<CostTerms> expected, expected_small;
  reference.Score(frame.observation, batch, &expected);
  reference.Score(frame.observation, small, &expected_small);
  for (const auto& [threads, pool_threads] :
       std::initializer_list<std::pair<int, int>>{{2, 2}, {3, 3}, {2, 4}, {3, 0}}) {
    options.render_threads = threads;
    options.num_threads = pool_threads;
    RasterLikelihood likelihood(options);
    for (int call = 0; call < 2; ++call) {
      std::vector<CostTerms> costs, costs_small;
      likelihood.Score(frame.observation, batch, &costs);
      likelihood.Score(frame.observation, small, &costs_small);
      ASSERT_EQ(costs.size(), expected.size());
      for (size_t i = 0; i < costs.size(); ++i) {
        EXPECT_EQ(costs[i].total, expected[i].total)
            << threads << " threads, pool " << pool_threads << ", hypothesis " << i;
        EXPECT_EQ(costs[i].silhouette, expected[i].silhouette) << threads << " " << i;
        EXPECT_EQ(costs[i].model_edge_points, expected[i].model_edge_points) << threads << " " << i;
      }
      for (size_t i = 0; i < small.size(); ++i)
        EXPECT_EQ(costs_small[i].total, expected_small[i].total) << threads << " small " << i;
    }
  }
  EXPECT_EQ(expected[0].model_edge_points, 0);  // the off-image ones were scored as such
  EXPECT_GT(expected[1].model_edge_points, 0);
}

// Two likelihoods of each kind on two threads at once (the raster ones each
// with their own OSMesa context, made on its thread) give the costs of one
// likelihood on one thread, bit for bit.
TEST(Likelihood, ConcurrentInstancesOnTwoThreadsEqualOneThread) {
  const StudyFrame frame = StudyFrames({90}).front();
  const std::vector<BodyGeometry> batch = PerturbedBatch(frame.truth_channels, 48, 21);
  const std::vector<BodyGeometry> halves[2] = {
      std::vector<BodyGeometry>(batch.begin(), batch.begin() + batch.size() / 2),
      std::vector<BodyGeometry>(batch.begin() + batch.size() / 2, batch.end())};
  LikelihoodOptions options;
  options.silhouette_weight = 3.0;
  for (const std::string& name : LikelihoodNames()) {
    options.num_threads = 1;
    std::vector<CostTerms> reference;
    MakeLikelihood(name, options)->Score(frame.observation, batch, &reference);
    std::vector<CostTerms> parts[2];
    std::thread workers[2];
    for (int w = 0; w < 2; ++w) {
      workers[w] = std::thread([&, w] {
        auto likelihood = MakeLikelihood(name, options);  // its context is made on this thread
        for (int repeat = 0; repeat < 3; ++repeat) {      // interleave with the other thread
          likelihood->Score(frame.observation, halves[w], &parts[w]);
        }
      });
    }
    for (std::thread& worker : workers) worker.join();
    ASSERT_EQ(parts[0].size() + parts[1].size(), reference.size()) << name;
    for (size_t i = 0; i < reference.size(); ++i) {
      const CostTerms& got = i < parts[0].size() ? parts[0][i] : parts[1][i - parts[0].size()];
      EXPECT_EQ(got.total, reference[i].total) << name << " " << i;
      EXPECT_EQ(got.model_edge_points, reference[i].model_edge_points) << name << " " << i;
    }
  }
}

TEST(Likelihood, EmptyAndFullFramesGiveFiniteCosts) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const Camera camera = scene.CameraFor(50);
  const std::vector<BodyGeometry> batch = {scene.Geometry(scene.Channels(50))};
  LikelihoodOptions options;
  options.silhouette_weight = 4.0;
  for (int value : {0, 255}) {
    const Observation obs =
        MakeObservation(cv::Mat(480, 640, CV_8UC1, cv::Scalar(value)), camera, LowResolution());
    for (const std::string& name : LikelihoodNames()) {
      std::vector<CostTerms> costs;
      MakeLikelihood(name, options)->Score(obs, batch, &costs);
      const CostTerms& c = costs.front();
      EXPECT_TRUE(std::isfinite(c.total)) << name;
      EXPECT_GT(c.model_edge_points, 0) << name;
      // No observed edge: the observed-to-model term is the truncation; the
      // model's edges find none either.
      EXPECT_EQ(c.obs_to_model, 10.0) << name;
      EXPECT_NEAR(c.model_to_obs, 10.0, 1e-6) << name;
      if (value == 0) {
        EXPECT_EQ(c.silhouette, 1.0) << name;
      } else {
        EXPECT_GT(c.silhouette, 0.8) << name;  // the body covers a small part of the frame
      }
    }
  }
}

TEST(Likelihood, HypothesisOutsideTheImageIsFiniteAndWorst) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const StudyFrame frame = StudyFrames({20}).front();
  BodyGeometry far_away = scene.Geometry(frame.truth_channels);
  for (TaperedCylinder& part : far_away.parts) {
    part.start_mm.x() += 1e7;
    part.end_mm.x() += 1e7;
  }
  BodyGeometry behind = scene.Geometry(frame.truth_channels);
  const Eigen::Vector3d back = -8000.0 * frame.observation.camera.R.row(2).transpose();
  for (TaperedCylinder& part : behind.parts) {
    part.start_mm += back;
    part.end_mm += back;
  }
  for (const std::string& name : LikelihoodNames()) {
    std::vector<CostTerms> costs;
    MakeLikelihood(name, {})->Score(frame.observation, {far_away, behind, BodyGeometry()}, &costs);
    for (const CostTerms& c : costs) {
      EXPECT_EQ(c.model_edge_points, 0) << name;
      EXPECT_EQ(c.total, 10.0) << name;  // both terms at the truncation, weights 0.5 + 0.5
    }
  }
}

// The analytic outline samples lie on the raster silhouette's edge pixels.
TEST(Likelihood, AnalyticOutlineFollowsTheRasterEdges) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const StudyFrame frame = StudyFrames({120}).front();
  const BodyGeometry body = scene.Geometry(frame.truth_channels);
  const Observation& obs = frame.observation;
  GlContext context;
  Renderer renderer(context);
  const RenderedView view = renderer.Render(body, obs.camera, obs.width(), obs.height());
  const cv::Mat edges = SilhouetteEdges(view.silhouette);
  const std::vector<Eigen::Vector2d> samples = VisibleOutlineSamples(obs, body, {});
  ASSERT_GT(samples.size(), 100u);
  int near = 0;
  for (const Eigen::Vector2d& s : samples) {
    const int x = static_cast<int>(std::lround(s.x())), y = static_cast<int>(std::lround(s.y()));
    const cv::Rect window =
        cv::Rect(x - 1, y - 1, 3, 3) & cv::Rect(0, 0, obs.width(), obs.height());
    near += cv::countNonZero(edges(window)) > 0;
  }
  EXPECT_GT(static_cast<double>(near) / samples.size(), 0.99);
  // The region of interest holds every rendered pixel.
  const cv::Rect roi = HypothesisRegionOfInterest(body, obs.camera, 0, 50.0);
  cv::Mat outside = view.silhouette.clone();
  outside(roi).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside), 0);
  EXPECT_LT(roi.area(), obs.width() * obs.height() / 3);
}

TEST(Likelihood, FactoryAndOptions) {
  EXPECT_EQ(MakeLikelihood("raster", {})->name(), "raster");
  EXPECT_EQ(MakeLikelihood("analytic", {})->name(), "analytic");
  EXPECT_THROW(MakeLikelihood("mesh", {}), Error);
  LikelihoodOptions bad;
  bad.model_to_obs_weight = -1.0;
  EXPECT_THROW(MakeLikelihood("analytic", bad), Error);
  bad = LikelihoodOptions();
  bad.model_to_obs_weight = bad.obs_to_model_weight = 0.0;
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_FALSE(error.empty());
  bad = LikelihoodOptions();
  bad.max_tiles_per_pass = 0;
  EXPECT_THROW(MakeLikelihood("raster", bad), Error);
  for (int threads : {-1, 9}) {
    bad = LikelihoodOptions();
    bad.render_threads = threads;
    EXPECT_FALSE(bad.Check(&error)) << threads;
    EXPECT_NE(error.find("render_threads"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace llctrack
