// What `llctrack overlay` shows of each frame: when the tracked person is
// small in the frame, a window around them, scaled up; and which frames its
// contact sheet takes.
//
// The window has one size for the whole video (the tallest person box times
// a margin, at the frame's aspect ratio) and follows the person's box
// centre averaged over neighbouring frames, so it glides with the walk
// instead of jittering with the limbs; it is then moved as little as
// needed to contain that frame's box, and kept inside the frame.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "llctrack/camera/camera.h"
#include "llctrack/render/overlay.h"

namespace llctrack {

struct OverlayCropOptions {
  // Crop when the tallest person box is under this fraction of the frame
  // height, in (0, 1]; 0 never crops.
  double small_fraction = 0.4;
  // The window's height over the tallest box's (and its width over the
  // widest box's), >= 1.
  double margin = 1.6;
  // The box centres averaged: this many frames either side, >= 0.
  int smoothing_radius_frames = 15;

  bool Check(std::string* error) const;
};

// One window per box (boxes: the person's bounding box in each tracked frame,
// pixels, in frame order), all the same size, each inside the frame
// and containing its box where the box lies inside the frame; empty when the
// person is not small (or there are no boxes). Throws llctrack::Error when
// the options fail Check() or the frame size is not positive.
std::vector<cv::Rect> OverlayCropWindows(const std::vector<cv::Rect2d>& boxes, cv::Size frame,
                                         const OverlayCropOptions& options = {});

// The person's box in the image, pixels: the projected markers (those in
// front of the camera), widened on every side by a fifth of their height
// for the crown, the soles and the limbs' thickness; empty when no marker is
// in front.
cv::Rect2d PersonBoxInImage(const Camera& camera, const MarkerPositions& markers);

// `count` frames spread evenly over `tracked` (the tracked frames' numbers,
// ascending), its first and last included; all of them when there are fewer.
std::vector<int> ContactSheetFrames(const std::vector<int>& tracked, int count);

}  // namespace llctrack
