// Particle filters: the paper's baselines (Sec. 4).
//
//  * ParticleFilter — sampling-importance-resampling (CONDENSATION, Isard &
//    Blake 1998): resample, diffuse, weight by the likelihood. Serves both
//    the simple particle filter over full joint angles + pelvis ("pf", 2000
//    particles) and the GPLVM particle filter of Tian, Li & Sclaroff 2005
//    ("gplvm-pf", 200 particles in the GPLVM's latent space + pelvis; the
//    pose is decoded by the GP mean inside the cost).
//  * AnnealedParticleFilter — Deutscher, Blake & Reid 2000 ("apf"): per
//    frame, `layers` rounds of weighting with a sharpened likelihood
//    w^beta_m, each exponent beta_m chosen so that the fraction of
//    particles that survive resampling (effective sample size / N) is
//    `survival_rate`; between layers the particles are resampled and
//    diffused with a spread that shrinks by sqrt(survival_rate) per layer.
//
// Both derive from ParticleFilterBase, which owns the particle set, the
// starting set and the prediction step (track/sampling.h's resampling, then
// DiffuseParticles() below); they differ only in Update. Particles carry the global motion of
// track/global_dynamics.h as hidden per-particle state, so pelvis and heading
// follow the learned linear dynamics. The estimate is the weighted mean.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

#include "llctrack/body/pose_limits.h"
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/sampling.h"
#include "llctrack/track/tracker.h"

namespace llctrack {

// The prediction noise of a particle.
struct ParticleDiffusion {
  // Per-frame random-walk sd of every pose coordinate: radians for joint
  // angles (typically the mocap's frame-to-frame sd at the video's frame
  // rate), latent units for a latent space. Size = the pose dims.
  Eigen::VectorXd pose_step_sd;
  // Extra per-frame random walk of pelvis (mm, each axis) and heading (rad)
  // on top of the sampled global dynamics; it lets the filter correct a drift
  // the dynamics' noise alone would take many frames to undo.
  double pelvis_sd_mm = 10.0;
  double heading_sd_rad = 0.03;
  // Multiplies the global dynamics' own noise.
  double dynamics_noise_scale = 1.0;
  // Joint limits of the pose coordinates (body/pose_limits.h), radians; both
  // vectors empty for none. Every particle's pose is clamped into
  // [lower, upper] at Initialize and after every diffusion, so no sampled
  // pose breaks a limit, and nor does the weighted mean (the box is convex).
  PoseLimits pose_limits;

  bool Check(int pose_dims, std::string* error) const;
};

// One prediction step for every particle of *particles (motion rows = the 4
// global-motion components): when `with_dynamics`, the global dynamics
// (sampled, noise x dynamics_noise_scale); then the pose and the extra
// pelvis/heading random walks, all sds multiplied by `scale`; then the pose
// rows are clamped into diffusion.pose_limits (when set).
void DiffuseParticles(const GlobalDynamics& dynamics, const ParticleDiffusion& diffusion,
                      double scale, bool with_dynamics, std::mt19937_64& rng,
                      ParticleSet* particles);

// The weighted mean state of a particle set (heading is never wrapped, so
// its arithmetic mean is meaningful for a unimodal cloud).
Eigen::VectorXd WeightedMeanState(const ParticleSet& particles);

// Summary of a weighted particle set (`costs`: its particles' costs, or empty).
ParticleStats ParticleSummary(const ParticleSet& particles, const Eigen::VectorXd& costs);

struct ParticleFilterOptions {
  std::string method = "pf";  // name reported in track.json ("pf" or "gplvm-pf")
  int particles = 2000;       // paper Sec. 4: 2000 for pf, 200 for gplvm-pf
  // Cost -> likelihood: p ∝ exp(-cost / temperature) (track/sampling.h).
  double temperature = 0.25;
  ParticleDiffusion diffusion;

  bool Check(int pose_dims, std::string* error) const;
};

// What PF and APF share: the particle set, Initialize (every particle at the
// given state, its pose clamped into the limits, the global motion at its
// mean, equal weights) and the
// prediction step (resample by weight to `particles`, then DiffuseParticles
// with the dynamics at scale 1). Predict() is that step alone.
class ParticleFilterBase : public Tracker {
 public:
  int pose_dims() const override { return pose_dims_; }
  void Initialize(const Eigen::VectorXd& state, std::mt19937_64& rng) override;
  FrameEstimate Predict(std::mt19937_64& rng) override;

  const ParticleSet& particles() const { return particles_; }

 protected:
  // `diffusion` must pass Check(pose_dims) and `particles` be >= 1 (the
  // derived constructors check their options first).
  ParticleFilterBase(int particles, const ParticleDiffusion& diffusion, int pose_dims,
                     GlobalDynamics dynamics);

  // Resample to particle_count() by the current weights, then diffuse with
  // the dynamics at scale 1. Requires Initialize().
  void ResampleAndDiffuse(std::mt19937_64& rng);

  int particle_count() const { return particle_count_; }
  const ParticleDiffusion& diffusion() const { return diffusion_; }
  const GlobalDynamics& dynamics() const { return dynamics_; }

  ParticleSet particles_;

 private:
  int particle_count_;
  ParticleDiffusion diffusion_;
  int pose_dims_;
  GlobalDynamics dynamics_;
};

class ParticleFilter : public ParticleFilterBase {
 public:
  // Throws llctrack::Error when the options fail Check().
  ParticleFilter(const ParticleFilterOptions& options, int pose_dims, GlobalDynamics dynamics);

  std::string method() const override { return options_.method; }
  FrameEstimate Update(const BatchCost& cost, std::mt19937_64& rng) override;

 private:
  ParticleFilterOptions options_;
};

struct AnnealedParticleFilterOptions {
  int layers = 10;      // paper Sec. 4, after Deutscher et al.: 10 layers
  int particles = 100;  // of 100 particles each
  // Target fraction of particles surviving each layer's resampling (ESS / N);
  // Deutscher et al. use 0.5.
  double survival_rate = 0.5;
  ParticleDiffusion diffusion;

  bool Check(int pose_dims, std::string* error) const;
};

// The annealing exponent beta >= 0 for which the weights exp(-beta (c - c_min))
// have effective sample size survival_rate x N (Deutscher et al. 2000), by
// bisection on log beta. Costs that are all equal (or fewer than two finite)
// give beta = 1 (any beta keeps every particle). survival_rate in (0, 1).
double AnnealingExponent(const Eigen::VectorXd& costs, double survival_rate);

class AnnealedParticleFilter : public ParticleFilterBase {
 public:
  // Throws llctrack::Error when the options fail Check().
  AnnealedParticleFilter(const AnnealedParticleFilterOptions& options, int pose_dims,
                         GlobalDynamics dynamics);

  std::string method() const override { return "apf"; }
  FrameEstimate Update(const BatchCost& cost, std::mt19937_64& rng) override;

 private:
  AnnealedParticleFilterOptions options_;
};

}  // namespace llctrack
