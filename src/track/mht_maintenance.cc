// The MHT's maintenance after each update (track/mht.h): merging and
// pruning modes, re-spawning free slots at cluster centres, re-detections in
// place of the lightest modes, and the training persons' regions
// (MhtOptions::person_region).
#include <algorithm>
#include <numeric>

#include "llctrack/track/mht.h"
#include "llctrack/util/error.h"

namespace llctrack {

void MhtTracker::SetClusterPersons(std::vector<int> person_of_cluster) {
  if (!person_of_cluster.empty() && person_of_cluster.size() != clusters_.size()) {
    throw Error("mht: " + std::to_string(person_of_cluster.size()) + " cluster persons for " +
                std::to_string(clusters_.size()) + " latent clusters");
  }
  for (int person : person_of_cluster) {
    if (person < 0) throw Error("mht: a cluster's person must be >= 0");
  }
  cluster_person_ = std::move(person_of_cluster);
}

void MhtTracker::MergeAndPrune() {
  std::vector<int> order(modes_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return modes_[a].weight > modes_[b].weight; });
  const double heaviest = modes_[order[0]].weight;
  std::vector<MhtMode> kept;
  for (int index : order) {
    const MhtMode& mode = modes_[index];
    bool merged = false;
    for (MhtMode& heavier : kept) {
      const double pelvis_gap = (heavier.state.head<3>() - mode.state.head<3>()).norm();
      if (LatentDistance(heavier, mode) < options_.merge_distance &&
          pelvis_gap < options_.merge_pelvis_mm) {
        heavier.weight += mode.weight;  // the heavier mode absorbs the lighter
        merged = true;
        break;
      }
    }
    if (merged) continue;
    if (mode.weight < options_.prune_ratio * heaviest) continue;
    kept.push_back(mode);
  }
  modes_ = std::move(kept);
  const int limit = options_.modes;
  if (static_cast<int>(modes_.size()) > limit) modes_.resize(limit);
  NormalizeWeights();
}

// Free slots go to cluster centres that no mode occupies, most probable
// cluster first; when every cluster is occupied, the centres are reused in
// the same order. Spawns copy the heaviest mode's pelvis, heading and motion.
// With person_region, only the clusters of the heaviest mode's person.
void MhtTracker::Respawn() {
  const int free_slots = options_.modes - static_cast<int>(modes_.size());
  if (free_slots <= 0) return;
  const MhtMode heaviest =
      *std::max_element(modes_.begin(), modes_.end(),
                        [](const MhtMode& a, const MhtMode& b) { return a.weight < b.weight; });
  std::vector<int> by_weight = MostProbableClusters();
  if (KeepsPersonRegion()) {
    const int person = cluster_person_[heaviest.cluster];
    by_weight.erase(std::remove_if(by_weight.begin(), by_weight.end(),
                                   [&](int s) { return cluster_person_[s] != person; }),
                    by_weight.end());
  }
  std::vector<int> candidates;
  for (int s : by_weight) {
    const bool occupied =
        std::any_of(modes_.begin(), modes_.end(), [&](const MhtMode& m) { return m.cluster == s; });
    if (!occupied) candidates.push_back(s);
  }
  for (int s : by_weight) {
    if (std::find(candidates.begin(), candidates.end(), s) == candidates.end())
      candidates.push_back(s);
  }
  const double spawn = options_.spawn_weight / options_.modes;
  for (int k = 0; k < free_slots; ++k) {
    MhtMode mode = SpawnAt(candidates[k % candidates.size()], heaviest);
    mode.weight = spawn;
    modes_.push_back(mode);
  }
  NormalizeWeights();
}

std::vector<int> MhtTracker::MostProbableClusters() const {
  std::vector<int> by_weight(clusters_.size());
  std::iota(by_weight.begin(), by_weight.end(), 0);
  std::stable_sort(by_weight.begin(), by_weight.end(),
                   [&](int a, int b) { return clusters_[a].weight > clusters_[b].weight; });
  return by_weight;
}

void MhtTracker::NormalizeWeights() {
  double total = 0;
  for (const MhtMode& mode : modes_) total += mode.weight;
  for (MhtMode& mode : modes_) mode.weight /= total;
}

void MhtTracker::ApplyRedetections() {
  if (redetections_.empty() || modes_.size() < 2) {
    redetections_.clear();
    return;
  }
  std::vector<int> order(modes_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return modes_[a].weight < modes_[b].weight; });
  const MhtMode heaviest = modes_[order.back()];
  // With person_region, the predicted heaviest mode's person.
  const int person = KeepsPersonRegion() ? cluster_person_[predicted_clusters_[order.back()]] : -1;
  const size_t count = std::min(redetections_.size(), modes_.size() - 1);
  for (size_t k = 0; k < count; ++k) {
    const int m = order[k];
    Eigen::VectorXd state = redetections_[k];
    if (person >= 0 && cluster_person_[MostLikelyCluster(state.tail(latent_dims_))] != person) {
      state.tail(latent_dims_) = heaviest.state.tail(latent_dims_);
    }
    modes_[m] = NewModeAt(state, heaviest.motion);
    modes_[m].weight = options_.spawn_weight / options_.modes;
    previous_states_[m] = state;
    predicted_clusters_[m] = modes_[m].cluster;
  }
  redetections_.clear();
  NormalizeWeights();
}

}  // namespace llctrack
