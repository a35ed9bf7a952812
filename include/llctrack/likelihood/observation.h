// What one video frame offers the likelihood, computed once per frame and
// shared (read-only, so across threads too) by every hypothesis scored on it.
//
// Everything lives at the likelihood resolution chosen by the caller (e.g. a
// 640x480 frame scored at 160x120): the silhouette is area-averaged down and
// re-thresholded at one half (pixels covered exactly half alternate on a
// checkerboard, so the outline neither grows nor shrinks;
// docs/decisions/likelihood_half_covered_pixels.md), and `camera` is
// the frame's calibration scaled to that size, so a model projected through
// it lands on the same pixels.
// Lens distortion is removed here, once: a distorted frame's silhouette is
// resampled to the undistorted pinhole image (the renderer draws pinhole
// images) and `camera` has zero distortion.
//
// Edges are the silhouette's inner boundary: silhouette pixels with a
// 4-neighbour outside it. The image border counts as "same as the pixel", so
// a silhouette cut by the border has no edge along the border (the model is
// clipped by the same border, see likelihood.h). Both likelihood paths extract
// model edges by the same rule, so at the true pose the two edge sets coincide.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "llctrack/camera/camera.h"

namespace llctrack {

struct ObservationOptions {
  // Likelihood resolution, pixels. Must have the frame's aspect ratio
  // (within 1 %), so pixels stay square.
  int width = 160;
  int height = 120;
  // Distances are truncated here (likelihood pixels): one far-off pixel
  // (a missing hand, a segmentation blob) cannot dominate the chamfer cost.
  int truncation_px = 10;
  // Whether the tracker also measures each frame's Observation::frame_box_px
  // (the silhouette's bounding box at the frame's resolution) for the
  // silhouette placement (off: the likelihood silhouette's box);
  // `llctrack track --placement-frame-box` turns it on. Default:
  // docs/decisions/track_placement_depth_scale.md.
  bool frame_box = false;

  bool Check(std::string* error) const;
};

struct Observation {
  Camera camera;  // the frame's camera scaled to width x height, undistorted
  int truncation_px = 10;
  cv::Mat silhouette;                  // CV_8UC1 0/255, height x width
  cv::Mat edges;                       // CV_8UC1 0/255: the silhouette's inner boundary
  std::vector<cv::Point> edge_points;  // the pixels of `edges`, row-major
  cv::Mat edge_distance;        // CV_32F: min(distance to the nearest edge pixel, truncation)
  cv::Mat silhouette_distance;  // CV_32F: min(distance to the silhouette, truncation); 0 inside
  cv::Mat silhouette_integral;  // CV_32SC1 (height+1) x (width+1): integral of silhouette / 255
  int silhouette_area_px = 0;
  // The tracked person's box followed in this frame (track/person_follower.h),
  // at this resolution and undistorted, when there is one; the likelihood
  // does not read it (the tracker's person-box term does, track/hypothesis_cost.h).
  std::optional<cv::Rect2d> person_box_px;
  // The silhouette's bounding box measured at the frame's resolution (its
  // undistorted silhouette) and expressed in this resolution's pixels, in
  // cv::Rect's convention (pixel i spans [i, i + 1]): finer than the
  // bounding box of `silhouette` by the frame-to-likelihood size ratio. Set
  // by the caller (FrameSilhouetteBox) when asked for; the likelihood does
  // not read it (the silhouette placement does, track/auto_init.h).
  std::optional<cv::Rect2d> frame_box_px;

  int width() const { return silhouette.cols; }
  int height() const { return silhouette.rows; }
  // Silhouette pixels inside `rect` (clipped to the image), O(1).
  int SilhouetteAreaIn(cv::Rect rect) const;
};

// The inner-boundary edges of a CV_8UC1 mask (non-zero = inside), by the rule
// above; 0/255.
cv::Mat SilhouetteEdges(const cv::Mat& mask);

// Builds the observation from a frame-resolution silhouette (CV_8UC1,
// non-zero = person, the size of `frame_camera`). Throws llctrack::Error when
// the options fail Check(), the silhouette's size differs from the camera's,
// or the aspect ratios differ.
Observation MakeObservation(const cv::Mat& frame_silhouette, const Camera& frame_camera,
                            const ObservationOptions& options);

// MakeObservation in two steps, for callers that keep the small silhouette
// (MakeObservation(s, c, o) == ObservationFromSilhouette(
// LikelihoodSilhouette(s, c, o), c, o), bit for bit):
// the silhouette at the likelihood resolution (undistorted, area-averaged,
// CV_8UC1 0/255), throwing as MakeObservation does;
cv::Mat LikelihoodSilhouette(const cv::Mat& frame_silhouette, const Camera& frame_camera,
                             const ObservationOptions& options);
// and the observation of such a silhouette (CV_8UC1, 0 or 255, options.width
// x options.height) of a frame seen by `frame_camera`. Throws llctrack::Error
// when the options fail Check() or the silhouette's size or type differs.
Observation ObservationFromSilhouette(const cv::Mat& silhouette, const Camera& frame_camera,
                                      const ObservationOptions& options);

// The bounding box of a frame-resolution silhouette (as MakeObservation
// takes it) once undistorted, in the likelihood resolution's pixels of
// `options` (Observation::frame_box_px); none for an empty silhouette.
// Throws llctrack::Error as LikelihoodSilhouette does.
std::optional<cv::Rect2d> FrameSilhouetteBox(const cv::Mat& frame_silhouette,
                                             const Camera& frame_camera,
                                             const ObservationOptions& options);

// Parses "160x120" into width and height; throws llctrack::Error naming
// `source` on anything else (non-numeric, zero, negative).
cv::Size ParseResolution(const std::string& text, const std::string& source);

}  // namespace llctrack
