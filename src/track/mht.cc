#include "llctrack/track/mht.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "llctrack/track/sampling.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "track/mht_samples.h"

namespace llctrack {

namespace {

constexpr double kTwoPi = 6.283185307179586;
using mht_internal::AppendColumns;
using mht_internal::AppendValues;

}  // namespace

bool MhtOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (modes < 1) return fail("mht: modes must be >= 1");
  if (seeds_per_mode < 1) return fail("mht: seeds_per_mode must be >= 1");
  if (search_rounds < 0) return fail("mht: search_rounds must be >= 0");
  if (search_rounds > 0 && samples_per_round < 1)
    return fail("mht: samples_per_round must be >= 1");
  if (elites < 1) return fail("mht: elites must be >= 1");
  if (!(seed_scale > 0)) return fail("mht: seed_scale must be > 0");
  if (!(search_shrink > 0 && search_shrink <= 1))
    return fail("mht: search_shrink must be in (0, 1]");
  if (!(pelvis_sd_mm >= 0) || !(heading_sd_rad >= 0) || !(dynamics_noise_scale >= 0)) {
    return fail("mht: pelvis_sd_mm, heading_sd_rad and dynamics_noise_scale must be >= 0");
  }
  if (!(temperature > 0) || !std::isfinite(temperature))
    return fail("mht: temperature must be > 0");
  if (!(prior_weight >= 0) || !std::isfinite(prior_weight))
    return fail("mht: prior_weight must be >= 0");
  if (!(velocity_damping >= 0 && velocity_damping <= 1)) {
    return fail("mht: velocity_damping must be in [0, 1]");
  }
  if (!(motion_gain >= 0 && motion_gain <= 1)) return fail("mht: motion_gain must be in [0, 1]");
  if (!(flow_blend >= 0 && flow_blend <= 1)) return fail("mht: flow_blend must be in [0, 1]");
  if (!(merge_distance >= 0) || !(merge_pelvis_mm >= 0)) {
    return fail("mht: merge_distance and merge_pelvis_mm must be >= 0");
  }
  if (!(prune_ratio >= 0 && prune_ratio < 1)) return fail("mht: prune_ratio must be in [0, 1)");
  if (!(spawn_weight > 0 && spawn_weight <= 1)) return fail("mht: spawn_weight must be in (0, 1]");
  if (!(weight_floor >= 0 && weight_floor < 1)) return fail("mht: weight_floor must be in [0, 1)");
  if (!(variance_floor > 0)) return fail("mht: variance_floor must be > 0");
  if (!(cluster_variance_floor > 0) || !std::isfinite(cluster_variance_floor)) {
    return fail("mht: cluster_variance_floor must be > 0");
  }
  return pace.Check(error) && ray_search.Check(error);
}

MhtTracker::MhtTracker(const MhtOptions& options, std::vector<LatentCluster> clusters,
                       GlobalDynamics dynamics, LatentFlow flow)
    : options_(options),
      clusters_(std::move(clusters)),
      dynamics_(std::move(dynamics)),
      flow_(std::move(flow)) {
  std::string error;
  if (!options_.Check(&error)) throw Error(error);
  pace_ = WalkerPace(options_.pace, dynamics_);
  paced_dynamics_ = dynamics_;
  if (clusters_.empty()) throw Error("mht: the latent model has no clusters");
  latent_dims_ = static_cast<int>(clusters_[0].mean.size());
  if (latent_dims_ < 1) throw Error("mht: latent clusters have no dimensions");
  if (!flow_.empty() && flow_.dims() != latent_dims_) {
    throw Error("mht: the latent flow has " + std::to_string(flow_.dims()) +
                " dimensions, the latent clusters " + std::to_string(latent_dims_));
  }
  for (size_t s = 0; s < clusters_.size(); ++s) {
    const LatentCluster& c = clusters_[s];
    if (c.mean.size() != latent_dims_ || c.covariance.rows() != latent_dims_ ||
        c.covariance.cols() != latent_dims_ || !c.mean.allFinite() || !c.covariance.allFinite() ||
        !(c.weight > 0)) {
      throw Error("mht: latent cluster " + std::to_string(s) +
                  " is malformed (dims, finite values, weight > 0)");
    }
    Eigen::LLT<Eigen::MatrixXd> llt(c.covariance);
    if (llt.info() != Eigen::Success) {
      throw Error("mht: latent cluster " + std::to_string(s) +
                  " covariance is not positive definite");
    }
    // The seeds' (and the prediction prior's) covariance: the cluster's, its
    // eigenvalues raised to cluster_variance_floor (see MhtOptions).
    ClusterCache cache;
    cache.lower_factor = FlooredCholesky(c.covariance, options_.cluster_variance_floor);
    const Eigen::MatrixXd floored = cache.lower_factor * cache.lower_factor.transpose();
    cache.inverse = floored.llt().solve(Eigen::MatrixXd::Identity(latent_dims_, latent_dims_));
    const double log_det = 2.0 * cache.lower_factor.diagonal().array().log().sum();
    cache.log_normaliser = std::log(c.weight) - 0.5 * (log_det + latent_dims_ * std::log(kTwoPi));
    cache_.push_back(cache);
  }
}

void MhtTracker::SetHeadingPrior(std::optional<HeadingPrior> prior) {
  if (prior) {
    LLCTRACK_CHECK(prior->sd_rad > 0 && std::isfinite(prior->sd_rad) &&
                   std::isfinite(prior->heading_rad));
  }
  heading_prior_ = prior;
}

void MhtTracker::SetDepthPrior(std::optional<DepthPrior> prior) {
  if (prior) {
    LLCTRACK_CHECK(prior->sd_mm > 0 && std::isfinite(prior->sd_mm) &&
                   std::isfinite(prior->distance_mm) && prior->camera_center_mm.allFinite());
  }
  depth_prior_ = prior;
}

void MhtTracker::SetCameraCenter(std::optional<Eigen::Vector3d> center_mm) {
  if (center_mm) {
    LLCTRACK_CHECK(center_mm->allFinite());
  }
  camera_center_mm_ = center_mm;
}

int MhtTracker::MostLikelyCluster(const Eigen::VectorXd& g) const {
  int best = 0;
  double best_log = -std::numeric_limits<double>::infinity();
  for (size_t s = 0; s < clusters_.size(); ++s) {
    const Eigen::VectorXd d = g - clusters_[s].mean;
    const double log_density = cache_[s].log_normaliser - 0.5 * d.dot(cache_[s].inverse * d);
    if (log_density > best_log) {
      best_log = log_density;
      best = static_cast<int>(s);
    }
  }
  return best;
}

MhtMode MhtTracker::NewModeAt(const Eigen::VectorXd& state, const Eigen::VectorXd& motion) {
  LLCTRACK_CHECK(state.size() == StateDims(latent_dims_) && state.allFinite());
  MhtMode mode;
  mode.id = next_id_++;
  mode.state = state;
  mode.cluster = MostLikelyCluster(state.tail(latent_dims_));
  mode.latent_velocity = flow_.StepAt(state.tail(latent_dims_));
  mode.motion = motion;
  mode.local_mean = state;
  mode.local_covariance = Eigen::MatrixXd::Zero(state.size(), state.size());
  return mode;
}

MhtMode MhtTracker::SpawnAt(int cluster, const MhtMode& template_mode) {
  Eigen::VectorXd state = template_mode.state;
  state.tail(latent_dims_) = clusters_[cluster].mean;
  MhtMode mode = NewModeAt(state, template_mode.motion);
  mode.cluster = cluster;
  return mode;
}

void MhtTracker::ResetPace(const Eigen::Vector3d& pelvis_mm) {
  pace_.Reset(pelvis_mm);
  paced_dynamics_ = pace_.enabled() ? pace_.Paced(dynamics_) : dynamics_;
}

void MhtTracker::ObservePace(const FrameEstimate& estimate) {
  if (!pace_.enabled()) return;
  pace_.Observe(estimate.state.segment<3>(kStatePelvisRow), estimate.state[kStateHeadingRow]);
  paced_dynamics_ = pace_.Paced(dynamics_);
}

void MhtTracker::Initialize(const Eigen::VectorXd& state, std::mt19937_64& rng) {
  if (!options_.centre_initial_modes) {
    InitializeModes({state});
    return;
  }
  LLCTRACK_CHECK(state.size() == StateDims(latent_dims_) && state.allFinite());
  modes_.clear();
  next_id_ = 0;
  ResetPace(state.segment<3>(kStatePelvisRow));
  MhtMode at_state;  // only its pelvis, heading and motion are used
  at_state.state = state;
  at_state.motion = paced_dynamics_.MeanMotion();
  modes_.push_back(SpawnAt(MostProbableClusters().front(), at_state));
  modes_.front().weight = 1.0;
  Respawn();
  for (MhtMode& mode : modes_) mode.weight = 1.0 / modes_.size();
}

void MhtTracker::InitializeModes(const std::vector<Eigen::VectorXd>& states) {
  LLCTRACK_CHECK(!states.empty());
  modes_.clear();
  next_id_ = 0;
  ResetPace(states.front().segment<3>(kStatePelvisRow));
  const int count = std::min<int>(options_.modes, static_cast<int>(states.size()));
  for (int k = 0; k < count; ++k) {
    MhtMode mode = NewModeAt(states[k], paced_dynamics_.MeanMotion());
    mode.weight = 1.0 / count;
    modes_.push_back(mode);
  }
  Respawn();
}

void MhtTracker::PredictModes(std::mt19937_64& rng) {
  previous_states_.clear();
  predicted_clusters_.clear();
  for (MhtMode& mode : modes_) {
    previous_states_.push_back(mode.state);
    // Algorithm 2, Prediction: the constant-velocity predictor in latent
    // space (blended with the training walk's flow, see MhtOptions) ...
    mode.state.tail(latent_dims_) += PredictedLatentStep(mode);
    // ... and the global dynamics' mean step for pelvis and heading.
    Eigen::MatrixXd state = mode.state;
    Eigen::MatrixXd motion = mode.motion;
    paced_dynamics_.Propagate(0.0, rng, &state, &motion);  // noise 0: draws nothing
    mode.state = state.col(0);
    mode.motion = motion.col(0);
    predicted_clusters_.push_back(MostLikelyCluster(mode.state.tail(latent_dims_)));
  }
}

Eigen::VectorXd MhtTracker::PredictedLatentStep(const MhtMode& mode) const {
  if (flow_.empty() || options_.flow_blend == 0) return mode.latent_velocity;
  Eigen::VectorXd flow_step = flow_.StepAt(mode.state.tail(latent_dims_));
  if (pace_.enabled()) flow_step *= pace_.latent_factor();
  return (1.0 - options_.flow_blend) * mode.latent_velocity + options_.flow_blend * flow_step;
}

// `count` hypotheses around `center`: g from the mode's cluster covariance
// scaled by `scale` x seed_scale; pelvis/heading either freshly sampled from
// the global dynamics (seeds) or perturbed around the center (search).
Eigen::MatrixXd MhtTracker::SampleAround(int mode_index, const Eigen::VectorXd& center,
                                         double scale, int count, bool sample_dynamics,
                                         std::mt19937_64& rng) const {
  const int cluster = MostLikelyCluster(center.tail(latent_dims_));
  Eigen::MatrixXd states(center.size(), count);
  states.colwise() = center;
  states.bottomRows(latent_dims_) =
      SampleGaussian(center.tail(latent_dims_), cache_[cluster].lower_factor,
                     scale * options_.seed_scale, count, rng);
  if (sample_dynamics) {
    // Algorithm 2 step 1 with Sec. 4's global model: pelvis and heading are
    // sampled jointly with g, from the dynamics, starting at the previous state.
    Eigen::MatrixXd global(center.size(), count);
    global.colwise() = previous_states_[mode_index];
    Eigen::MatrixXd motion(GlobalDynamics::kMotionDims, count);
    motion.colwise() = modes_[mode_index].motion;
    paced_dynamics_.Propagate(options_.dynamics_noise_scale, rng, &global, &motion);
    states.topRows(kStateGlobalDims) = global.topRows(kStateGlobalDims);
  }
  Eigen::VectorXd sd = Eigen::VectorXd::Zero(center.size());
  sd.segment<3>(kStatePelvisRow).setConstant(scale * options_.pelvis_sd_mm);
  sd[kStateHeadingRow] = scale * options_.heading_sd_rad;
  AddGaussianNoise(sd, rng, &states);
  return states;
}

// Eq. (11) per sample: -log[p(z | X) p(X | Z_{t-1})] up to a constant, i.e.
// cost / temperature plus prior_weight x half the squared Mahalanobis
// distance from the mode's prediction under the seed distribution (pelvis
// pelvis_sd_mm, heading heading_sd_rad, g seed_scale^2 x its cluster's
// covariance). Without the prior term a local search that wanders off the
// prediction would be judged by the likelihood alone, and ambiguous
// directions (monocular depth) would drift. A heading prior's term
// (SetHeadingPrior) is added whatever prior_weight says.
Eigen::VectorXd MhtTracker::Energies(int mode_index, const Eigen::MatrixXd& states,
                                     const Eigen::VectorXd& costs) const {
  const MhtMode& mode = modes_[mode_index];
  const ClusterCache& cluster = cache_[predicted_clusters_[mode_index]];
  Eigen::VectorXd energies = costs / options_.temperature;
  if (heading_prior_) {
    const double inverse_variance = 1.0 / (heading_prior_->sd_rad * heading_prior_->sd_rad);
    for (Eigen::Index k = 0; k < states.cols(); ++k) {
      const double off = WrapAngle(states(kStateHeadingRow, k) - heading_prior_->heading_rad);
      energies[k] += 0.5 * off * off * inverse_variance;
    }
  }
  if (depth_prior_) {
    const double inverse_variance = 1.0 / (depth_prior_->sd_mm * depth_prior_->sd_mm);
    for (Eigen::Index k = 0; k < states.cols(); ++k) {
      const double off =
          (states.col(k).segment<3>(kStatePelvisRow) - depth_prior_->camera_center_mm).norm() -
          depth_prior_->distance_mm;
      energies[k] += 0.5 * off * off * inverse_variance;
    }
  }
  if (options_.prior_weight == 0) return energies;
  const double heading_var = std::max(options_.heading_sd_rad * options_.heading_sd_rad, 1e-12);
  const double latent_scale = 1.0 / (options_.seed_scale * options_.seed_scale);
  for (Eigen::Index k = 0; k < states.cols(); ++k) {
    const Eigen::VectorXd d = states.col(k) - mode.state;
    const Eigen::VectorXd dg = d.tail(latent_dims_);
    const double squared = PelvisPriorSquared(mode_index, d.head<3>()) +
                           d[kStateHeadingRow] * d[kStateHeadingRow] / heading_var +
                           latent_scale * dg.dot(cluster.inverse * dg);
    energies[k] += options_.prior_weight * 0.5 * squared;
  }
  return energies;
}

void MhtTracker::LocalSearch(const BatchCost& cost, std::vector<ModeSamples>* samples,
                             std::mt19937_64& rng) const {
  const int num_modes = static_cast<int>(modes_.size());
  double scale = 1.0;
  for (int round = 0; round < options_.search_rounds; ++round) {
    scale *= options_.search_shrink;
    // One batch holds every mode's proposals of this round.
    Eigen::MatrixXd batch(StateDims(latent_dims_), 0);
    std::vector<int> owner;
    for (int m = 0; m < num_modes; ++m) {
      const ModeSamples& s = (*samples)[m];
      const std::vector<int> elites = LowestCostIndices(s.energies, options_.elites);
      for (size_t e = 0; e < elites.size(); ++e) {
        // Proposals split evenly over the elites, the best taking the remainder.
        const int share =
            options_.samples_per_round / static_cast<int>(elites.size()) +
            (e == 0 ? options_.samples_per_round % static_cast<int>(elites.size()) : 0);
        if (share == 0) continue;
        AppendColumns(SampleAround(m, s.states.col(elites[e]), scale, share, false, rng), &batch);
        owner.insert(owner.end(), share, m);
      }
    }
    AddSamples(batch, EvaluateBatch(cost, batch), 0, owner, samples);
  }
}

void MhtTracker::AddSamples(const Eigen::MatrixXd& batch, const Eigen::VectorXd& costs,
                            Eigen::Index first, const std::vector<int>& owner,
                            std::vector<ModeSamples>* samples) const {
  for (size_t k = 0; k < owner.size(); ++k) {
    ModeSamples& s = (*samples)[owner[k]];
    const Eigen::Index column = first + static_cast<Eigen::Index>(k);
    AppendColumns(batch.col(column), &s.states);
    AppendValues(costs.segment(column, 1), &s.costs);
    AppendValues(Energies(owner[k], batch.col(column), costs.segment(column, 1)), &s.energies);
  }
}

// Algorithm 2, step 3 and the posterior (Eq. 11): each mode moves to its
// best sample (the local maximum), its local statistics are the moments of
// its samples weighted by likelihood, and its weight is the prior weight
// times the likelihood at the maximum.
void MhtTracker::UpdatePosterior(const std::vector<ModeSamples>& samples) {
  const int num_modes = static_cast<int>(modes_.size());
  Eigen::VectorXd log_weights(num_modes);
  const double uniform = 1.0 / num_modes;
  for (int m = 0; m < num_modes; ++m) {
    MhtMode& mode = modes_[m];
    const ModeSamples& s = samples[m];
    const int best = LowestCostIndices(s.energies, 1)[0];
    const Eigen::VectorXd posterior_weights = NormalizeLogWeights(-s.energies);
    const WeightedMoments moments =
        ComputeWeightedMoments(s.states, posterior_weights, options_.variance_floor);
    const Eigen::VectorXd maximum = s.states.col(best);

    const Eigen::VectorXd& before = previous_states_[m];
    mode.latent_velocity =
        options_.velocity_damping * (maximum.tail(latent_dims_) - before.tail(latent_dims_));
    mode.motion = options_.motion_gain * dynamics_.MeasureMotion(before, maximum) +
                  (1.0 - options_.motion_gain) * mode.motion;
    mode.state = maximum;
    mode.cost = s.costs[best];
    mode.evaluated = std::isfinite(mode.cost);
    if (!mode.evaluated) mode.cost = 0;
    mode.cluster = MostLikelyCluster(maximum.tail(latent_dims_));
    mode.local_mean = moments.mean;
    mode.local_covariance = moments.covariance;

    const double prior =
        (1.0 - options_.weight_floor) * mode.weight + options_.weight_floor * uniform;
    log_weights[m] = std::log(prior) - s.energies[best];
  }
  const Eigen::VectorXd posterior = NormalizeLogWeights(log_weights);
  for (int m = 0; m < num_modes; ++m) modes_[m].weight = posterior[m];
}

double MhtTracker::LatentDistance(const MhtMode& a, const MhtMode& b) const {
  const Eigen::VectorXd d = a.state.tail(latent_dims_) - b.state.tail(latent_dims_);
  return std::sqrt(std::max(0.0, d.dot(cache_[a.cluster].inverse * d)));
}

FrameEstimate MhtTracker::Update(const BatchCost& cost, std::mt19937_64& rng) {
  LLCTRACK_CHECK(!modes_.empty()) << "Initialize() first";
  PredictModes(rng);
  ApplyRedetections();
  // Algorithm 2, step 1: the seeds of every mode (its predicted state first)
  // form one batch.
  const int num_modes = static_cast<int>(modes_.size());
  Eigen::MatrixXd batch(StateDims(latent_dims_), 0);
  for (int m = 0; m < num_modes; ++m) {
    AppendColumns(modes_[m].state, &batch);
    if (options_.seeds_per_mode > 1) {
      AppendColumns(SampleAround(m, modes_[m].state, 1.0, options_.seeds_per_mode - 1, true, rng),
                    &batch);
    }
  }
  const Eigen::Index ray_first = batch.cols();
  std::vector<int> ray_owner;  // the ray search's seeds, after every mode's own
  AppendRaySeeds(&batch, &ray_owner, rng);
  const Eigen::VectorXd costs = EvaluateBatch(cost, batch);
  std::vector<ModeSamples> samples(num_modes);
  for (int m = 0; m < num_modes; ++m) {
    const Eigen::Index first = static_cast<Eigen::Index>(m) * options_.seeds_per_mode;
    samples[m].states = batch.middleCols(first, options_.seeds_per_mode);
    samples[m].costs = costs.segment(first, options_.seeds_per_mode);
    samples[m].energies = Energies(m, samples[m].states, samples[m].costs);
  }
  AddSamples(batch, costs, ray_first, ray_owner, &samples);
  LocalSearch(cost, &samples, rng);  // step 2
  UpdatePosterior(samples);          // step 3 and Eq. (11)
  int evaluations = 0;
  for (const ModeSamples& s : samples) evaluations += static_cast<int>(s.costs.size());
  FrameEstimate estimate = Report(evaluations, true);
  ObservePace(estimate);
  MergeAndPrune();
  Respawn();
  return estimate;
}

std::any MhtTracker::SaveState() const {
  LLCTRACK_CHECK(redetections_.empty()) << "between two frames only";
  return State{modes_, heading_prior_, next_id_, pace_, paced_dynamics_};
}

void MhtTracker::RestoreState(const std::any& state) {
  const State* saved = std::any_cast<State>(&state);
  LLCTRACK_CHECK(saved != nullptr && !saved->modes.empty()) << "not an MHT's saved state";
  modes_ = saved->modes;
  heading_prior_ = saved->heading_prior;
  next_id_ = saved->next_id;
  pace_ = saved->pace;
  paced_dynamics_ = saved->paced_dynamics;
  redetections_.clear();
}

FrameEstimate MhtTracker::Predict(std::mt19937_64& rng) {
  LLCTRACK_CHECK(!modes_.empty()) << "Initialize() first";
  PredictModes(rng);
  for (MhtMode& mode : modes_) {
    mode.cluster = MostLikelyCluster(mode.state.tail(latent_dims_));
    mode.evaluated = false;
  }
  FrameEstimate estimate = Report(0, false);
  ObservePace(estimate);
  return estimate;
}

FrameEstimate MhtTracker::Report(int evaluations, bool measured) const {
  const auto heaviest =
      std::max_element(modes_.begin(), modes_.end(),
                       [](const MhtMode& a, const MhtMode& b) { return a.weight < b.weight; });
  FrameEstimate estimate;
  estimate.state = heaviest->state;
  if (options_.mean_pelvis) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const MhtMode& mode : modes_) mean += mode.weight * mode.state.head<3>();
    estimate.state.head<3>() = mean;
  }
  estimate.cost = measured && heaviest->evaluated ? heaviest->cost : 0;
  estimate.evaluations = evaluations;
  estimate.measured = measured;
  MhtSummary summary = Summary();
  summary.best_mode = heaviest->id;
  if (!measured) summary.depth_prior_mm.reset();  // no energies on a predicted frame
  estimate.summary = std::move(summary);
  return estimate;
}

// The modes as track.json reports them (track/tracker_summary.h).
MhtSummary MhtTracker::Summary() const {
  MhtSummary summary;
  for (const MhtMode& mode : modes_) {
    MhtModeSummary m;
    m.id = mode.id;
    m.cluster = mode.cluster;
    m.weight = mode.weight;
    if (mode.evaluated) m.cost = mode.cost;
    m.latent = mode.state.tail(latent_dims_);
    m.pelvis_mm = mode.state.head<3>();
    m.heading_rad = mode.state[kStateHeadingRow];
    summary.modes.push_back(std::move(m));
  }
  if (pace_.uses_placements()) {
    summary.pace_factor = pace_.factor();
    summary.pace_from_placement = pace_.measured_from_placement();
  }
  if (depth_prior_) {
    summary.depth_prior_mm = Eigen::Vector2d(depth_prior_->distance_mm, depth_prior_->sd_mm);
  }
  return summary;
}

}  // namespace llctrack
