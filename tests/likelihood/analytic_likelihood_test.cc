// The fast analytic likelihood against the reference implementation it
// replaced (analytic_reference.h): every cost term and every visible sample
// must be bit-identical, over perturbed, occluding, clipped, degenerate and
// distorted hypotheses, single and batched on several threads.
#include "llctrack/likelihood/analytic_likelihood.h"

#include <gtest/gtest.h>

#include "analytic_reference.h"
#include "likelihood_test_scene.h"
#include "llctrack/likelihood/perturbation_study.h"

namespace llctrack {
namespace {

using testing::AnalyticCheckHypotheses;
using testing::LikelihoodScene;
using testing::SceneObservation;

void ExpectSameTerms(const CostTerms& fast, const CostTerms& reference, size_t index) {
  EXPECT_EQ(fast.total, reference.total) << "hypothesis " << index;
  EXPECT_EQ(fast.model_to_obs, reference.model_to_obs) << "hypothesis " << index;
  EXPECT_EQ(fast.obs_to_model, reference.obs_to_model) << "hypothesis " << index;
  EXPECT_EQ(fast.silhouette, reference.silhouette) << "hypothesis " << index;
  EXPECT_EQ(fast.model_edge_points, reference.model_edge_points) << "hypothesis " << index;
}

void ExpectBitIdentical(const Observation& observation, const std::vector<BodyGeometry>& batch,
                        const LikelihoodOptions& options) {
  LikelihoodOptions threaded = options;
  threaded.num_threads = 2;
  AnalyticLikelihood likelihood(threaded);
  std::vector<CostTerms> costs;
  likelihood.Score(observation, batch, &costs);
  ASSERT_EQ(costs.size(), batch.size());
  int distinct_visible = 0;
  for (size_t i = 0; i < batch.size(); ++i) {
    const CostTerms reference = reference::ScoreAnalytic(observation, batch[i], options);
    ExpectSameTerms(costs[i], reference, i);
    ExpectSameTerms(ScoreAnalytic(observation, batch[i], options), reference, i);
    distinct_visible += reference.model_edge_points > 0;
  }
  EXPECT_GT(distinct_visible, static_cast<int>(batch.size()) / 2);  // the test scores something
}

TEST(AnalyticLikelihood, EqualsTheReferenceBitForBit) {
  const Observation observation = SceneObservation(120, 160);
  ExpectBitIdentical(observation, AnalyticCheckHypotheses(120, 120, 7), LikelihoodOptions());
}

TEST(AnalyticLikelihood, EqualsTheReferenceWithSilhouetteAndOtherSpacing) {
  const Observation observation = SceneObservation(40, 320);
  LikelihoodOptions options;
  options.silhouette_weight = 10.0;
  options.sample_spacing_px = 2.5;
  options.cap_circle_samples = 9;
  ExpectBitIdentical(observation, AnalyticCheckHypotheses(40, 60, 11), options);
}

// A camera with lens distortion (the observation normally has none): the
// samples are projected through the distortion, the occlusion test is not.
TEST(AnalyticLikelihood, EqualsTheReferenceWithDistortion) {
  Observation observation = SceneObservation(80, 160);
  observation.camera.distortion << -0.25, 0.08, 0.001, -0.002, 0.0;
  ExpectBitIdentical(observation, AnalyticCheckHypotheses(80, 40, 3), LikelihoodOptions());
}

TEST(AnalyticLikelihood, VisibleSamplesEqualTheReference) {
  const Observation observation = SceneObservation(120, 160);
  const LikelihoodOptions options;
  for (const BodyGeometry& body : AnalyticCheckHypotheses(120, 20, 5)) {
    reference::AnalyticWorkspace ws;
    reference::ProjectOutlines(observation, body, options, &ws);
    reference::SampleOutlines(observation.camera, options.sample_spacing_px, &ws);
    reference::MarkVisible(observation.width(), observation.height(), &ws);
    std::vector<Eigen::Vector2d> expected;
    for (size_t s = 0; s < ws.pixel.size(); ++s) {
      if (ws.visible[s]) expected.push_back(ws.pixel[s]);
    }
    EXPECT_EQ(VisibleOutlineSamples(observation, body, options), expected);
  }
}

TEST(CylinderOutline, ScratchVariantEqualsTheReference) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  const Camera camera = scene.CameraFor(10);
  CylinderOutlineScratch scratch;
  CylinderOutline outline;
  for (const BodyGeometry& body : AnalyticCheckHypotheses(10, 16, 9)) {
    for (const TaperedCylinder& part : body.parts) {
      for (int samples : {8, 24, 13}) {
        const CylinderOutline expected = reference::ProjectCylinderOutline(part, camera, samples);
        ProjectCylinderOutlineInto(part, camera, camera.CenterInWorld(), samples, &scratch,
                                   &outline);
        EXPECT_EQ(outline.in_front, expected.in_front);
        EXPECT_EQ(outline.polygon_px, expected.polygon_px);
        EXPECT_EQ(outline.vertices_world_mm, expected.vertices_world_mm);
        EXPECT_EQ(outline.min_px, expected.min_px);
        EXPECT_EQ(outline.max_px, expected.max_px);
      }
    }
  }
}

}  // namespace
}  // namespace llctrack
