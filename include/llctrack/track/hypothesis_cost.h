// The cost of a batch of tracker states on one video frame: the BatchCost the
// trackers call (track/tracker.h). Per batch: decode the pose coordinates to
// joint angles (track/pose_decoder.h), pose the body model into cylinders
// (body/body_model.h, batched), and score every geometry against the frame's
// Observation with the likelihood engine (likelihood/likelihood.h, batched).
// The cost is the likelihood's CostTerms::total (pixels), which the paper
// takes as proportional to the negative log-likelihood (Sec. 3.3).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/likelihood/likelihood.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/pose_decoder.h"
#include "llctrack/track/tracker.h"

namespace llctrack {

// The person-box term (`track --person-box`): a frame whose Observation
// carries the followed person's box (Observation::person_box_px) adds, per
// hypothesis, weight x max(0, e - 1)^2 to its cost, e the pelvis's
// normalised offset from the box's centre, sqrt((dx / (half_width h))^2 +
// (dy / (half_height h))^2), dx, dy the projected pelvis minus the box's
// centre and h the box's height (likelihood pixels). Inside that ellipse the
// likelihood alone decides; outside, the term pulls the pelvis back onto the
// person the follower holds (with ground contact, the pelvis's image point
// fixes its depth along the ray). Defaults:
// docs/decisions/track_person_box_term.md.
struct PersonBoxTermOptions {
  // Cost units (likelihood pixels, as CostTerms::total) at e = 2, >= 0; 0
  // turns the term off.
  double weight = 2.0;
  // The dead zone's semi-axes, in box heights, > 0.
  double half_width = 0.08;
  double half_height = 0.15;

  bool Check(std::string* error) const;
  // The term for a pelvis at `pelvis_px` and a box `box_px` (same pixels).
  double Cost(const Eigen::Vector2d& pelvis_px, const cv::Rect2d& box_px) const;
};

class HypothesisCost {
 public:
  // All three must outlive this object. The decoder's pose dims must equal
  // the body's pose parameterisation's (checked).
  HypothesisCost(const BodyModel& body, const PoseDecoder& decoder, Likelihood* likelihood);

  int state_dims() const { return StateDims(decoder_.coordinate_dims()); }

  // Ground contact: from now on every decoded pose is lifted or lowered so
  // that the lowest point of its cylinders lies at `ground_y_mm` (world +Y
  // up); the state's pelvis height is then ignored. A walker always has a
  // foot on the ground; a monocular likelihood barely sees height
  // (docs/decisions/track_ground_contact.md).
  void SetGround(double ground_y_mm) { ground_y_mm_ = ground_y_mm; }
  // The person-box term's options (off until set; their Check() must pass).
  void SetPersonBoxTerm(const PersonBoxTermOptions& options) { person_box_ = options; }
  void ClearGround() { ground_y_mm_.reset(); }  // no ground contact
  const std::optional<double>& ground_y_mm() const { return ground_y_mm_; }
  // The lowest point of a posed body (world Y, mm): each cylinder's cap
  // circles' lowest points.
  static double LowestPoint(const BodyGeometry& geometry);

  // Tracker states ((4 + k) x N) -> pose states (pelvis, heading, y), and
  // their posed bodies when `geometries` is not null; with ground contact.
  void Pose(const Eigen::MatrixXd& states, std::vector<PoseState>* poses,
            std::vector<BodyGeometry>* geometries) const;
  std::vector<PoseState> ToPoseStates(const Eigen::MatrixXd& states) const;
  PoseState ToPoseState(const Eigen::VectorXd& state) const;
  // The tracker state of a known pose (Encode of its y).
  Eigen::VectorXd ToTrackerState(const PoseState& pose) const;

  // Costs of a batch on `observation` (N values, finite): the likelihood's
  // total, plus the person-box term when the observation has a box.
  Eigen::VectorXd Evaluate(const Observation& observation, const Eigen::MatrixXd& states);
  // A BatchCost bound to `observation` (which must outlive it).
  BatchCost For(const Observation& observation);

  // Hypotheses scored so far.
  long long evaluations() const { return evaluations_; }

 private:
  const BodyModel& body_;
  const PoseDecoder& decoder_;
  Likelihood* likelihood_;
  long long evaluations_ = 0;
  std::optional<double> ground_y_mm_;
  PersonBoxTermOptions person_box_{0.0};
  // Reused between batches (the trackers call from one thread).
  std::vector<PoseState> poses_;
  std::vector<BodyGeometry> geometries_;
  std::vector<CostTerms> terms_;
};

}  // namespace llctrack
