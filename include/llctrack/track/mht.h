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
//                 optionally, seeds moved along the viewing ray
//                 (MhtOptions::ray_search, track/mht_ray_search.h);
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
#include <any>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "llctrack/learn/latent_model.h"  // LatentCluster: a latent Gaussian (Fig. 3)
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/latent_flow.h"
#include "llctrack/track/mht_ray_search.h"
#include "llctrack/track/placement_depth_prior.h"
#include "llctrack/track/tracker.h"
#include "llctrack/track/walker_pace.h"

namespace llctrack {

struct MhtOptions {
  int modes = 10;  // modes kept, >= 1 (paper Sec. 4: 10)
  // Seeds sampled around each predicted mode (Algorithm 2, step 1), >= 1.
  int seeds_per_mode = 16;
  // Rounds of local search per mode after the seeds (step 2), >= 0, each
  // with samples_per_round proposals per mode around its `elites` best.
  int search_rounds = 3;
  int samples_per_round = 8;
  int elites = 2;
  // Seed spread in g: sd = seed_scale x the cluster's sd (> 0; 1: "based on
  // the covariance matrix of each cluster", Sec. 3.3). Each search round
  // multiplies every spread by search_shrink, in (0, 1].
  // Default: docs/decisions/track_mht_search.md.
  double seed_scale = 1.0;
  double search_shrink = 0.5;
  // Spread of the seeds' pelvis (mm) and heading (rad) around the
  // dynamics' sample, and of the first search round; >= 0.
  // Default: docs/decisions/track_mht_search.md.
  double pelvis_sd_mm = 10.0;
  double heading_sd_rad = 0.02;
  double dynamics_noise_scale = 1.0;  // x the global dynamics' noise in the seeds, >= 0
  // Cost -> likelihood: p ∝ exp(-cost / temperature) (track/sampling.h);
  // cost units, > 0.
  double temperature = 0.25;
  // Weight of the prediction prior p(X_t | Z_{t-1}) in each sample's score
  // (Eq. 11), >= 0: 1 scores by the posterior, 0 by the likelihood alone.
  double prior_weight = 1.0;
  // Fraction of the last frame's latent displacement the constant-velocity
  // predictor carries, in [0, 1] (Algorithm 2: 1).
  double velocity_damping = 1.0;
  // With a latent flow (track/latent_flow.h): a mode's predicted latent
  // step is (1 - flow_blend) x its measured velocity + flow_blend x the
  // flow's step at its g, in [0, 1]; an unmeasured mode starts with the
  // flow's step. 0 (or no flow) is Algorithm 2's constant velocity.
  // Default: docs/decisions/track_mht_search.md.
  double flow_blend = 1.0;
  // The global motion after an update: motion_gain x the measured motion
  // (previous maximum to new) + (1 - motion_gain) x the prediction, in
  // [0, 1]; 0 follows the learned dynamics only.
  // Default: docs/decisions/track_mht_search.md.
  double motion_gain = 0.1;
  // Two modes merge when their latent points are closer than merge_distance
  // (Mahalanobis, in the heavier mode's cluster covariance) and their
  // pelvis positions closer than merge_pelvis_mm; both >= 0.
  double merge_distance = 0.25;
  double merge_pelvis_mm = 40.0;
  double prune_ratio = 1e-4;  // modes lighter than this x the heaviest are dropped, [0, 1)
  double spawn_weight = 0.5;  // a new mode's prior weight, x 1 / modes, in (0, 1]
  // Prior weights are mixed with the uniform distribution by this fraction
  // before Eq. (11), in [0, 1), so no surviving mode's prior is ever zero.
  double weight_floor = 0.02;
  double variance_floor = 1e-8;  // floor of the local statistics' variances, > 0
  // Floor of the eigenvalues of every cluster covariance used for seeding,
  // the prediction prior and cluster membership, latent units^2 (G has unit
  // covariance over the training frames), > 0.
  // Default: docs/decisions/track_mht_search.md.
  double cluster_variance_floor = 0.01;
  // The estimate's pelvis: the modes' weighted mean instead of the heaviest
  // mode's (pose, heading and FrameEstimate::cost stay the heaviest mode's).
  // Default: docs/decisions/track_mht_search.md.
  bool mean_pelvis = true;
  // Initialize puts every mode at a cluster centre, most probable cluster
  // first (Sec. 3.3: "the centers of the clusters as the initial modes"),
  // with the given state's pelvis and heading; false: the first mode at the
  // given state, the others at the centres. Default: the given pose is known.
  bool centre_initial_modes = false;
  // Free slots and re-detections stay in the region of the heaviest mode's
  // training person (MhtTracker::SetClusterPersons): Respawn uses only that
  // person's clusters, and a re-detection whose g is most likely in another
  // person's cluster takes the heaviest mode's predicted g (its pelvis and
  // heading kept). Modes still move between regions by their own search,
  // and the region is the heaviest mode's, whichever person that is. No
  // effect without cluster persons or when every cluster is one person's.
  // Default: docs/decisions/learn_training_persons.md.
  bool person_region = false;
  // The prediction at the walker's own pace, estimated from the estimates so
  // far (track/walker_pace.h): the global dynamics' mean forward speed and
  // the latent flow's step scaled by it. Causal.
  // Default: docs/decisions/track_walker_pace.md.
  WalkerPaceOptions pace;
  // The joint pelvis-depth and pose search along the viewing ray
  // (track/mht_ray_search.h); needs SetCameraCenter. Default:
  // docs/decisions/track_ray_search.md.
  MhtRaySearchOptions ray_search;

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
  // modes at the cluster centres with the same pelvis and heading; with
  // centre_initial_modes, every mode at a centre (equal weights).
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
  // The training person (>= 0) of each latent cluster, one per cluster of
  // the constructor's (TrackingModel::cluster_person), for
  // MhtOptions::person_region; empty: unknown (no region is kept).
  void SetClusterPersons(std::vector<int> person_of_cluster);
  FrameEstimate Predict(std::mt19937_64& rng) override;
  // The walker's pace factor (MhtOptions::pace; 1 when off) and its prior
  // (WalkerPace::SetPrior), which the next Initialize starts from.
  double pace_factor() const { return pace_.factor(); }
  const WalkerPace& pace() const { return pace_; }
  void SetPacePrior(double factor, double weight_s) { pace_.SetPrior(factor, weight_s); }
  // The silhouette placement of the frame the next Update measures
  // (WalkerPace::ObservePlacement; the re-detection gives it).
  void SetPacePlacement(const Eigen::Vector3d& placed_mm) { pace_.ObservePlacement(placed_mm); }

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
  // A prior on the pelvis's distance from a camera centre (beyond the
  // paper): every later Update adds 0.5 ((|pelvis - c| - distance_mm) /
  // sd_mm)^2 to each sample's energy, as the heading prior, until it is
  // replaced or cleared (nullopt). E.g. the silhouette placements' causal
  // fit (track/placement_depth_prior.h).
  void SetDepthPrior(std::optional<DepthPrior> prior);
  // The centre (world, mm) of the camera the next Updates measure with; the
  // ray search (MhtOptions::ray_search) runs only while one is set.
  void SetCameraCenter(std::optional<Eigen::Vector3d> center_mm);

  // The modes, their ids, the heading prior and the walker's pace
  // (MhtTracker::State).
  std::any SaveState() const override;
  void RestoreState(const std::any& state) override;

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
  // The pelvis term of Energies' prediction prior, squared Mahalanobis
  // length of `step_mm` from mode `mode_index`'s prediction
  // (src/track/mht_ray_search.cc).
  double PelvisPriorSquared(int mode_index, const Eigen::Vector3d& step_mm) const;
  // The ray search's seeds (track/mht_ray_search.h), appended to *batch,
  // with the index of the mode each belongs to appended to *owner; none
  // when the search is off or no camera centre is set.
  void AppendRaySeeds(Eigen::MatrixXd* batch, std::vector<int>* owner, std::mt19937_64& rng) const;
  // Appends batch columns first.. (scored `costs`, same indices) to the
  // samples of their modes, owner[k] for column first + k.
  void AddSamples(const Eigen::MatrixXd& batch, const Eigen::VectorXd& costs, Eigen::Index first,
                  const std::vector<int>& owner, std::vector<ModeSamples>* samples) const;
  void LocalSearch(const BatchCost& cost, std::vector<ModeSamples>* samples,
                   std::mt19937_64& rng) const;
  void UpdatePosterior(const std::vector<ModeSamples>& samples);
  void MergeAndPrune();
  void Respawn();
  std::vector<int> MostProbableClusters() const;  // cluster indices, heaviest P(s) first
  // A new mode at `state`: the flow's latent step, the given global motion,
  // no local statistics yet.
  MhtMode NewModeAt(const Eigen::VectorXd& state, const Eigen::VectorXd& motion);
  MhtMode SpawnAt(int cluster, const MhtMode& template_mode);
  FrameEstimate Report(int evaluations, bool measured) const;
  // Starts the pace estimate at `pelvis_mm`, or adds the estimate to it.
  void ResetPace(const Eigen::Vector3d& pelvis_mm);
  void ObservePace(const FrameEstimate& estimate);
  MhtSummary Summary() const;  // the modes; best_mode left 0
  double LatentDistance(const MhtMode& a, const MhtMode& b) const;
  // MhtOptions::person_region applies: it is on and the cluster persons are known.
  bool KeepsPersonRegion() const { return options_.person_region && !cluster_person_.empty(); }

  MhtOptions options_;
  std::vector<LatentCluster> clusters_;
  std::vector<ClusterCache> cache_;
  GlobalDynamics dynamics_;
  WalkerPace pace_;
  GlobalDynamics paced_dynamics_;  // dynamics_ at the walker's pace: the prediction's
  LatentFlow flow_;
  std::vector<int> cluster_person_;  // per cluster; empty: unknown
  int latent_dims_ = 0;
  std::vector<MhtMode> modes_;
  // The state each mode had before the current prediction, for the motion
  // measurement (same order as modes_ during an Update).
  std::vector<Eigen::VectorXd> previous_states_;
  std::vector<int> predicted_clusters_;        // cluster of each predicted mode
  std::vector<Eigen::VectorXd> redetections_;  // for the next Update
  std::optional<HeadingPrior> heading_prior_;
  std::optional<DepthPrior> depth_prior_;
  std::optional<Eigen::Vector3d> camera_center_mm_;
  int next_id_ = 0;

  // What persists from one frame to the next (the rest is an Update's own).
  struct State {
    std::vector<MhtMode> modes;
    std::optional<HeadingPrior> heading_prior;
    int next_id = 0;
    WalkerPace pace;
    GlobalDynamics paced_dynamics;
  };
};

}  // namespace llctrack
