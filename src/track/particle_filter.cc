#include "llctrack/track/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

ParticleSet StartingSet(const Eigen::VectorXd& state, int count, const GlobalDynamics& dynamics) {
  LLCTRACK_CHECK(state.allFinite());
  ParticleSet set;
  set.states = state.replicate(1, count);
  set.motion = dynamics.MeanMotion().replicate(1, count);
  set.weights = Eigen::VectorXd::Constant(count, 1.0 / count);
  return set;
}

// The estimate and its cost, in one extra batch of one (the mean is not one
// of the particles).
FrameEstimate EstimateFromParticles(const ParticleSet& particles, const Eigen::VectorXd& costs,
                                    const BatchCost& cost, int evaluations) {
  FrameEstimate estimate;
  estimate.state = WeightedMeanState(particles);
  estimate.cost = EvaluateBatch(cost, estimate.state)[0];
  if (!std::isfinite(estimate.cost)) estimate.cost = 0;
  estimate.evaluations = evaluations + 1;
  estimate.measured = true;
  estimate.summary = ParticleSummary(particles, costs);
  return estimate;
}

// Pose rows of every column clamped into `limits` (none when unset).
void ClampPoses(const PoseLimits& limits, Eigen::MatrixXd* states) {
  if (limits.lower.size() == 0) return;
  const Eigen::Index dims = limits.lower.size();
  for (Eigen::Index i = 0; i < states->cols(); ++i) {
    auto pose = states->col(i).segment(kStatePoseRow, dims);
    pose = pose.cwiseMax(limits.lower).cwiseMin(limits.upper);
  }
}

// `options` after Check(pose_dims), for a constructor's initialiser list.
template <typename Options>
const Options& Checked(const Options& options, int pose_dims) {
  std::string error;
  if (!options.Check(pose_dims, &error)) throw Error(error);
  return options;
}

}  // namespace

bool ParticleDiffusion::Check(int pose_dims, std::string* error) const {
  if (pose_step_sd.size() != pose_dims) {
    return Fail(error, "particle diffusion: pose_step_sd has " +
                           std::to_string(pose_step_sd.size()) + " values, the pose has " +
                           std::to_string(pose_dims));
  }
  if (!pose_step_sd.allFinite() || (pose_step_sd.array() < 0).any()) {
    return Fail(error, "particle diffusion: pose_step_sd must be finite and >= 0");
  }
  if (!(pelvis_sd_mm >= 0) || !(heading_sd_rad >= 0) || !(dynamics_noise_scale >= 0) ||
      !std::isfinite(pelvis_sd_mm + heading_sd_rad + dynamics_noise_scale)) {
    return Fail(error,
                "particle diffusion: pelvis_sd_mm, heading_sd_rad and "
                "dynamics_noise_scale must be finite and >= 0");
  }
  const PoseLimits& limits = pose_limits;
  if (limits.lower.size() == 0 && limits.upper.size() == 0) return true;
  if (limits.lower.size() != pose_dims || limits.upper.size() != pose_dims) {
    return Fail(error, "particle diffusion: the joint limits have " +
                           std::to_string(limits.lower.size()) + " and " +
                           std::to_string(limits.upper.size()) + " values, the pose has " +
                           std::to_string(pose_dims));
  }
  if (!(limits.lower.array() <= limits.upper.array()).all()) {
    return Fail(error, "particle diffusion: a joint limit has lower > upper (or is NaN)");
  }
  return true;
}

void DiffuseParticles(const GlobalDynamics& dynamics, const ParticleDiffusion& diffusion,
                      double scale, bool with_dynamics, std::mt19937_64& rng,
                      ParticleSet* particles) {
  if (with_dynamics) {
    dynamics.Propagate(diffusion.dynamics_noise_scale, rng, &particles->states, &particles->motion);
  }
  Eigen::VectorXd sd(particles->states.rows());
  sd.segment<3>(kStatePelvisRow).setConstant(diffusion.pelvis_sd_mm);
  sd[kStateHeadingRow] = diffusion.heading_sd_rad;
  sd.tail(diffusion.pose_step_sd.size()) = diffusion.pose_step_sd;
  AddGaussianNoise(scale * sd, rng, &particles->states);
  ClampPoses(diffusion.pose_limits, &particles->states);
}

Eigen::VectorXd WeightedMeanState(const ParticleSet& particles) {
  return particles.states * particles.weights / particles.weights.sum();
}

ParticleStats ParticleSummary(const ParticleSet& particles, const Eigen::VectorXd& costs) {
  double best = std::numeric_limits<double>::infinity();
  double weighted = 0;
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    if (!std::isfinite(costs[i])) continue;
    best = std::min(best, costs[i]);
    weighted += particles.weights[i] * costs[i];
  }
  const WeightedMoments moments = ComputeWeightedMoments(particles.states, particles.weights, 0.0);
  ParticleStats stats;
  stats.particles = particles.size();
  stats.effective_sample_size = EffectiveSampleSize(particles.weights);
  if (std::isfinite(best)) {
    stats.best_cost = best;
    stats.weighted_cost = weighted;
  }
  stats.pelvis_sd_mm =
      std::sqrt(moments.covariance.block<3, 3>(kStatePelvisRow, kStatePelvisRow).trace() / 3.0);
  stats.heading_sd_rad = std::sqrt(moments.covariance(kStateHeadingRow, kStateHeadingRow));
  return stats;
}

bool ParticleFilterOptions::Check(int pose_dims, std::string* error) const {
  if (method.empty()) return Fail(error, "particle filter: method name is empty");
  if (particles < 1) return Fail(error, "particle filter: particles must be >= 1");
  if (!(temperature > 0) || !std::isfinite(temperature)) {
    return Fail(error, "particle filter: temperature must be > 0");
  }
  return diffusion.Check(pose_dims, error);
}

ParticleFilterBase::ParticleFilterBase(int particles, const ParticleDiffusion& diffusion,
                                       int pose_dims, GlobalDynamics dynamics)
    : particle_count_(particles),
      diffusion_(diffusion),
      pose_dims_(pose_dims),
      dynamics_(std::move(dynamics)) {
  LLCTRACK_CHECK(particle_count_ >= 1);
}

void ParticleFilterBase::Initialize(const Eigen::VectorXd& state, std::mt19937_64& rng) {
  LLCTRACK_CHECK(state.size() == StateDims(pose_dims_));
  particles_ = StartingSet(state, particle_count_, dynamics_);
  ClampPoses(diffusion_.pose_limits, &particles_.states);
}

void ParticleFilterBase::ResampleAndDiffuse(std::mt19937_64& rng) {
  LLCTRACK_CHECK(particles_.size() > 0) << "Initialize() first";
  particles_ = ResampleParticles(particles_, particle_count_, rng);
  DiffuseParticles(dynamics_, diffusion_, 1.0, true, rng, &particles_);
}

FrameEstimate ParticleFilterBase::Predict(std::mt19937_64& rng) {
  // No measurement: the prediction step alone, leaving equal weights, so the
  // cloud spreads as the uncertainty grows.
  ResampleAndDiffuse(rng);
  FrameEstimate estimate;
  estimate.state = WeightedMeanState(particles_);
  estimate.measured = false;
  estimate.summary = ParticleSummary(particles_, Eigen::VectorXd());
  return estimate;
}

ParticleFilter::ParticleFilter(const ParticleFilterOptions& options, int pose_dims,
                               GlobalDynamics dynamics)
    : ParticleFilterBase(Checked(options, pose_dims).particles, options.diffusion, pose_dims,
                         std::move(dynamics)),
      options_(options) {}

FrameEstimate ParticleFilter::Update(const BatchCost& cost, std::mt19937_64& rng) {
  ResampleAndDiffuse(rng);
  const Eigen::VectorXd costs = EvaluateBatch(cost, particles_.states);
  particles_.weights = NormalizeLogWeights(CostsToLogWeights(costs, options_.temperature));
  return EstimateFromParticles(particles_, costs, cost, particles_.size());
}

bool AnnealedParticleFilterOptions::Check(int pose_dims, std::string* error) const {
  if (layers < 1) return Fail(error, "annealed particle filter: layers must be >= 1");
  if (particles < 2) return Fail(error, "annealed particle filter: particles must be >= 2");
  if (!(survival_rate > 0 && survival_rate < 1)) {
    return Fail(error, "annealed particle filter: survival_rate must be in (0, 1)");
  }
  return diffusion.Check(pose_dims, error);
}

double AnnealingExponent(const Eigen::VectorXd& costs, double survival_rate) {
  LLCTRACK_CHECK(survival_rate > 0 && survival_rate < 1);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -std::numeric_limits<double>::infinity();
  int finite = 0;
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    if (!std::isfinite(costs[i])) continue;
    ++finite;
    lowest = std::min(lowest, costs[i]);
    highest = std::max(highest, costs[i]);
  }
  if (finite < 2 || !(highest > lowest)) return 1.0;
  const double target = survival_rate * static_cast<double>(costs.size());
  auto survivors = [&](double beta) {
    return EffectiveSampleSize(NormalizeLogWeights(CostsToLogWeights(costs, 1.0 / beta)));
  };
  // ESS falls monotonically from N (beta = 0) towards the number of tied
  // minima; bracket beta on a log scale relative to the cost spread.
  const double spread = highest - lowest;
  double log_low = std::log(1e-6 / spread), log_high = std::log(1e6 / spread);
  if (survivors(std::exp(log_high)) >= target) return std::exp(log_high);
  if (survivors(std::exp(log_low)) <= target) return std::exp(log_low);
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double middle = 0.5 * (log_low + log_high);
    if (survivors(std::exp(middle)) > target) {
      log_low = middle;
    } else {
      log_high = middle;
    }
  }
  return std::exp(0.5 * (log_low + log_high));
}

AnnealedParticleFilter::AnnealedParticleFilter(const AnnealedParticleFilterOptions& options,
                                               int pose_dims, GlobalDynamics dynamics)
    : ParticleFilterBase(Checked(options, pose_dims).particles, options.diffusion, pose_dims,
                         std::move(dynamics)),
      options_(options) {}

FrameEstimate AnnealedParticleFilter::Update(const BatchCost& cost, std::mt19937_64& rng) {
  const int n = particle_count();
  ResampleAndDiffuse(rng);
  // Deutscher et al.: layer m's diffusion covariance is the product of the
  // survival rates so far times the base covariance, so its sd shrinks by
  // sqrt(survival_rate) per layer.
  const double shrink = std::sqrt(options_.survival_rate);
  double scale = 1.0;
  Eigen::VectorXd costs;
  std::vector<double> exponents;
  int evaluations = 0;
  for (int layer = 0; layer < options_.layers; ++layer) {
    if (layer > 0) {
      particles_ = ResampleParticles(particles_, n, rng);
      scale *= shrink;
      DiffuseParticles(dynamics(), diffusion(), scale, false, rng, &particles_);
    }
    costs = EvaluateBatch(cost, particles_.states);
    evaluations += n;
    const double beta = AnnealingExponent(costs, options_.survival_rate);
    particles_.weights = NormalizeLogWeights(CostsToLogWeights(costs, 1.0 / beta));
    exponents.push_back(beta);
  }
  FrameEstimate estimate = EstimateFromParticles(particles_, costs, cost, evaluations);
  std::get<ParticleStats>(estimate.summary).annealing_exponents = std::move(exponents);
  return estimate;
}

}  // namespace llctrack
