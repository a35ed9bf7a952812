// The paper's modified multiple hypothesis tracker in the LLC latent space
// (Sec. 3.3, Algorithm 2).
//
// The posterior p(X_t | Z_t) is a set of modes. Each mode is a local maximum
// of the likelihood with a state X = (P, heading, g), a weight, a local
// covariance, the latent velocity of its constant-velocity predictor and the
// heading-frame motion of the global dynamics (track/global_dynamics.h).
// One Update:
//   Prediction    every mode passes through the latent predictor (g += the
//                 training walk's latent flow at g by default, Algorithm 2's
//                 constant velocity with flow_blend 0; see MhtOptions) and
//                 the global dynamics' mean.
//   Likelihood 1  seeds are sampled around each predicted mode: g from the
//                 covariance of the mode's LLC cluster (Eq. 3), pelvis and
//                 heading from the global dynamics (sampled jointly);
//   Likelihood 2  a few rounds of local search per mode find the
//                 likelihood's local maxima (every mode's proposals of a
//                 round form one batch);
//   Likelihood 3  each mode's local statistics (mean, covariance, likelihood)
//                 are measured from its weighted samples;
//   Posterior     Eq. (11): weight ∝ likelihood at the maximum x prior weight;
//   Maintenance   modes that reach the same place are merged, negligible
//                 ones pruned, and the free slots re-spawned at unoccupied
//                 cluster centres, so a jump between clusters is caught;
//                 beyond the paper, the lightest modes are replaced by
//                 re-detections from the silhouette (track/mht_redetection.h).
// The estimate is the heaviest mode's maximum, its pelvis moved to the modes'
// weighted mean (MhtOptions::mean_pelvis).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "llctrack/learn/latent_model.h"  // LatentCluster: a latent Gaussian (Fig. 3)
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/latent_flow.h"
#include "llctrack/track/tracker.h"

namespace llctrack {

struct MhtOptions {
  // Number of modes kept (paper Sec. 4: 10).
  int modes = 10;
  // Seeds sampled around each predicted mode (Algorithm 2, step 1).
  int seeds_per_mode = 16;
  // Rounds of local search per mode after the seeds (step 2), each with
  // `samples_per_round` proposals per mode around its `elites` best samples.
  int search_rounds = 3;
  int samples_per_round = 8;
  int elites = 2;
  // Seed spread in g: sd = seed_scale x the cluster's sd (cluster covariance
  // scaled by seed_scale^2). Each search round multiplies every spread by
  // search_shrink. 1: the paper draws the seeds "based on the covariance
  // matrix of each cluster"; smaller spreads cannot cover one frame's latent
  // step (about 0.35 latent units at 30 frames/s, a cluster's sd along the
  // walk is 0.3-0.8), so modes stalled at cluster centres.
  double seed_scale = 1.0;
  double search_shrink = 0.5;
  // Spread of the seeds' pelvis (mm) and heading (rad) around the dynamics'
  // sample, and the first search round's pelvis/heading spread. Monocular
  // depth is barely seen by the likelihood, so a wide spread lets each
  // mode's depth random-walk (20 mm gave 100+ mm depth errors within a
  // clip); too narrow, and a pelvis that is off cannot be pulled back. Over
  // CMU 39 clips 01/05/09 x 4 cameras (raster, 320 x 240, motion_gain 0.1):
  // 10 mm 92.8 mm mean error, 15 mm 114.5, 20 mm 112.7 (seed 1).
  double pelvis_sd_mm = 10.0;
  double heading_sd_rad = 0.02;
  // Multiplies the global dynamics' noise when seeds sample it.
  double dynamics_noise_scale = 1.0;
  // Cost -> likelihood: p ∝ exp(-cost / temperature) (track/sampling.h);
  // in cost units.
  double temperature = 0.25;
  // Weight of the prediction prior p(X_t | Z_{t-1}) in each sample's score
  // (Eq. 11): 1 scores samples by the posterior, 0 by the likelihood alone.
  double prior_weight = 1.0;
  // The constant-velocity predictor carries this fraction of the last
  // frame's latent displacement (Algorithm 2: constant velocity, 1). Less
  // makes a mode lag the walk's fast latent motion.
  double velocity_damping = 1.0;
  // With a latent flow (track/latent_flow.h, learned from the training
  // walks): a mode's predicted latent step is
  //   (1 - flow_blend) x its measured velocity + flow_blend x the flow's step at its g,
  // and a mode without a measured velocity (the initial one, a re-spawned
  // one) starts with the flow's step. 0 is Algorithm 2's constant velocity,
  // under which a mode starts at rest and, from its first measurement on,
  // carries straight on where the walk's latent loop bends (the first
  // measurement sent the initial mode backwards along the loop on 39_05
  // cam0). Over CMU 39 clips 01/05/09 x 4 cameras, seeds 1-3 (36 runs):
  // mean error 95.4 mm at 1 (16 runs below 80 mm), 105.8 mm at 0 (6 runs).
  // Without a flow (priors fitted before it existed) the predictor is the
  // constant velocity whatever flow_blend says.
  double flow_blend = 1.0;
  // The global motion after an update: this fraction of the measured motion
  // (from the previous maximum to the new one), the rest the prediction, i.e.
  // an exponential average of the measured velocity over about 1 / gain
  // frames. 0 follows the learned AR(1) dynamics only, whose forward speed is
  // the training subject's (CMU 07: 1,475 mm/s): a walker 6 % slower (CMU
  // 39_09: 1,390 mm/s) then leaves the pelvis 200 mm behind after 3 s,
  // along the viewing ray where the likelihood cannot pull it back. Larger
  // gains feed the maximum's frame-to-frame jitter (the search spread) into
  // the velocity and the depth drifts. Over CMU 39 clips 01/05/09 x 4
  // cameras (raster, 320 x 240), mean error: gain 0.1 with pelvis_sd_mm 10
  // 106 mm (seeds 1-3: 92.8, 111.9, 112.7); gain 0 with pelvis_sd_mm 5 124 mm
  // (seeds 1-2); gain 0.1 / 0.3 with pelvis_sd_mm 5 114.7 / 125.5 (seed 1).
  double motion_gain = 0.1;
  // Two modes merge when their latent points are closer than merge_distance
  // (Mahalanobis, in the heavier mode's cluster covariance) and their pelvis
  // positions closer than merge_pelvis_mm.
  double merge_distance = 0.25;
  double merge_pelvis_mm = 40.0;
  // Modes lighter than prune_ratio x the heaviest are dropped.
  double prune_ratio = 1e-4;
  // Prior weight of a newly spawned mode, as a fraction of 1 / modes.
  double spawn_weight = 0.5;
  // Prior weights are mixed with the uniform distribution by this fraction
  // before Eq. (11), so no surviving mode's prior is ever zero.
  double weight_floor = 0.02;
  // Floor of the variances of the local statistics.
  double variance_floor = 1e-8;
  // Floor of the eigenvalues of every cluster covariance used for seeding,
  // the prediction prior and cluster membership (latent units^2; G has unit
  // covariance over the training frames). LLC clusters are segments of the
  // walk's latent loop: thin across it (down to sd 0.001 on CMU 07), so a
  // mode whose prediction leaves the loop by a little could never be
  // sampled back. 0.01 (sd 0.1) is a third of one frame's latent step at
  // 30 frames/s (about 0.35 on CMU 07 and 39).
  double cluster_variance_floor = 0.01;
  // The estimate's pelvis: the posterior mean of the modes' pelvis positions
  // (weights as reported) instead of the heaviest mode's own; the pose and
  // heading stay the heaviest mode's. Monocular depth leaves modes 100-250
  // mm apart along the viewing ray with similar weights (the likelihood's
  // depth minimum is itself 90 mm off on average where the person's shape
  // differs from the cylinders; PERFORMANCE.md, "What limits depth"), and
  // the mean minimises the expected squared error where the heaviest mode
  // is a coin toss between them. Over CMU 39 clips 01/05/09 x
  // 4 cameras, seeds 1-3 (36 runs): 73.3 mm mean error against 79.3 with
  // the heaviest mode's pelvis (computed from the same runs' reported modes).
  // FrameEstimate::cost stays the heaviest mode's (the maximum's cost).
  bool mean_pelvis = true;

  bool Check(std::string* error) const;
};

// One mode as reported after a frame.
struct MhtMode {
  int id = 0;                        // stable across frames; new modes take new ids
  int cluster = 0;                   // most responsible latent cluster of `state`'s g
  double weight = 0;                 // posterior weight (modes sum to one)
  double cost = 0;                   // cost at `state` (valid when evaluated)
  bool evaluated = false;            // false for a mode spawned after the last measurement
  Eigen::VectorXd state;             // the local maximum: pelvis, heading, g
  Eigen::VectorXd latent_velocity;   // g per frame
  Eigen::VectorXd motion;            // global dynamics motion (4)
  Eigen::VectorXd local_mean;        // weighted mean of the mode's samples
  Eigen::MatrixXd local_covariance;  // their weighted covariance
};

class MhtTracker : public Tracker {
 public:
  // clusters: at least one, all of the same latent dims. Throws llctrack::Error
  // when the options fail Check() or a cluster is malformed.
  // `flow` may be empty: the constant-velocity predictor, unmeasured modes at rest.
  MhtTracker(const MhtOptions& options, std::vector<LatentCluster> clusters,
             GlobalDynamics dynamics, LatentFlow flow = {});

  std::string method() const override { return "mht"; }
  int pose_dims() const override { return latent_dims_; }

  // The initial mode at `state` (e.g. the embedded frame-0 pose), the other
  // modes at the cluster centres with the same pelvis and heading.
  void Initialize(const Eigen::VectorXd& state, std::mt19937_64& rng) override;
  // Modes at the given states (at most `modes`, equal weights, zero
  // velocities, the dynamics' mean motion); free slots are spawned at cluster
  // centres as usual. For searches from several candidates (track/auto_init.h).
  void InitializeModes(const std::vector<Eigen::VectorXd>& states);
  FrameEstimate Update(const BatchCost& cost, std::mt19937_64& rng) override;
  // States (pelvis, heading, g) that the next Update puts in place of its
  // lightest predicted modes (never the heaviest), each a new mode with the
  // spawn weight, the flow's latent step and the heaviest mode's motion.
  void SetRedetections(std::vector<Eigen::VectorXd> states) { redetections_ = std::move(states); }
  FrameEstimate Predict(std::mt19937_64& rng) override;

  // A prior on the heading from outside the tracker (beyond the paper): every
  // later Update adds 0.5 (wrap(heading - heading_rad) / sd_rad)^2 to each
  // sample's energy, so it steers both the local search and the modes'
  // weights (Eq. 11), until it is replaced or cleared (nullopt). E.g. the
  // direction of travel of a first pass's smoothed trajectory
  // (track/heading_guide.h).
  struct HeadingPrior {
    double heading_rad = 0.0;
    double sd_rad = 0.1;  // > 0
  };
  void SetHeadingPrior(std::optional<HeadingPrior> prior);

  const std::vector<MhtMode>& modes() const { return modes_; }
  // The cluster most responsible for latent point g (max P(s) N(g; kappa_s, Sigma_s)).
  int MostLikelyCluster(const Eigen::VectorXd& g) const;

 private:
  struct ModeSamples;
  struct ClusterCache {
    Eigen::MatrixXd lower_factor;  // Cholesky factor of the covariance
    Eigen::MatrixXd inverse;
    double log_normaliser = 0;  // log P(s) - 0.5 log det(2 pi Sigma)
  };

  void PredictModes(std::mt19937_64& rng);
  void ApplyRedetections();
  void NormalizeWeights();  // modes' weights to sum to one
  Eigen::VectorXd PredictedLatentStep(const MhtMode& mode) const;
  Eigen::MatrixXd SampleAround(int mode_index, const Eigen::VectorXd& center, double scale,
                               int count, bool sample_dynamics, std::mt19937_64& rng) const;
  Eigen::VectorXd Energies(int mode_index, const Eigen::MatrixXd& states,
                           const Eigen::VectorXd& costs) const;
  void LocalSearch(const BatchCost& cost, std::vector<ModeSamples>* samples,
                   std::mt19937_64& rng) const;
  void UpdatePosterior(const std::vector<ModeSamples>& samples);
  void MergeAndPrune();
  void Respawn();
  // A new mode at `state`: the flow's latent step, the given global motion,
  // no local statistics yet.
  MhtMode NewModeAt(const Eigen::VectorXd& state, const Eigen::VectorXd& motion);
  MhtMode SpawnAt(int cluster, const MhtMode& template_mode);
  FrameEstimate Report(int evaluations, bool measured) const;
  MhtSummary Summary() const;  // the modes; best_mode left 0
  double LatentDistance(const MhtMode& a, const MhtMode& b) const;

  MhtOptions options_;
  std::vector<LatentCluster> clusters_;
  std::vector<ClusterCache> cache_;
  GlobalDynamics dynamics_;
  LatentFlow flow_;
  int latent_dims_ = 0;
  std::vector<MhtMode> modes_;
  // The state each mode had before the current prediction, for the motion
  // measurement (same order as modes_ during an Update).
  std::vector<Eigen::VectorXd> previous_states_;
  std::vector<int> predicted_clusters_;        // cluster of each predicted mode
  std::vector<Eigen::VectorXd> redetections_;  // for the next Update
  std::optional<HeadingPrior> heading_prior_;
  int next_id_ = 0;
};

}  // namespace llctrack
