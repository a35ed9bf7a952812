// The fast analytic model (LikelihoodOptions::analytic_model = kFast,
// src/likelihood/analytic_fast.h) against a brute-force transcription of its
// contract written here with plain loops (every sample generated, every other
// part tested, one segment per pair of consecutive visible samples), over
// perturbed, occluding, clipped, near-camera and degenerate hypotheses; and
// its costs as a likelihood (lowest near the true pose, finite, bounded).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "likelihood_test_scene.h"
#include "llctrack/likelihood/analytic_likelihood.h"
#include "llctrack/likelihood/cylinder_outline.h"
#include "llctrack/likelihood/perturbation_study.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::LikelihoodScene;
using testing::SceneObservation;

LikelihoodOptions FastOptions() {
  LikelihoodOptions options;
  options.analytic_model = AnalyticModel::kFast;
  return options;
}

struct Trapezoid {
  double x[4], y[4];                      // A, B, C, D
  double nx[4], ny[4], hide[4], fill[4];  // inward normals, line offsets
};

struct Sample {
  double x, y, sx, sy;
  bool visible;
};

bool Inside(const Trapezoid& q, const double* offsets, double x, double y, double margin) {
  for (int k = 0; k < 4; ++k) {
    if (!(q.nx[k] * x + q.ny[k] * y + offsets[k] >= margin)) return false;
  }
  return true;
}

double PointSegmentDistance(double px, double py, const Sample& a, const Sample& b) {
  const double dx = b.sx - a.sx, dy = b.sy - a.sy;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((px - a.sx) * dx + (py - a.sy) * dy) / len2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  const double ex = px - a.sx - t * dx, ey = py - a.sy - t * dy;
  return std::sqrt(ex * ex + ey * ey);
}

CostTerms BruteForce(const Observation& obs, const BodyGeometry& body,
                     const LikelihoodOptions& options) {
  const Camera& cam = obs.camera;
  const int w = obs.width(), h = obs.height();
  const double T = obs.truncation_px;
  std::vector<Trapezoid> parts;
  for (const TaperedCylinder& part : body.parts) {
    const Eigen::Vector3d c0 = cam.R * part.start_mm + cam.t;
    const Eigen::Vector3d c1 = cam.R * part.end_mm + cam.t;
    if (c0.z() < kMinDepthMm || c1.z() < kMinDepthMm) continue;
    const double p0x = (cam.K(0, 0) * c0.x() + cam.K(0, 1) * c0.y()) / c0.z() + cam.K(0, 2);
    const double p0y = cam.K(1, 1) * c0.y() / c0.z() + cam.K(1, 2);
    const double p1x = (cam.K(0, 0) * c1.x() + cam.K(0, 1) * c1.y()) / c1.z() + cam.K(0, 2);
    const double p1y = cam.K(1, 1) * c1.y() / c1.z() + cam.K(1, 2);
    const double ax = p1x - p0x, ay = p1y - p0y;
    const double length = std::sqrt(ax * ax + ay * ay);
    if (length < 1e-6) continue;
    const double r0 = std::max(0.0, cam.K(0, 0) * part.start_radius_mm / c0.z());
    const double r1 = std::max(0.0, cam.K(0, 0) * part.end_radius_mm / c1.z());
    const double ux = ax / length, uy = ay / length;
    Trapezoid q;
    const double xs[4] = {p0x + r0 * uy, p1x + r1 * uy, p1x - r1 * uy, p0x - r0 * uy};
    const double ys[4] = {p0y - r0 * ux, p1y - r1 * ux, p1y + r1 * ux, p0y + r0 * ux};
    for (int k = 0; k < 4; ++k) q.x[k] = xs[k], q.y[k] = ys[k];
    for (int k : {0, 2}) {
      const double dx = xs[(k + 1) % 4] - xs[k], dy = ys[(k + 1) % 4] - ys[k];
      q.nx[k] = -dy / std::sqrt(dx * dx + dy * dy);
      q.ny[k] = dx / std::sqrt(dx * dx + dy * dy);
    }
    q.nx[1] = -ux, q.ny[1] = -uy, q.nx[3] = ux, q.ny[3] = uy;
    for (int k = 0; k < 4; ++k) {
      q.fill[k] = -(q.nx[k] * xs[k] + q.ny[k] * ys[k]);
      q.hide[k] = q.fill[k] + (k == 1 ? r1 : k == 3 ? r0 : 0.0);
    }
    parts.push_back(q);
  }
  std::vector<std::vector<Sample>> chains(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const Trapezoid& q = parts[p];
    for (int k = 0; k < 4; ++k) {
      const double dx = q.x[(k + 1) % 4] - q.x[k], dy = q.y[(k + 1) % 4] - q.y[k];
      const double length = std::sqrt(dx * dx + dy * dy);
      if (length < 1e-12) continue;
      const int steps =
          std::max(1, static_cast<int>(std::ceil(length / options.fast_side_step_px)));
      const double band = 0.5 * std::max(std::abs(q.nx[k]), std::abs(q.ny[k]));
      for (int s = 0; s < steps; ++s) {
        const double t = static_cast<double>(s) / steps;
        Sample sample{q.x[k] + t * dx, q.y[k] + t * dy, 0, 0, true};
        sample.sx = sample.x + band * q.nx[k];
        sample.sy = sample.y + band * q.ny[k];
        sample.visible = sample.x >= 0 && sample.x <= w - 1 && sample.y >= 0 && sample.y <= h - 1;
        for (size_t o = 0; o < parts.size(); ++o) {
          if (o != p && Inside(parts[o], parts[o].hide, sample.x, sample.y, 0.5))
            sample.visible = false;
        }
        chains[p].push_back(sample);
      }
    }
  }
  CostTerms terms;
  double sum = 0.0;
  std::vector<std::pair<Sample, Sample>> segments;
  for (const std::vector<Sample>& chain : chains) {
    const size_t n = chain.size();
    for (size_t i = 0; i < n; ++i) {
      if (!chain[i].visible) continue;
      const int px = std::clamp(static_cast<int>(std::floor(chain[i].sx + 0.5)), 0, w - 1);
      const int py = std::clamp(static_cast<int>(std::floor(chain[i].sy + 0.5)), 0, h - 1);
      sum += obs.edge_distance.at<float>(py, px);
      ++terms.model_edge_points;
      const Sample& next = chain[(i + 1) % n];
      const Sample& previous = chain[(i + n - 1) % n];
      if (n > 1 && next.visible) {
        segments.push_back({chain[i], next});
      } else if (n == 1 || !previous.visible) {
        segments.push_back({chain[i], chain[i]});
      }
    }
  }
  terms.model_to_obs = terms.model_edge_points > 0 ? sum / terms.model_edge_points : T;
  sum = 0.0;
  int edges = 0;
  for (size_t e = 0; e < obs.edge_points.size(); e += options.fast_edge_stride) {
    double nearest = T;
    for (const auto& [a, b] : segments) {
      nearest =
          std::min(nearest, PointSegmentDistance(obs.edge_points[e].x, obs.edge_points[e].y, a, b));
    }
    sum += nearest;
    ++edges;
  }
  terms.obs_to_model = edges > 0 && !segments.empty() ? sum / edges : T;
  if (options.silhouette_weight > 0.0) {
    const int g = options.fast_silhouette_grid_px;
    double model = 0, both = 0;
    for (int y = 0; y < h; y += g) {
      for (int x = 0; x < w; x += g) {
        bool inside = false;
        for (const Trapezoid& q : parts) inside = inside || Inside(q, q.fill, x, y, 0.0);
        model += inside;
        both += inside && obs.silhouette.at<uchar>(y, x) != 0;
      }
    }
    const double union_area = g * g * model + obs.silhouette_area_px - g * g * both;
    terms.silhouette = union_area > 0 ? 1.0 - g * g * both / union_area : 0.0;
  }
  terms.total = TotalCost(terms, options);
  return terms;
}

// AnalyticCheckHypotheses, then the true body, moved 97 % of the way to the
// camera, with the torso's end behind the camera, with the head seen end-on,
// and with strongly tapered parts.
std::vector<BodyGeometry> Hypotheses(int frame, int count, std::uint64_t seed) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::vector<BodyGeometry> batch = testing::AnalyticCheckHypotheses(frame, count, seed);
  const BodyGeometry truth = scene.Geometry(scene.Channels(frame));
  batch.push_back(truth);
  const Camera camera = scene.CameraFor(frame);
  const Eigen::Vector3d forward = camera.R.row(2).transpose();
  const Eigen::Vector3d to_camera = camera.CenterInWorld() - truth.parts.front().start_mm;
  batch.push_back(testing::Translated(truth, 0.97 * to_camera + 100.0 * forward));
  BodyGeometry behind = truth;  // the torso's end behind the camera
  behind.parts[0].end_mm = camera.CenterInWorld() - 200.0 * forward;
  batch.push_back(behind);
  BodyGeometry end_on = truth;  // the head along the viewing ray
  end_on.parts[1].end_mm = end_on.parts[1].start_mm -
                           150.0 * (camera.CenterInWorld() - end_on.parts[1].start_mm).normalized();
  batch.push_back(end_on);
  // Strongly tapered parts: two parts widening by 3 times their length (the
  // hide quad's long sides meet behind the end) and by 1.2 times.
  for (double factor : {3.0, 1.2}) {
    BodyGeometry tapered = truth;
    for (int i : {0, 3}) {
      TaperedCylinder& part = tapered.parts[i];
      part.end_radius_mm = part.start_radius_mm + factor * (part.end_mm - part.start_mm).norm();
    }
    batch.push_back(tapered);
  }
  return batch;
}

void ExpectNear(double fast, double brute, const char* what, size_t index) {
  EXPECT_NEAR(fast, brute, 1e-9 * std::max(1.0, std::abs(brute)))
      << what << ", hypothesis " << index;
}

void ExpectEqualsBruteForce(const Observation& observation, const std::vector<BodyGeometry>& batch,
                            LikelihoodOptions options) {
  options.num_threads = 2;
  AnalyticLikelihood likelihood(options);
  std::vector<CostTerms> costs;
  likelihood.Score(observation, batch, &costs);
  ASSERT_EQ(costs.size(), batch.size());
  int scored = 0;
  for (size_t i = 0; i < batch.size(); ++i) {
    const CostTerms brute = BruteForce(observation, batch[i], options);
    ExpectNear(costs[i].model_to_obs, brute.model_to_obs, "model_to_obs", i);
    ExpectNear(costs[i].obs_to_model, brute.obs_to_model, "obs_to_model", i);
    ExpectNear(costs[i].silhouette, brute.silhouette, "silhouette", i);
    ExpectNear(costs[i].total, brute.total, "total", i);
    EXPECT_EQ(costs[i].model_edge_points, brute.model_edge_points) << "hypothesis " << i;
    const CostTerms single = ScoreAnalytic(observation, batch[i], options);
    EXPECT_EQ(single.total, costs[i].total) << "hypothesis " << i;
    scored += brute.model_edge_points > 0;
  }
  EXPECT_GT(scored, static_cast<int>(batch.size()) / 2);  // the test scores something
}

TEST(AnalyticFast, EqualsTheBruteForceLoops) {
  ExpectEqualsBruteForce(SceneObservation(120, 160), Hypotheses(120, 80, 7), FastOptions());
}

TEST(AnalyticFast, EqualsTheBruteForceLoopsWithSilhouetteAndOtherSteps) {
  LikelihoodOptions options = FastOptions();
  options.silhouette_weight = 10.0;
  options.fast_side_step_px = 0.7;
  options.fast_edge_stride = 3;
  options.fast_silhouette_grid_px = 3;
  ExpectEqualsBruteForce(SceneObservation(40, 320), Hypotheses(40, 40, 11), options);
  options.fast_side_step_px = 5.0;
  options.fast_edge_stride = 1;
  options.fast_silhouette_grid_px = 1;
  ExpectEqualsBruteForce(SceneObservation(80, 160), Hypotheses(80, 40, 3), options);
}

TEST(AnalyticFast, CostsAreFiniteAndBounded) {
  const Observation observation = SceneObservation(120, 160);
  LikelihoodOptions options = FastOptions();
  options.silhouette_weight = 10.0;
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::vector<BodyGeometry> batch = Hypotheses(120, 40, 5);
  BodyGeometry degenerate = scene.Geometry(scene.Channels(120));
  for (TaperedCylinder& part : degenerate.parts) part.end_mm = part.start_mm;  // no axis
  batch.push_back(degenerate);
  const BodyGeometry truth = scene.Geometry(scene.Channels(120));
  batch.push_back(testing::Translated(
      truth, 3.0 * (scene.CameraFor(120).CenterInWorld() - truth.parts.front().start_mm)));
  batch.push_back(BodyGeometry());
  std::vector<CostTerms> costs;
  AnalyticLikelihood(options).Score(observation, batch, &costs);
  const double T = observation.truncation_px;
  for (size_t i = 0; i < costs.size(); ++i) {
    EXPECT_TRUE(std::isfinite(costs[i].total)) << i;
    EXPECT_GE(costs[i].model_to_obs, 0.0) << i;
    EXPECT_LE(costs[i].model_to_obs, T) << i;
    EXPECT_GE(costs[i].obs_to_model, 0.0) << i;
    EXPECT_LE(costs[i].obs_to_model, T) << i;
    EXPECT_GE(costs[i].silhouette, 0.0) << i;
    EXPECT_LE(costs[i].silhouette, 1.0) << i;
  }
  for (size_t i = costs.size() - 3; i < costs.size(); ++i) {  // nothing drawn: the worst
    EXPECT_EQ(costs[i].model_edge_points, 0) << i;
    EXPECT_EQ(costs[i].model_to_obs, T) << i;
    EXPECT_EQ(costs[i].obs_to_model, T) << i;
    EXPECT_EQ(costs[i].silhouette, 1.0) << i;
  }
  // An observation without edges: the observed-to-model term is T.
  Observation empty = observation;
  empty.edge_points.clear();
  EXPECT_EQ(ScoreAnalytic(empty, batch.front(), options).obs_to_model, T);
}

TEST(AnalyticFast, TruePoseBeatsRandomPerturbationsAndFollowsTheRaster) {
  const LikelihoodScene& scene = LikelihoodScene::Get();
  std::vector<StudyFrame> frames;
  for (int f : {40, 160}) {
    StudyFrame frame;
    frame.index = f;
    frame.truth_channels = scene.Channels(f);
    ObservationOptions low;
    low.width = 160;
    low.height = 120;
    frame.observation = testing::SyntheticObservation(scene.Geometry(frame.truth_channels),
                                                      scene.CameraFor(f), low);
    frames.push_back(std::move(frame));
  }
  PerturbationStudyOptions options;
  options.levels = {{5, 0}, {10, 0}, {20, 0}, {0, 25}, {0, 50}, {0, 100}, {10, 50}};
  options.samples_per_level = 10;
  options.seed = 17;
  RasterLikelihood raster({});
  AnalyticLikelihood fast(FastOptions());
  const PerturbationStudyReport report =
      RunPerturbationStudy(frames, *scene.model, options, &raster, &fast);
  RecordProperty("rank_fast", std::to_string(report.true_pose_rank_analytic));
  RecordProperty("spearman", std::to_string(report.spearman));
  EXPECT_GE(report.true_pose_rank_analytic, 0.95);
  EXPECT_GE(report.spearman, 0.8);
  EXPECT_GT(report.levels[2].mean_cost_analytic, report.levels[0].mean_cost_analytic);
  EXPECT_GT(report.levels[5].mean_cost_analytic, report.levels[3].mean_cost_analytic);
}

TEST(AnalyticFast, OptionsAndNames) {
  EXPECT_EQ(ParseAnalyticModel("fast", "--analytic-model"), AnalyticModel::kFast);
  EXPECT_EQ(ParseAnalyticModel("exact", "--analytic-model"), AnalyticModel::kExact);
  EXPECT_EQ(AnalyticModelName(AnalyticModel::kFast), "fast");
  EXPECT_THROW(ParseAnalyticModel("quick", "--analytic-model"), Error);
  EXPECT_EQ(LikelihoodOptions().analytic_model, AnalyticModel::kExact);
  for (auto edit : {+[](LikelihoodOptions* o) { o->fast_side_step_px = 0.1; },
                    +[](LikelihoodOptions* o) { o->fast_edge_stride = 0; },
                    +[](LikelihoodOptions* o) { o->fast_edge_stride = 65; },
                    +[](LikelihoodOptions* o) { o->fast_silhouette_grid_px = 9; }}) {
    LikelihoodOptions bad = FastOptions();
    edit(&bad);
    std::string error;
    EXPECT_FALSE(bad.Check(&error));
    EXPECT_THROW(AnalyticLikelihood{bad}, Error);
  }
}

}  // namespace
}  // namespace llctrack
