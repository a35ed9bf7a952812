// What tracking a video produces, typed: one FrameResult per frame and the
// run's records (initialisation, subject calibration, smoothing, heading
// guide). track/track_writer.h turns it into track.json, markers.csv and
// poses.bvh (docs/formats/track.md).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/body/markers.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/track/auto_camera.h"
#include "llctrack/track/auto_init.h"
#include "llctrack/track/body_estimation.h"
#include "llctrack/track/heading_guide.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/online_trajectory_filter.h"
#include "llctrack/track/person_follower.h"
#include "llctrack/track/person_region.h"
#include "llctrack/track/pose_smoother.h"
#include "llctrack/track/subject_calibration.h"
#include "llctrack/track/tracker_summary.h"
#include "llctrack/track/trajectory_smoother.h"

namespace llctrack {

struct FrameResult {
  int frame = 0;               // 0-based frame number in the video (from the start frame on)
  bool person_absent = false;  // (nearly) empty silhouette: predicted, not measured
  // Silhouette over (almost) the whole image: a lighting change or a moved
  // camera, not a person; predicted, not measured.
  bool foreground_everywhere = false;
  // The frame's silhouette measured the person: neither absent nor the
  // whole image.
  bool Measured() const { return !person_absent && !foreground_everywhere; }
  bool initial = false;  // the initial pose reported as this frame's estimate, no tracker step
  PoseState pose;        // the estimate; its pelvis smoothed when the trajectory was
  Eigen::Vector3d tracked_pelvis_mm = Eigen::Vector3d::Zero();  // the tracker's own, world mm
  Markers markers;            // the 15 markers of `pose`, world mm
  double cost = 0;            // likelihood cost of the estimate (0 when not measured)
  int evaluations = 0;        // hypotheses scored on this frame
  double ms = 0;              // tracker step (prediction, scoring, update), milliseconds
  double observation_ms = 0;  // silhouette + observation, milliseconds
  // Set by the pipeline: tracked in a heading-guided pass, with this frame's
  // guide heading (radians) when the guide covers it.
  bool guided = false;
  std::optional<double> guide_heading_rad;
  TrackerSummary summary;  // the tracker's posterior after this frame
  // With a person region (TrackPersonOptions::start_box_px): the region the
  // silhouette was cut to (frame pixels) and whether it held the person
  // (PersonView::present); without one, present = !person_absent.
  std::optional<cv::Rect> person_region_px;
  bool person_present = true;
  // With a person region: the followed person's box (frame pixels, the
  // start box on the first frame) and whether the follower found the person
  // in it (else the box coasted on its prediction).
  std::optional<cv::Rect2d> person_box_px;
  bool person_found = false;
  // The estimate's pelvis (pose.pelvis_mm, as written) projected into the
  // frame, distorted pixels; set by TrackVideo.
  std::optional<Eigen::Vector2d> pelvis_px;
  // IoU of the tracker's estimate's silhouette (BodySilhouette) with the
  // observed one at the likelihood resolution; none when both are empty.
  std::optional<double> silhouette_iou;
  // The MHT re-detection's silhouette placement of the pelvis on this frame
  // (MhtRedetection::PlacementAt, world mm), when it placed one; the
  // trajectory smoother's second measurement (TrackedPelvis::placement_mm).
  std::optional<Eigen::Vector3d> placement_mm;
  // The observed silhouette at the likelihood resolution, CV_8UC1 0/255,
  // when TrackOptions::keep_silhouettes; else empty.
  cv::Mat silhouette;
};

struct TrackResult {
  std::string method;          // TrackMethodName
  std::string likelihood;      // "raster" | "analytic"
  bool analytic_fast = false;  // the analytic likelihood's fast model (analytic_model kFast)
  bool online = false;         // tracked causally (TrackOptions::online)
  std::string mht_variant;     // MhtVariantName for the MHT; empty for the other methods
  // The MHT's poses were the modes' mean (FrameTrackerOptions::mean_mode_pose).
  bool mean_mode_pose = false;
  // A particle filter's noise scale (TrackMethodOptions::NoiseScale), when
  // it is not the default one; none for the MHT.
  std::optional<double> noise_scale;
  double fps = 30.0;    // the video's frame rate
  int start_frame = 0;  // the video frame tracking started at (TrackOptions::start_frame)
  // The person region's options when the silhouette was cut to one.
  std::optional<PersonRegionOptions> person_region;
  // With a person region: the follower's and the person-box term's options.
  std::optional<PersonFollowerOptions> person_follower;
  std::optional<PersonBoxTermOptions> person_box_term;
  // The calibrated ground every hypothesis stood on (world y, mm), when the
  // camera gave one and ground contact was on.
  std::optional<double> calibrated_ground_y_mm;
  // Where the silhouettes' background came from: an image (its path), or
  // learned from the video ("median" or "mog2") over `frames` frames.
  struct Background {
    std::string source;               // "image" | "median" | "mog2"
    std::string path;                 // the image, for "image"
    int frames = 0;                   // the frames learned from, otherwise
    bool shadows_suppressed = false;  // SilhouetteOptions::suppress_shadows
  };
  Background background;
  std::optional<AutoCameraEstimate> auto_camera;  // when the camera was estimated
  std::optional<AutoInitReport> init_search;      // when --init auto searched
  // With the search: the frames before the first one with the whole person,
  // left out of `frames` (whose first entry is the search's frame).
  int frames_before_person = 0;
  std::optional<SubjectCalibration> calibration;  // when the subject was measured
  std::optional<BodyEstimate> body_estimate;      // when the body was estimated
  // The silhouette placement's depth scale (PlacementDepthScale), or 1.
  double placement_depth_scale = 1.0;
  // When the pelvis trajectory was smoothed: the smoother's options and its
  // SmoothedTrajectory's passes, manoeuvre frames and mean pace (none when
  // the pace is off), mm/s.
  struct Smoothing {
    TrajectorySmootherOptions options;
    int passes = 0;
    int maneuver_frames = 0;
    std::optional<double> mean_pace_mm_s;
    int placement_frames = 0;  // frames whose silhouette placement was measured
    // Frames whose followed box was measured, and of them those whose
    // tracked pelvis was left out (SmoothedTrajectory::box_frames, gated_frames).
    int box_frames = 0;
    int gated_frames = 0;
    // Whether the changing-pace dynamics were kept, and their gain
    // (SmoothedTrajectory::pace_change, pace_change_gain).
    bool pace_change = false;
    double pace_change_gain = 0;
  };
  std::optional<Smoothing> smoothing;
  // When the poses were smoothed over time (TrackPassOptions::pose_smoother).
  std::optional<PoseSmootherOptions> pose_smoothing;
  // When tracked online with the causal trajectory filter: its options.
  std::optional<OnlineFilterOptions> online_filter;
  // When the heading guide was considered (MHT, smoothed): whether it
  // triggered, the first and the last pass's largest disagreement (radians),
  // the guided passes run (0 untriggered), the frames the last guide covered,
  // the frames each guided pass tracked itself (all of them, unless
  // HeadingGuideOptions::retrack_deg > 0) and the tracking time of every
  // pass before the last (milliseconds).
  struct HeadingGuideRecord {
    HeadingGuideOptions options;
    bool triggered = false;
    double first_pass_max_disagreement_rad = 0.0;
    double last_pass_max_disagreement_rad = 0.0;
    int guided_passes = 0;
    int guided_frames = 0;
    std::vector<int> tracked_frames;
    double earlier_passes_ms = 0.0;
  };
  std::optional<HeadingGuideRecord> heading_guide;
  std::vector<FrameResult> frames;

  // Tracking and observation time per frame, milliseconds, every pass's
  // time counted (the result cost them all); 0 without frames.
  double MeanMsPerFrame() const;
  int PersonAbsentFrames() const;
  int ForegroundEverywhereFrames() const;
};

}  // namespace llctrack
