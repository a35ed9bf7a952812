// The tracked person's box in the image, followed from frame to frame on the
// foreground itself (`llctrack track --person-box`): the person region of
// track/person_region.h is this box grown by a margin, so the region stays on
// the person when the 3D estimate falls behind a turn or drifts along the
// viewing ray, and the estimate (its re-detection places modes on the
// region's silhouette) can be caught again.
//
// Each frame: the box is predicted by its smoothed image velocity and resized
// by perspective (a box standing on the calibrated ground keeps its world
// size); a mean shift then moves it to the centroid of the foreground inside
// an ellipse of the box's size (the shadow of an Epanechnikov kernel),
// started at the prediction and kept within max_shift of it. The ellipse is
// centred where the first frame's foreground centroid lay in the start box
// (a silhouette's centroid is not its box's centre: the legs' stride and the
// feet's shadow pull it down). Below a fill fraction the person is not found and
// the box coasts on its prediction; so it does when the colours under it are
// markedly less the person's than usual (someone else in front of it).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "llctrack/camera/camera.h"

namespace llctrack {

// Defaults: docs/decisions/track_person_follower.md.
struct PersonFollowerOptions {
  // The foreground searched: the predicted box grown by search_margin x its
  // height on every side, >= 0.
  double search_margin = 0.5;
  // Mean-shift steps per frame, >= 1; it stops earlier once a step is below
  // a quarter of a pixel.
  int iterations = 10;
  // The found box's centre lies within max_shift x the box's height x (1 +
  // the frames coasted since the person was last found) of the prediction's,
  // > 0: how far a walker departs from a steady walk in one frame (so the box
  // does not slide onto a person it touches), and per frame of coasting more.
  double max_shift = 0.15;
  // The velocity's update, in (0, 1]: velocity = gain x the last step +
  // (1 - gain) x the velocity before (frame pixels per frame).
  double velocity_gain = 0.3;
  // The person is found when the foreground covers at least min_fill of the
  // mean shift's ellipse (the box's size) at its end, in (0, 1).
  double min_fill = 0.15;
  // Weight each foreground pixel by how much more its colour is the
  // person's (the first frame's foreground in the start box) than the
  // others' around it (the window's foreground outside the prediction):
  // w = (p + f) / (p + o + 2 f), p and o the two colour histograms
  // (kColourLevels^3 bins, each summing to 1), f = 1 / bins. Off, or
  // without the first frame's colours: weight 1.
  bool colour_model = true;
  // The others' histogram is others_memory x the last one + (1 -
  // others_memory) x this frame's, in [0, 1): a person who crosses in front
  // is inside the prediction while the two overlap.
  double others_memory = 0.8;
  // The person is found only when the foreground under the ellipse is at
  // least min_purity_ratio x as much the person's as usual, in [0, 1); 0 is
  // off: its purity, the mean colour weight over its foreground pixels, is
  // compared with the running mean (memory kPurityMemory) of the purity of
  // the frames the person was found in. Someone of other colours in front of
  // the person then makes the box coast instead of follow them. Without the
  // colour model every weight is 1 and the test always passes.
  double min_purity_ratio = 0.8;
  // Frames the box may coast without the person before its velocity is
  // dropped (it then waits where it was last predicted), >= 0.
  int max_coast_frames = 7;

  bool Check(std::string* error) const;
};

class PersonFollower {
 public:
  // `start_box` (frame pixels, x, y the top-left corner, positive size) is
  // the person's box in the first frame; `camera` the frames' calibration.
  // With `ground_y_mm` (world y of a horizontal ground, +Y up) the box is
  // resized as its bottom centre moves over the ground; without, it keeps
  // its size. `first_frame_bgr` (CV_8UC3) and `first_foreground` (CV_8UC1,
  // the frame's size, non-zero = foreground), both or neither empty, are the
  // first frame's: the person's colours are those of the foreground in the
  // start box, and where its centroid lies in the box is where Update keeps
  // it (without them, or without foreground in the box: no colours, the
  // box's centre). Throws llctrack::Error when the options fail Check() or
  // the box is empty.
  PersonFollower(const PersonFollowerOptions& options, const cv::Rect2d& start_box,
                 const Camera& camera, std::optional<double> ground_y_mm,
                 const cv::Mat& first_frame_bgr, const cv::Mat& first_foreground);

  static constexpr int kColourLevels = 8;  // per BGR channel
  // The purity's running mean keeps this fraction of its last value per found frame.
  static constexpr double kPurityMemory = 0.8;
  static constexpr int kColourBins = kColourLevels * kColourLevels * kColourLevels;

  // The box expected in the next frame: the last one moved by the velocity
  // and resized for its new bottom centre.
  cv::Rect2d Predicted() const;
  // The foreground Update reads: Predicted() grown by search_margin, clipped
  // to an image of `image`'s size.
  cv::Rect SearchWindow(cv::Size image) const;
  // Follows the person into the next frame `frame_bgr` (CV_8UC3) on its
  // `foreground` (CV_8UC1, the frame's size, non-zero = foreground; only
  // SearchWindow() is read). Returns whether the person was found; the box
  // is the new one either way.
  bool Update(const cv::Mat& frame_bgr, const cv::Mat& foreground);

  const cv::Rect2d& box() const { return box_; }
  const cv::Point2d& velocity() const { return velocity_; }
  // The mean shift's ellipse's weighted foreground fraction on the last
  // Update, in [0, 1].
  double fill() const { return fill_; }
  // The mean colour weight over the foreground under the ellipse on the last
  // Update, in [0, 1] (1 without colours; 0 without foreground).
  double purity() const { return purity_; }

 private:
  // The box of the start box's world size whose bottom centre is `foot`
  // (frame pixels); the start box's size when the ground cannot say.
  cv::Rect2d BoxAt(const cv::Point2d& foot) const;
  // Per pixel of `window` (CV_32F, the frame's size, 0 elsewhere and off
  // the foreground): the colour weight, `predicted` telling the person
  // from the others.
  cv::Mat Weights(const cv::Mat& frame_bgr, const cv::Mat& foreground, const cv::Rect& window,
                  const cv::Rect2d& predicted);
  // The mean shift's kernel for `box`: the box moved by the centroid offset,
  // so that at the fixed point (the kernel centred on the centroid of the
  // foreground in it) the box sits where the start box sat on its person.
  cv::Rect2d Kernel(const cv::Rect2d& box) const;
  // Image height (pixels) of a vertical segment of kReferenceHeightMm
  // standing on the ground under `foot`; none above the horizon or without
  // a ground.
  std::optional<double> ReferenceHeightAt(const cv::Point2d& foot) const;

  PersonFollowerOptions options_;
  Camera camera_;
  std::optional<double> ground_y_mm_;
  cv::Size2d start_size_;
  // The foreground centroid's offset from the box's centre, in box widths
  // and heights.
  cv::Point2d centroid_offset_{0, 0};
  // The person's colour histogram (sums to 1; all 0 without colours).
  std::array<double, kColourBins> person_colours_{};
  bool has_colours_ = false;
  // The others' (window foreground outside the prediction), remembered.
  std::array<double, kColourBins> others_colours_{};
  bool others_seen_ = false;
  std::optional<double> start_reference_px_;
  cv::Rect2d box_;
  cv::Point2d velocity_{0, 0};
  double fill_ = 0.0;
  double purity_ = 0.0;
  // The running mean of the purity over the frames the person was found in.
  std::optional<double> usual_purity_;
  int coasted_ = 0;
};

}  // namespace llctrack
