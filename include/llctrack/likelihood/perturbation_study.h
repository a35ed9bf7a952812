// How well the likelihood ranks poses near the truth, and how the raster and
// analytic paths agree: the engine of `llctrack likelihood-compare`.
//
// Ground-truth frames (mocap channel vectors, in the body model's skeleton
// layout) are perturbed at graded sizes — in the joint angles that the pose
// vector y tracks (degrees of each retained rotation channel) and in the
// pelvis position (mm added to the root's translation channels) — posed
// through the body model, and scored against each frame's observation by both
// likelihoods. Reported: the correlation of the two paths' costs over all
// hypotheses (Pearson and Spearman), each path's throughput, and per path the
// true pose's rank: the fraction of a frame's perturbations whose cost is
// higher than the truth's (ties count half), averaged over frames.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/util/plot.h"

namespace llctrack {

// One perturbation size: every retained joint-angle channel gets
// N(0, angle_sigma_deg^2) added, every pelvis coordinate N(0, pelvis_sigma_mm^2).
struct PerturbationLevel {
  double angle_sigma_deg = 0.0;
  double pelvis_sigma_mm = 0.0;
};

struct PerturbationStudyOptions {
  // Default: joint angles alone, the pelvis alone, then both, small to large.
  std::vector<PerturbationLevel> levels = {{3, 0},  {6, 0},  {12, 0},  {24, 0}, {0, 15},
                                           {0, 30}, {0, 60}, {0, 120}, {6, 30}, {12, 60}};
  int samples_per_level = 12;  // perturbations per level and frame
  std::uint64_t seed = 1;      // the only source of randomness

  bool Check(std::string* error) const;
};

// A frame to study: its observation and its true channel vector.
struct StudyFrame {
  int index = 0;  // the video frame, for the report
  Observation observation;
  Eigen::VectorXd truth_channels;
};

// `count` perturbations of `truth_channels` at `level` (see above).
std::vector<Eigen::VectorXd> PerturbChannels(const Eigen::VectorXd& truth_channels,
                                             const BodyModel& model, const PerturbationLevel& level,
                                             int count, std::mt19937_64* rng);

// Mean distance (mm) between corresponding cylinder end points of two bodies
// with the same parts: the size of a perturbation in body space.
double MeanEndpointDistanceMm(const BodyGeometry& a, const BodyGeometry& b);

struct LevelSummary {
  PerturbationLevel level;
  double mean_displacement_mm = 0.0;  // MeanEndpointDistanceMm to the truth
  double mean_cost_raster = 0.0;
  double mean_cost_analytic = 0.0;
};

struct PerturbationStudyReport {
  double pearson = 0.0;
  double spearman = 0.0;
  double raster_hyp_per_s = 0.0;
  double analytic_hyp_per_s = 0.0;
  double true_pose_rank_raster = 0.0;
  double true_pose_rank_analytic = 0.0;
  cv::Size resolution;
  int num_frames = 0;
  int num_hypotheses = 0;  // per path, truths included
  double mean_true_cost_raster = 0.0;
  double mean_true_cost_analytic = 0.0;
  std::vector<LevelSummary> levels;
  // Every hypothesis's costs (frame-major, the truth first in each frame).
  std::vector<double> raster_costs;
  std::vector<double> analytic_costs;

  // {"pearson", "spearman", "raster_hyp_per_s", "analytic_hyp_per_s",
  //  "true_pose_rank_raster", "true_pose_rank_analytic", "resolution": [w, h],
  //  plus "num_frames", "num_hypotheses", "mean_true_cost_*", "levels": [...]}.
  nlohmann::json ToJson() const;
};

// Runs the study; throws llctrack::Error when the options fail Check() or
// there is no frame. Both likelihoods must share the same LikelihoodOptions
// weights for the correlation to mean anything (not checked).
PerturbationStudyReport RunPerturbationStudy(const std::vector<StudyFrame>& frames,
                                             const BodyModel& model,
                                             const PerturbationStudyOptions& options,
                                             Likelihood* raster, Likelihood* analytic);

// The cost-vs-perturbation figure: left, both paths' mean cost per level
// against the level's mean displacement (the truth at 0); right, every
// hypothesis's raster cost against its analytic cost.
plot::Figure CostVsPerturbationFigure(const PerturbationStudyReport& report);

// Statistics, exposed for tests. Both vectors have the same size >= 2;
// a constant vector gives 0.
double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b);
// Pearson correlation of the average ranks (ties share their mean rank).
double SpearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b);
std::vector<double> AverageRanks(const std::vector<double>& values);
// Fraction of `perturbed` costs above `truth` (ties count half); 0 for none.
double FractionWorse(double truth, const std::vector<double>& perturbed);

}  // namespace llctrack
