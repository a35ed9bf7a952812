// Linear dynamics of the global translation and heading, learned from motion
// capture. The paper (Sec. 4): "the global translation was modeled
// separately by simple linear dynamics learned from motion capture data".
//
// Model. The hidden motion of a hypothesis is its velocity expressed in the
// walker's heading frame (the world frame turned by Ry(heading)), plus the
// heading rate:
//   m = (v_x, v_y, v_z  [mm/s],  w  [rad/s])
// Each component is a first-order autoregression about a mean (a discrete
// Ornstein-Uhlenbeck process), fitted by least squares:
//   m_{t+1} - mean = a (m_t - mean) + e,   e ~ N(0, noise_sd^2)
// Only the forward speed's mean is fitted (forward: the horizontal axis with
// the larger mean speed); the lateral, vertical and turning means are zero
// by construction (flat ground, left-right symmetry).
// In the heading frame a walker's velocity is nearly constant (forward speed,
// a little vertical bounce), which is why the model lives there and not in
// the world frame. Integration over one frame interval dt:
//   heading_{t+1} = heading_t + w_{t+1} dt
//   P_{t+1}       = P_t + Ry(heading_mid) v_{t+1} dt,  heading_mid = mean of the two headings
// The fit measures m with the same midpoint rule, so fit and prediction agree.
//
// Frame intervals. The fit uses mocap frames `stride` apart so that dt is
// close to the tracking interval; ForInterval() converts to another interval
// exactly for an OU process: a' = a^(dt'/dt), with the stationary variance
// noise_sd^2 / (1 - a^2) kept.
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"

namespace llctrack {

// One autoregressive component: x_{t+1} - mean = coefficient (x_t - mean) + e.
struct Ar1Component {
  double mean = 0;
  double coefficient = 0;  // a, in [0, 1)
  double noise_sd = 0;     // sd of e, >= 0

  double StationarySd() const;
};

class GlobalDynamics {
 public:
  static constexpr int kMotionDims = 4;  // v_x, v_y, v_z (mm/s), w (rad/s)

  GlobalDynamics() = default;
  GlobalDynamics(std::array<Ar1Component, kMotionDims> components, double frame_interval_s);

  const std::array<Ar1Component, kMotionDims>& components() const { return components_; }
  double frame_interval_s() const { return frame_interval_s_; }

  // The same process at another frame interval (OU conversion, see above).
  GlobalDynamics ForInterval(double frame_interval_s) const;

  // The stationary mean motion (4-vector), e.g. for a walker's first frame.
  Eigen::VectorXd MeanMotion() const;
  // Per-component noise sd of one step (4-vector).
  Eigen::VectorXd NoiseSd() const;

  // Advances every column one frame: motion (4 x N) by the AR(1) model with
  // the noise multiplied by `noise_scale` (0: the mean prediction), then the
  // pelvis and heading rows of *states by the integration rule above.
  void Propagate(double noise_scale, std::mt19937_64& rng, Eigen::MatrixXd* states,
                 Eigen::MatrixXd* motion) const;

  // Only the integration step: moves the pelvis/heading rows of *states by
  // the given motion (4 x N), without touching the motion.
  void Integrate(const Eigen::MatrixXd& motion, Eigen::MatrixXd* states) const;

  // The motion that carries state `from` to state `to` in one frame (the
  // inverse of Integrate), 4-vector.
  Eigen::VectorXd MeasureMotion(const Eigen::VectorXd& from, const Eigen::VectorXd& to) const;

  // The heading (radians, in [-pi, pi]) at which the mean motion's
  // horizontal velocity points along the horizontal part of `displacement`
  // (world mm): a walker faces where it walks. With no mean horizontal
  // velocity, the displacement's own yaw.
  double HeadingAlong(const Eigen::Vector3d& displacement) const;

  // {"frame_interval_s": .., "components": [{"name": "v_x", "mean": .., "coefficient": ..,
  //  "noise_sd": ..}, ...]} (docs/formats/track.md). FromJson throws llctrack::Error
  // "source: problem" on anything missing, non-finite or out of range.
  nlohmann::json ToJson() const;
  static GlobalDynamics FromJson(const nlohmann::json& json, const std::string& source);

 private:
  std::array<Ar1Component, kMotionDims> components_{};
  double frame_interval_s_ = 1.0 / 30.0;
};

// Heading-frame motion between consecutive states: 4 x (N-1) for a sequence
// of N pose states `stride` mocap frames apart (dt = stride / fps).
Eigen::MatrixXd MeasureMotionSequence(const std::vector<PoseState>& states, double dt);

// Fits the AR(1) components by least squares on every sequence (each a
// motion's pose states at `mocap_fps`), using frames `stride` apart, stride =
// max(1, round(frame_interval_s * mocap_fps)), from every starting phase so no
// frame is wasted. The coefficient is clamped to [0, 0.999] and the noise sd
// floored (1 mm/s, 0.001 rad/s) so the model always predicts and diffuses.
// Throws llctrack::Error when there are fewer than 3 usable steps.
GlobalDynamics FitGlobalDynamics(const std::vector<std::vector<PoseState>>& sequences,
                                 double mocap_fps, double frame_interval_s);

// The component-wise mean of several dynamics (each component's mean,
// coefficient and noise sd averaged, every input weighted alike), at the
// first one's frame interval; the others are converted to it first. At least
// one input (CHECK).
GlobalDynamics AverageGlobalDynamics(const std::vector<GlobalDynamics>& dynamics);

// Ry(heading): rotation about world +Y.
Eigen::Matrix3d HeadingRotation(double heading_rad);

}  // namespace llctrack
