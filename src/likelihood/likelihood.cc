#include "llctrack/likelihood/likelihood.h"

#include <cmath>

#include "llctrack/likelihood/analytic_likelihood.h"
#include "llctrack/likelihood/raster_likelihood.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

bool LikelihoodOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  for (double weight : {model_to_obs_weight, obs_to_model_weight, silhouette_weight}) {
    if (!(weight >= 0.0) || !std::isfinite(weight)) return fail("weights must be finite and >= 0");
  }
  if (model_to_obs_weight + obs_to_model_weight + silhouette_weight <= 0.0) {
    return fail("at least one weight must be positive");
  }
  if (num_threads < 0) return fail("num_threads must be >= 0 (0 = all cores)");
  if (!(sample_spacing_px >= 0.05 && sample_spacing_px <= 10.0)) {
    return fail("sample_spacing_px must be in [0.05, 10]");
  }
  if (cap_circle_samples < 8 || cap_circle_samples > 256) {
    return fail("cap_circle_samples must be in [8, 256]");
  }
  if (analytic_model != AnalyticModel::kExact && analytic_model != AnalyticModel::kFast) {
    return fail("analytic_model must be exact or fast");
  }
  if (!(fast_side_step_px >= 0.25 && fast_side_step_px <= 10.0)) {
    return fail("fast_side_step_px must be in [0.25, 10]");
  }
  if (fast_edge_stride < 1 || fast_edge_stride > 64)
    return fail("fast_edge_stride must be in [1, 64]");
  if (fast_silhouette_grid_px < 1 || fast_silhouette_grid_px > 8) {
    return fail("fast_silhouette_grid_px must be in [1, 8]");
  }
  if (render_slices < 3 || render_slices > 256) return fail("render_slices must be in [3, 256]");
  if (render_threads < 0 || render_threads > 8) return fail("render_threads must be in [0, 8]");
  if (raster_scoring != RasterScoring::kCpu && raster_scoring != RasterScoring::kShader) {
    return fail("raster_scoring must be cpu or shader");
  }
  if (max_tiles_per_pass < 1 || max_tiles_per_pass > 4096) {
    return fail("max_tiles_per_pass must be in [1, 4096]");
  }
  return true;
}

RasterScoring ParseRasterScoring(const std::string& text, const std::string& source) {
  if (text == "cpu") return RasterScoring::kCpu;
  if (text == "shader") return RasterScoring::kShader;
  throw Error(source + ": unknown raster scoring '" + text + "' (expected cpu or shader)");
}

std::string RasterScoringName(RasterScoring scoring) {
  return scoring == RasterScoring::kShader ? "shader" : "cpu";
}

AnalyticModel ParseAnalyticModel(const std::string& text, const std::string& source) {
  if (text == "exact") return AnalyticModel::kExact;
  if (text == "fast") return AnalyticModel::kFast;
  throw Error(source + ": unknown analytic model '" + text + "' (expected exact or fast)");
}

std::string AnalyticModelName(AnalyticModel model) {
  return model == AnalyticModel::kFast ? "fast" : "exact";
}

double TotalCost(const CostTerms& terms, const LikelihoodOptions& options) {
  return options.model_to_obs_weight * terms.model_to_obs +
         options.obs_to_model_weight * terms.obs_to_model +
         options.silhouette_weight * terms.silhouette;
}

CostTerms Likelihood::ScoreOne(const Observation& observation, const BodyGeometry& geometry) {
  std::vector<CostTerms> costs;
  Score(observation, {geometry}, &costs);
  return costs.front();
}

std::vector<std::string> LikelihoodNames() { return {"raster", "analytic"}; }

std::unique_ptr<Likelihood> MakeLikelihood(const std::string& name,
                                           const LikelihoodOptions& options) {
  if (name == "raster") return std::make_unique<RasterLikelihood>(options);
  if (name == "analytic") return std::make_unique<AnalyticLikelihood>(options);
  throw Error("--likelihood: unknown likelihood '" + name + "' (expected raster or analytic)");
}

}  // namespace llctrack
