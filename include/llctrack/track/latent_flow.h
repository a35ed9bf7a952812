// The walk's motion through the LLC latent space, learned from the training
// motion capture: every training pose's latent point g_t (Eq. 6) and its
// step g_{t+1} - g_t over one tracking frame interval.
//
// The MHT's constant-velocity predictor (Algorithm 2) knows a mode's latent
// velocity only after the mode has been measured twice; the flow gives it
// the training motion's step at the mode's latent point from the first frame
// on (from init.json or a re-spawn at a cluster centre), and can be blended
// into every prediction, where the walk's latent loop bends.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

class LatentFlow {
 public:
  LatentFlow() = default;
  // points, steps: d' x N (one training frame per column), same shape.
  LatentFlow(Eigen::MatrixXd points, Eigen::MatrixXd steps);

  bool empty() const { return points_.cols() == 0; }
  int dims() const { return static_cast<int>(points_.rows()); }
  int size() const { return static_cast<int>(points_.cols()); }
  const Eigen::MatrixXd& points() const { return points_; }
  const Eigen::MatrixXd& steps() const { return steps_; }

  // The step at g: the mean of the steps of the `neighbors` training points
  // nearest to g (Euclidean in latent units), each weighted by a Gaussian of
  // its distance with the neighbourhood's median distance as bandwidth.
  // Zero when the flow is empty.
  Eigen::VectorXd StepAt(const Eigen::VectorXd& g, int neighbors = 8) const;

  // The flow at another frame interval: steps scaled linearly (the walk moves
  // smoothly through g over a few frames).
  LatentFlow Scaled(double factor) const;

  nlohmann::json ToJson() const;
  // Throws llctrack::Error "source: latent flow: ..." on a malformed section.
  static LatentFlow FromJson(const nlohmann::json& json, const std::string& source);

 private:
  Eigen::MatrixXd points_;
  Eigen::MatrixXd steps_;
};

// Embeds every frame of the training motions (each on a skeleton `pose`
// matches) and pairs it with the frame `round(frame_interval_s * fps)`
// later, from every phase. Throws llctrack::Error when a motion does not
// match `pose` or is shorter than one interval.
// `pose_offsets`, when not empty, holds one D-vector per motion, added to its
// pose vectors before they are embedded: the offsets the model was learned
// with (learn/person_offsets.h).
LatentFlow FitLatentFlow(const std::vector<const Motion*>& motions,
                         const PoseParameterization& pose, const LatentModel& latent,
                         double frame_interval_s,
                         const std::vector<Eigen::VectorXd>& pose_offsets = {});

}  // namespace llctrack
