// What the trackers learn from the training motion capture besides the
// latent model: the global dynamics (track/global_dynamics.h) and the
// frame-to-frame spread of every joint angle, which sets the simple particle
// filters' diffusion (paper Sec. 4: the baselines diffuse in the full
// joint-angle space).
//
// Stored as JSON (docs/formats/track.md, "priors.json"): written by
// `llctrack learn` beside the model when the learn step calls
// FitMotionPriors, or by SaveMotionPriors from any program that has the
// training motions.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/mocap/skeleton.h"
#include "llctrack/track/global_dynamics.h"
#include "llctrack/track/latent_flow.h"

namespace llctrack {

struct MotionPriors {
  // Frame interval the priors were fitted at (seconds).
  double frame_interval_s = 1.0 / 30.0;
  GlobalDynamics dynamics;
  // Per component of y: the standard deviation of y_{t+1} - y_t (radians per
  // frame at frame_interval_s) over the training motions.
  Eigen::VectorXd pose_step_sd;
  // The names of y's components (PoseParameterization::ComponentNames), so
  // priors made for another parameterisation are detected.
  std::vector<std::string> component_names;
  // The training walk's steps through the latent space (track/latent_flow.h);
  // empty for priors fitted without a latent model (older model files).
  LatentFlow latent_flow;

  // The priors at another frame interval: the dynamics by their OU
  // conversion; the pose step by linear scaling (joint angles move smoothly,
  // so over short intervals a displacement grows with the interval).
  MotionPriors ForInterval(double frame_interval_s) const;

  nlohmann::json ToJson() const;
  // Throws llctrack::Error "source: problem" on anything missing, mistyped,
  // non-finite or of inconsistent size.
  static MotionPriors FromJson(const nlohmann::json& json, const std::string& source);
};

// Fits the priors on the training motions (each at its own fps, all on
// skeletons `pose` matches) for the given tracking frame interval: frames are
// taken `round(frame_interval_s * fps)` apart from every phase. Throws
// llctrack::Error when a motion does not match `pose` or the motions are too
// short. With `latent`, the latent flow is fitted too, from the pose vectors
// plus `pose_offsets` (one per motion, or empty; FitLatentFlow).
MotionPriors FitMotionPriors(const std::vector<const Motion*>& motions,
                             const PoseParameterization& pose, double frame_interval_s,
                             const LatentModel* latent = nullptr,
                             const std::vector<Eigen::VectorXd>& pose_offsets = {});

// Atomic JSON file; Load throws llctrack::Error naming the path.
void SaveMotionPriors(const std::string& path, const MotionPriors& priors);
MotionPriors LoadMotionPriors(const std::string& path);

// Throws llctrack::Error naming `source` when the priors were made for a pose
// parameterisation with other components.
void CheckPriorsMatch(const MotionPriors& priors, const PoseParameterization& pose,
                      const std::string& source);

}  // namespace llctrack
