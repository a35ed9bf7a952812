#include "llctrack/likelihood/perturbation_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

// Scores a batch, returning totals and adding the wall time to *seconds.
std::vector<double> TimedTotals(Likelihood* likelihood, const Observation& observation,
                                const std::vector<BodyGeometry>& batch, double* seconds) {
  std::vector<CostTerms> costs;
  const auto start = std::chrono::steady_clock::now();
  likelihood->Score(observation, batch, &costs);
  *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<double> totals(costs.size());
  for (size_t i = 0; i < costs.size(); ++i) totals[i] = costs[i].total;
  return totals;
}

}  // namespace

bool PerturbationStudyOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (levels.empty()) return fail("at least one perturbation level is needed");
  for (const PerturbationLevel& level : levels) {
    if (!(level.angle_sigma_deg >= 0.0 && level.pelvis_sigma_mm >= 0.0 &&
          level.angle_sigma_deg + level.pelvis_sigma_mm > 0.0 &&
          std::isfinite(level.angle_sigma_deg + level.pelvis_sigma_mm))) {
      return fail("every level needs finite, non-negative sizes, not both zero");
    }
  }
  if (samples_per_level < 1) return fail("samples_per_level must be >= 1");
  return true;
}

std::vector<Eigen::VectorXd> PerturbChannels(const Eigen::VectorXd& truth_channels,
                                             const BodyModel& model, const PerturbationLevel& level,
                                             int count, std::mt19937_64* rng) {
  const Skeleton& skeleton = model.skeleton();
  LLCTRACK_CHECK(truth_channels.size() == skeleton.NumChannels());
  std::vector<int> angle_channels;
  for (const PoseComponent& component : model.pose_parameterization().components()) {
    if (component.channel_index >= 0) angle_channels.push_back(component.channel_index);
  }
  std::vector<int> pelvis_channels;
  const Joint& root = skeleton.joints.front();
  for (size_t c = 0; c < root.channels.size(); ++c) {
    if (!IsRotation(root.channels[c])) pelvis_channels.push_back(skeleton.ChannelOffset(0) + c);
  }
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> perturbed(count, truth_channels);
  for (Eigen::VectorXd& channels : perturbed) {
    for (int c : angle_channels) channels[c] += level.angle_sigma_deg * normal(*rng);
    for (int c : pelvis_channels) channels[c] += level.pelvis_sigma_mm * normal(*rng);
  }
  return perturbed;
}

double MeanEndpointDistanceMm(const BodyGeometry& a, const BodyGeometry& b) {
  LLCTRACK_CHECK(a.parts.size() == b.parts.size());
  if (a.parts.empty()) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < a.parts.size(); ++i) {
    sum += (a.parts[i].start_mm - b.parts[i].start_mm).norm() +
           (a.parts[i].end_mm - b.parts[i].end_mm).norm();
  }
  return sum / (2.0 * a.parts.size());
}

std::vector<double> AverageRanks(const std::vector<double>& values) {
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t i, size_t j) { return values[i] < values[j]; });
  std::vector<double> ranks(values.size());
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin + 1;
    while (end < order.size() && values[order[end]] == values[order[begin]]) ++end;
    const double mean_rank = 0.5 * (begin + end - 1) + 1.0;  // 1-based
    for (size_t k = begin; k < end; ++k) ranks[order[k]] = mean_rank;
    begin = end;
  }
  return ranks;
}

double PearsonCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  LLCTRACK_CHECK(a.size() == b.size() && a.size() >= 2);
  const double mean_a = Mean(a);
  const double mean_b = Mean(b);
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - mean_a) * (b[i] - mean_b);
    aa += (a[i] - mean_a) * (a[i] - mean_a);
    bb += (b[i] - mean_b) * (b[i] - mean_b);
  }
  if (aa <= 0.0 || bb <= 0.0) return 0.0;
  return ab / std::sqrt(aa * bb);
}

double SpearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  return PearsonCorrelation(AverageRanks(a), AverageRanks(b));
}

double FractionWorse(double truth, const std::vector<double>& perturbed) {
  if (perturbed.empty()) return 0.0;
  double worse = 0.0;
  for (double cost : perturbed) worse += cost > truth ? 1.0 : (cost == truth ? 0.5 : 0.0);
  return worse / static_cast<double>(perturbed.size());
}

PerturbationStudyReport RunPerturbationStudy(const std::vector<StudyFrame>& frames,
                                             const BodyModel& model,
                                             const PerturbationStudyOptions& options,
                                             Likelihood* raster, Likelihood* analytic) {
  std::string error;
  if (!options.Check(&error)) throw Error("perturbation study: " + error);
  if (frames.empty()) throw Error("perturbation study: no frames");
  std::mt19937_64 rng(options.seed);
  PerturbationStudyReport report;
  report.resolution =
      cv::Size(frames.front().observation.width(), frames.front().observation.height());
  report.num_frames = static_cast<int>(frames.size());
  const size_t num_levels = options.levels.size();
  std::vector<std::vector<double>> displacement(num_levels), level_raster(num_levels),
      level_analytic(num_levels);
  std::vector<double> ranks_raster, ranks_analytic, true_raster, true_analytic;
  double raster_seconds = 0.0, analytic_seconds = 0.0;
  {
    // Untimed warm-up: the first raster call creates its GL context and
    // compiles its shaders, which is not scoring.
    std::vector<BodyGeometry> warm_up(1);
    model.PoseChannels(frames.front().truth_channels, &warm_up.front(), nullptr);
    double ignored = 0.0;
    TimedTotals(raster, frames.front().observation, warm_up, &ignored);
    TimedTotals(analytic, frames.front().observation, warm_up, &ignored);
  }

  for (const StudyFrame& frame : frames) {
    std::vector<BodyGeometry> batch(1);
    model.PoseChannels(frame.truth_channels, &batch.front(), nullptr);
    std::vector<size_t> level_of;  // per perturbed hypothesis
    for (size_t l = 0; l < num_levels; ++l) {
      for (const Eigen::VectorXd& channels : PerturbChannels(
               frame.truth_channels, model, options.levels[l], options.samples_per_level, &rng)) {
        batch.emplace_back();
        model.PoseChannels(channels, &batch.back(), nullptr);
        level_of.push_back(l);
        displacement[l].push_back(MeanEndpointDistanceMm(batch.front(), batch.back()));
      }
    }
    const std::vector<double> r = TimedTotals(raster, frame.observation, batch, &raster_seconds);
    const std::vector<double> a =
        TimedTotals(analytic, frame.observation, batch, &analytic_seconds);
    for (size_t h = 1; h < batch.size(); ++h) {
      level_raster[level_of[h - 1]].push_back(r[h]);
      level_analytic[level_of[h - 1]].push_back(a[h]);
    }
    ranks_raster.push_back(FractionWorse(r.front(), std::vector<double>(r.begin() + 1, r.end())));
    ranks_analytic.push_back(FractionWorse(a.front(), std::vector<double>(a.begin() + 1, a.end())));
    true_raster.push_back(r.front());
    true_analytic.push_back(a.front());
    report.raster_costs.insert(report.raster_costs.end(), r.begin(), r.end());
    report.analytic_costs.insert(report.analytic_costs.end(), a.begin(), a.end());
  }

  report.num_hypotheses = static_cast<int>(report.raster_costs.size());
  report.pearson = PearsonCorrelation(report.raster_costs, report.analytic_costs);
  report.spearman = SpearmanCorrelation(report.raster_costs, report.analytic_costs);
  report.raster_hyp_per_s = report.num_hypotheses / std::max(raster_seconds, 1e-9);
  report.analytic_hyp_per_s = report.num_hypotheses / std::max(analytic_seconds, 1e-9);
  report.true_pose_rank_raster = Mean(ranks_raster);
  report.true_pose_rank_analytic = Mean(ranks_analytic);
  report.mean_true_cost_raster = Mean(true_raster);
  report.mean_true_cost_analytic = Mean(true_analytic);
  for (size_t l = 0; l < num_levels; ++l) {
    report.levels.push_back(LevelSummary{options.levels[l], Mean(displacement[l]),
                                         Mean(level_raster[l]), Mean(level_analytic[l])});
  }
  return report;
}

nlohmann::json PerturbationStudyReport::ToJson() const {
  nlohmann::json level_rows = nlohmann::json::array();
  for (const LevelSummary& summary : levels) {
    level_rows.push_back({{"angle_sigma_deg", summary.level.angle_sigma_deg},
                          {"pelvis_sigma_mm", summary.level.pelvis_sigma_mm},
                          {"mean_displacement_mm", summary.mean_displacement_mm},
                          {"mean_cost_raster", summary.mean_cost_raster},
                          {"mean_cost_analytic", summary.mean_cost_analytic}});
  }
  return {{"pearson", pearson},
          {"spearman", spearman},
          {"raster_hyp_per_s", raster_hyp_per_s},
          {"analytic_hyp_per_s", analytic_hyp_per_s},
          {"true_pose_rank_raster", true_pose_rank_raster},
          {"true_pose_rank_analytic", true_pose_rank_analytic},
          {"resolution", {resolution.width, resolution.height}},
          {"num_frames", num_frames},
          {"num_hypotheses", num_hypotheses},
          {"mean_true_cost_raster", mean_true_cost_raster},
          {"mean_true_cost_analytic", mean_true_cost_analytic},
          {"levels", level_rows}};
}

plot::Figure CostVsPerturbationFigure(const PerturbationStudyReport& report) {
  plot::Figure figure(1, 2, 560, 440);
  figure.SetTitle("Likelihood at " + std::to_string(report.resolution.width) + "x" +
                  std::to_string(report.resolution.height) + ": raster vs analytic (" +
                  std::to_string(report.num_frames) + " frames)");
  std::vector<LevelSummary> levels = report.levels;
  std::sort(levels.begin(), levels.end(), [](const LevelSummary& a, const LevelSummary& b) {
    return a.mean_displacement_mm < b.mean_displacement_mm;
  });
  // Left: mean cost per level against its mean displacement, the truth at 0.
  const Eigen::Index n = static_cast<Eigen::Index>(levels.size()) + 1;
  Eigen::VectorXd displacement(n), raster(n), analytic(n);
  displacement[0] = 0.0;
  raster[0] = report.mean_true_cost_raster;
  analytic[0] = report.mean_true_cost_analytic;
  for (Eigen::Index i = 1; i < n; ++i) {
    displacement[i] = levels[i - 1].mean_displacement_mm;
    raster[i] = levels[i - 1].mean_cost_raster;
    analytic[i] = levels[i - 1].mean_cost_analytic;
  }
  plot::Axes& curves = figure.panel(0, 0);
  curves.SetTitle("cost vs perturbation");
  curves.SetXLabel("mean cylinder end-point displacement (mm)");
  curves.SetYLabel("mean cost (px)");
  curves.Line(displacement, raster, plot::PaletteColor(3), "raster");
  curves.Scatter(displacement, raster, plot::PaletteColor(3), "", 4);
  curves.Line(displacement, analytic, plot::PaletteColor(0), "analytic");
  curves.Scatter(displacement, analytic, plot::PaletteColor(0), "", 4);
  // Right: every hypothesis, raster cost against analytic cost.
  plot::Axes& agreement = figure.panel(0, 1);
  char title[96];
  std::snprintf(title, sizeof(title), "per hypothesis: spearman %.3f, pearson %.3f",
                report.spearman, report.pearson);
  agreement.SetTitle(title);
  agreement.SetXLabel("raster cost (px)");
  agreement.SetYLabel("analytic cost (px)");
  agreement.SetLegend(false);
  agreement.Scatter(
      Eigen::Map<const Eigen::VectorXd>(report.raster_costs.data(), report.raster_costs.size()),
      Eigen::Map<const Eigen::VectorXd>(report.analytic_costs.data(), report.analytic_costs.size()),
      plot::PaletteColor(2), "", 2);
  return figure;
}

}  // namespace llctrack
