// The one interface every tracking method implements (MHT, PF, APF,
// GPLVM-PF), and the state vector they all share.
//
// Tracker state (the paper's X_t = (P_t, g_t), Sec. 3.3, plus the heading):
//   row 0..2  pelvis position P_t, world mm (Y up)
//   row 3     heading, radians: yaw about world +Y (body/pose_vector.h);
//             never wrapped, so it is continuous along a track
//   row 4..   the pose: a latent point g_t for the latent-space methods
//             (MHT: the LLC space; GPLVM-PF: the GPLVM space), or the full
//             joint angles y (radians) for the plain particle filters.
// Batches hold one hypothesis per column: (4 + pose_dim) x N.
//
// Trackers never score one hypothesis at a time: every step hands whole
// batches to a BatchCost, which maps a batch of states to one cost per column
// (lower is better, proportional to the negative log-likelihood; see
// track/sampling.h for the cost -> likelihood rule). Decoding the pose part
// (latent -> joint angles), posing the body and rendering are the cost's
// business, so the trackers can be tested on toy costs with a known optimum.
#pragma once

#include <Eigen/Core>
#include <any>
#include <functional>
#include <random>
#include <string>

#include "llctrack/track/tracker_summary.h"

namespace llctrack {

inline constexpr int kStatePelvisRow = 0;   // 3 rows, mm
inline constexpr int kStateHeadingRow = 3;  // 1 row, radians
inline constexpr int kStatePoseRow = 4;     // first pose row
inline constexpr int kStateGlobalDims = 4;  // pelvis + heading
inline int StateDims(int pose_dims) { return kStateGlobalDims + pose_dims; }

// Costs of a batch of states ((4 + pose_dim) x N) -> N costs. May run in
// parallel internally, but must be a deterministic function of its input.
using BatchCost = std::function<Eigen::VectorXd(const Eigen::MatrixXd& states)>;

// Calls `cost` and checks that it returned one value per column; a NaN (a
// broken hypothesis) becomes +infinity, i.e. impossible, so it can never
// poison the weights. Every tracker scores through this.
Eigen::VectorXd EvaluateBatch(const BatchCost& cost, const Eigen::MatrixXd& states);

// What a tracker reports for one frame.
struct FrameEstimate {
  Eigen::VectorXd state;   // the estimate, laid out as above
  double cost = 0;         // cost of `state` (0 when no measurement was used)
  int evaluations = 0;     // hypotheses scored this frame
  bool measured = true;    // false when only predicted (person absent)
  TrackerSummary summary;  // the posterior: modes / particle statistics
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  // "mht", "pf", "apf", "gplvm-pf".
  virtual std::string method() const = 0;
  virtual int pose_dims() const = 0;

  // Starts from a known state (e.g. init.json's frame-0 pose), state dims
  // StateDims(pose_dims()). Must be called before the first Update.
  virtual void Initialize(const Eigen::VectorXd& state, std::mt19937_64& rng) = 0;

  // One frame with a measurement: predict, score batches with `cost`, update.
  virtual FrameEstimate Update(const BatchCost& cost, std::mt19937_64& rng) = 0;

  // One frame without a measurement (the person is absent): the prediction
  // only; the posterior is held, not updated.
  virtual FrameEstimate Predict(std::mt19937_64& rng) = 0;

  // The tracker's state between two frames (after Initialize, Update or
  // Predict), for RestoreState on a tracker built with the same options and
  // model: the frames after it are then tracked as they would have been
  // from that point. Empty: the method does not save its state.
  virtual std::any SaveState() const { return {}; }
  // A state of SaveState (of a tracker of this method); the tracker then
  // counts as initialised.
  virtual void RestoreState(const std::any& state);
};

}  // namespace llctrack
