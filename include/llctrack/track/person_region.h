// Whom to track when several people are in view (`llctrack track
// --person-box` / `--boxes --person`): the silhouette that the likelihood,
// the frame-0 search and the MHT's lost-track search see is cut to the
// tracked person's region of the frame. The start frame's region is the
// given box; every later frame's is the box of the person followed on the
// foreground (track/person_follower.h), grown by a margin. Pixels outside the region
// are background, so another person neither sizes the body nor drags it away.
//
// Also what the tracker saw, per frame: the region's verdict (person
// present), and the overlap of the estimate's silhouette with the observed one.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "llctrack/body/cylinder.h"
#include "llctrack/camera/camera.h"

namespace llctrack {

// Defaults: docs/decisions/track_person_region.md.
struct PersonRegionOptions {
  // The start frame's region: the given box grown by start_margin x its
  // height on every side, >= 0 (the box of an annotation is drawn tight).
  double start_margin = 0.1;
  // A later frame's region: the followed person's box grown by margin x
  // its height on every side, >= 0. It covers the limbs and the head top
  // outside a box the follower places a few pixels off.
  double margin = 0.1;
  // The person is present when the region's silhouette covers at least this
  // fraction of the region, in [0, 1); otherwise the frame's silhouette is
  // emptied, so the frame is tracked as one without a person (predicted).
  double min_present_fraction = 0.05;

  bool Check(std::string* error) const;
};

// `box_px` (pixels of `from`, with its lens distortion) in the undistorted
// pixels of `to`, a camera at the same pose (e.g. ScaleCamera of `from`
// without distortion): the box through the images of its four edge
// midpoints.
cv::Rect2d BoxInCamera(const cv::Rect2d& box_px, const Camera& from, const Camera& to);

// `box` grown by margin x box.height on every side, rounded outwards to
// whole pixels and clipped to an image of `image`'s size; may be empty.
cv::Rect GrowRegion(const cv::Rect2d& box, double margin, cv::Size image);

// A frame's silhouette cut to the person's region.
struct PersonView {
  cv::Mat silhouette;    // CV_8UC1, the input's size: the input inside `region`, 0 outside
  bool present = false;  // the region held enough silhouette (else `silhouette` is all 0)
};

// Cuts `silhouette` (CV_8UC1, non-zero = foreground) to `region` (clipped
// to the image), and empties it when the region's foreground covers less
// than min_present_fraction of the region (an empty region holds none).
PersonView RestrictToRegion(const cv::Mat& silhouette, const cv::Rect& region,
                            double min_present_fraction);

// The silhouette of `body` seen by `camera` at width x height pixels
// (camera scaled to that size, pinhole: its distortion ignored, as the
// Observation's camera has none): every cylinder's analytic outline
// (likelihood/cylinder_outline.h) filled, pixel centres inside. CV_8UC1 0/255.
cv::Mat BodySilhouette(const BodyGeometry& body, const Camera& camera, int width, int height);

// |a and b| / |a or b| over the non-zero pixels of two CV_8UC1 masks of one
// size, in [0, 1]; none when both are empty.
std::optional<double> SilhouetteIou(const cv::Mat& a, const cv::Mat& b);

}  // namespace llctrack
